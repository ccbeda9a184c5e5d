# C tests of the runtime (runtime/) over one generated problem.
#
#   make -C tests/c test       # cmocka unit tests (tests/c/test_runtime.c)
#   make -C tests/c asan       # soak (tests/c/soak_runtime.c) under ASan + UBSan
#   make -C tests/c valgrind   # the same soak, -O1 -g, under valgrind memcheck
#   make -C tests/c check      # all three
#
# Variables: PROBLEM_DIR (a generated problem folder; absolute, or relative to
# tests/c; default the committed generated/mini_cheetah_n10), PROBLEM (its name,
# default the folder's name), BUILD_DIR (default build/tests-c/PROBLEM at the repo
# root), SOAK_SOLVES (default 1000). Needs libcmocka-dev and valgrind
# (scripts/install-system-deps.sh installs both).

HERE := $(patsubst %/,%,$(dir $(abspath $(lastword $(MAKEFILE_LIST)))))
ROOT := $(abspath $(HERE)/../..)

PROBLEM_DIR ?= $(ROOT)/generated/mini_cheetah_n10
override PROBLEM_DIR := $(abspath $(PROBLEM_DIR))
PROBLEM ?= $(notdir $(PROBLEM_DIR))
PROBLEM_UPPER := $(shell echo '$(PROBLEM)' | tr '[:lower:]' '[:upper:]')
BUILD_DIR ?= $(ROOT)/build/tests-c/$(PROBLEM)
override BUILD_DIR := $(abspath $(BUILD_DIR))
SOAK_SOLVES ?= 1000

RUNTIME_DIR ?= $(ROOT)/runtime
override RUNTIME_DIR := $(abspath $(RUNTIME_DIR))
RUNTIME_NAMES := mpc_runtime mpc_gait mpc_reference
PROBLEM_NAMES := $(basename $(notdir $(wildcard $(PROBLEM_DIR)/*.c)))
HEADERS := $(wildcard $(RUNTIME_DIR)/*.h) $(PROBLEM_DIR)/$(PROBLEM).h

WARN := -std=c99 -Wall -Wextra -Werror -pedantic -Wconversion
DEFS := -DMPC_PROBLEM=$(PROBLEM) -DMPC_PROBLEM_UPPER=$(PROBLEM_UPPER) -I$(PROBLEM_DIR) -I$(RUNTIME_DIR)
SANITIZE := -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all
PLAIN_OPT := -O1 -g
SAN_OPT := -O1 -g $(SANITIZE)
# The generated CasADi file (<problem>_casadi.c) is up to half a megabyte of
# straight-line code, nearly all of it QP-data functions the runtime never calls:
# gcc takes 6-30 s on it at -O1 -g and about a minute with the sanitizers (variable
# tracking), under a second to a few seconds at -O0. It is compiled at -O0 -g, still
# instrumented by the sanitizers and checked by memcheck like everything else.
CASADI_OPT ?= -O0 -g
VALGRIND := valgrind --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=all --track-origins=yes -q
SAN_ENV := ASAN_OPTIONS=detect_leaks=1:halt_on_error=1:abort_on_error=0:strict_string_checks=1:detect_stack_use_after_return=1 \
           UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1

PLAIN := $(BUILD_DIR)/plain
SAN := $(BUILD_DIR)/asan
LIB_OBJS = $(addprefix $(1)/r_,$(addsuffix .o,$(RUNTIME_NAMES))) $(addprefix $(1)/p_,$(addsuffix .o,$(PROBLEM_NAMES)))

.PHONY: all test asan valgrind check clean
.DELETE_ON_ERROR:

all: $(PLAIN)/test_runtime $(PLAIN)/soak_runtime $(SAN)/soak_runtime

test: $(PLAIN)/test_runtime
	$(PLAIN)/test_runtime

asan: $(SAN)/soak_runtime
	$(SAN_ENV) $(SAN)/soak_runtime $(SOAK_SOLVES)

valgrind: $(PLAIN)/soak_runtime
	$(VALGRIND) $(PLAIN)/soak_runtime $(SOAK_SOLVES)

check: test asan valgrind

clean:
	rm -rf $(BUILD_DIR)

# ---- plain -O1 -g (unit tests, valgrind) ----
$(PLAIN)/test_runtime: $(PLAIN)/t_test_runtime.o $(call LIB_OBJS,$(PLAIN))
	$(CC) $(PLAIN_OPT) $^ -o $@ -lcmocka -lm

$(PLAIN)/soak_runtime: $(PLAIN)/t_soak_runtime.o $(call LIB_OBJS,$(PLAIN))
	$(CC) $(PLAIN_OPT) $^ -o $@ -lm

$(PLAIN)/t_%.o: $(HERE)/%.c $(HEADERS) | $(PLAIN)
	$(CC) $(WARN) $(PLAIN_OPT) $(DEFS) -c $< -o $@

$(PLAIN)/r_%.o: $(RUNTIME_DIR)/%.c $(HEADERS) | $(PLAIN)
	$(CC) $(WARN) $(PLAIN_OPT) $(DEFS) -c $< -o $@

$(PLAIN)/p_$(PROBLEM)_casadi.o: $(PROBLEM_DIR)/$(PROBLEM)_casadi.c $(HEADERS) | $(PLAIN)
	$(CC) $(WARN) $(CASADI_OPT) $(DEFS) -c $< -o $@

$(PLAIN)/p_%.o: $(PROBLEM_DIR)/%.c $(HEADERS) | $(PLAIN)
	$(CC) $(WARN) $(PLAIN_OPT) $(DEFS) -c $< -o $@

# ---- AddressSanitizer + UndefinedBehaviorSanitizer (soak) ----
$(SAN)/soak_runtime: $(SAN)/t_soak_runtime.o $(call LIB_OBJS,$(SAN))
	$(CC) $(SAN_OPT) $^ -o $@ -lm

$(SAN)/t_%.o: $(HERE)/%.c $(HEADERS) | $(SAN)
	$(CC) $(WARN) $(SAN_OPT) $(DEFS) -c $< -o $@

$(SAN)/r_%.o: $(RUNTIME_DIR)/%.c $(HEADERS) | $(SAN)
	$(CC) $(WARN) $(SAN_OPT) $(DEFS) -c $< -o $@

$(SAN)/p_$(PROBLEM)_casadi.o: $(PROBLEM_DIR)/$(PROBLEM)_casadi.c $(HEADERS) | $(SAN)
	$(CC) $(WARN) $(CASADI_OPT) $(SANITIZE) $(DEFS) -c $< -o $@

$(SAN)/p_%.o: $(PROBLEM_DIR)/%.c $(HEADERS) | $(SAN)
	$(CC) $(WARN) $(SAN_OPT) $(DEFS) -c $< -o $@

$(PLAIN) $(SAN):
	mkdir -p $@
