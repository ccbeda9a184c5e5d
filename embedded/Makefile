# Bare-metal builds of one generated problem + the mpcgen runtime + the MPS2 harness.
# Called by embedded/emb.py (and through it by `make embedded` at the repository root):
#
#   make -C embedded TARGET=m4f|m7 OPT=-O2|-Os PROBLEM_DIR=<folder> PROBLEM=<name> \
#        CASES=<emb_cases.c> OUT=<build folder>
#
# m4f: Cortex-M4F (mps2-an386), float build of the problem expected;
# m7:  Cortex-M7 with the double-precision FPU (mps2-an500), double build expected.
# The problem's full-QP data (*_qp_data.c, if generated: CasADi's condensed and sparse QP, for tests
# and users' own solvers, never on the update path) is compiled only with QP_DATA=1.

TARGET ?= m4f
OPT ?= -O2
PROBLEM_DIR ?= ../generated/mini_cheetah_n10
PROBLEM ?= mini_cheetah_n10
CASES ?=
OUT ?= build/$(TARGET)$(OPT)
QP_DATA ?= 0
EXTRA_CFLAGS ?=

CC := arm-none-eabi-gcc
SIZE := arm-none-eabi-size
HERE := $(abspath $(dir $(lastword $(MAKEFILE_LIST))))
RUNTIME := $(abspath $(HERE)/../runtime)
PROBLEM_UPPER := $(shell echo $(PROBLEM) | tr a-z A-Z)

CPU_m4f := -mcpu=cortex-m4 -mfpu=fpv4-sp-d16 -mfloat-abi=hard
CPU_m7 := -mcpu=cortex-m7 -mfpu=fpv5-d16 -mfloat-abi=hard
LDSCRIPT_m4f := mps2_an386.ld
LDSCRIPT_m7 := mps2_an500.ld
CPU := $(CPU_$(TARGET))
ifeq ($(CPU),)
$(error TARGET must be m4f or m7)
endif

# The strict warning flags live in mpcgen/cflags.py (one place); PYTHON: an interpreter with
# mpcgen (emb.py passes its own; default the repository's .venv).
PYTHON ?= $(firstword $(wildcard $(HERE)/../.venv/bin/python) python3)
STRICT := $(shell '$(PYTHON)' -m mpcgen.build --print-cflags)
ifeq ($(strip $(STRICT)),)
$(error `$(PYTHON) -m mpcgen.build --print-cflags` gave no flags: set PYTHON to an interpreter with mpcgen)
endif
CFLAGS := $(STRICT) $(OPT) -g -mthumb $(CPU) -ffunction-sections -fdata-sections \
          -DMPC_PROBLEM=$(PROBLEM) -DMPC_PROBLEM_UPPER=$(PROBLEM_UPPER) \
          -I$(abspath $(PROBLEM_DIR)) -I$(RUNTIME) -I$(HERE) $(EXTRA_CFLAGS)
LDFLAGS := -mthumb $(CPU) -nostartfiles --specs=nano.specs -Wl,--gc-sections \
           -L$(HERE) -T$(LDSCRIPT_$(TARGET)) -Wl,-Map=$(OUT)/harness.map

PROBLEM_SRCS := $(wildcard $(abspath $(PROBLEM_DIR))/*.c)
ifneq ($(QP_DATA),1)
PROBLEM_SRCS := $(filter-out %_qp_data.c,$(PROBLEM_SRCS))
endif
RUNTIME_SRCS := $(RUNTIME)/mpc_runtime.c $(RUNTIME)/mpc_gait.c $(RUNTIME)/mpc_reference.c
HARNESS_SRCS := $(HERE)/startup.c $(HERE)/board.c $(HERE)/harness.c
SOLVER_OBJS := $(addprefix $(OUT)/,$(notdir $(PROBLEM_SRCS:.c=.o) $(RUNTIME_SRCS:.c=.o)))
HARNESS_OBJS := $(addprefix $(OUT)/,$(notdir $(HARNESS_SRCS:.c=.o)))
CASES_OBJ := $(OUT)/emb_cases.o

vpath %.c $(abspath $(PROBLEM_DIR)) $(RUNTIME) $(HERE)

.PHONY: all objects size clean

all: $(OUT)/harness.elf

objects: $(SOLVER_OBJS)

$(OUT):
	mkdir -p $(OUT)

$(OUT)/%.o: %.c $(wildcard $(abspath $(PROBLEM_DIR))/*.h) $(RUNTIME)/mpc_runtime.h $(HERE)/board.h | $(OUT)
	$(CC) $(CFLAGS) -c $< -o $@

$(CASES_OBJ): $(CASES) | $(OUT)
	$(CC) $(CFLAGS) -c $< -o $@

$(OUT)/harness.elf: $(SOLVER_OBJS) $(HARNESS_OBJS) $(CASES_OBJ) $(LDSCRIPT_$(TARGET)) sections.ld
	$(CC) $(LDFLAGS) $(SOLVER_OBJS) $(HARNESS_OBJS) $(CASES_OBJ) -lm -lc -lgcc -o $@

size: $(OUT)/harness.elf
	$(SIZE) -A $<

clean:
	rm -rf $(OUT)
