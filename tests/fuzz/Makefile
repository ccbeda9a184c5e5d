# Fuzz targets of the generated solvers and the runtime (see fuzz_solve.c, fuzz_runtime.c).
#
#   make -C tests/fuzz fuzzers               # the libFuzzer binaries (clang, ASan + UBSan)
#   make -C tests/fuzz run FUZZ_SECONDS=600  # run each for that long (default 60), seed SEED
#   make -C tests/fuzz replay                # corpus + reproducers under gcc ASan/UBSan and gcc -O2
#
# Targets: solve_exact (fuzz_solve.c on the committed exact problem), solve_admm
# (fuzz_solve.c on an ADMM problem generated into BUILD_DIR), runtime (fuzz_runtime.c:
# the runtime on the committed problem). A run starts from an empty working corpus plus
# the committed seeds (corpus/<target>/, never written) and leaves crash inputs in
# BUILD_DIR/artifacts/. Variables: FUZZ_SECONDS, SEED (1), BUILD_DIR (build/fuzz at the
# repo root), PY (the venv's python), CLANG (clang), CC (cc, the replay builds).
SHELL := /bin/bash
HERE := $(patsubst %/,%,$(dir $(abspath $(lastword $(MAKEFILE_LIST)))))
ROOT := $(abspath $(HERE)/../..)
PY ?= $(ROOT)/.venv/bin/python
CLANG ?= clang
CC ?= cc
FUZZ_SECONDS ?= 60
SEED ?= 1
BUILD_DIR ?= $(ROOT)/build/fuzz
override BUILD_DIR := $(abspath $(BUILD_DIR))
RUNTIME_DIR := $(ROOT)/runtime

EXACT_NAME := mini_cheetah_n10
EXACT_DIR := $(ROOT)/generated/$(EXACT_NAME)
ADMM_NAME := fz_admm_n10
ADMM_DIR := $(BUILD_DIR)/problems/$(ADMM_NAME)

# the strict flags: `python -m mpcgen.build --print-cflags`, the one place they are written
WARN := $(shell '$(PY)' -m mpcgen.build --print-cflags)
ifeq ($(strip $(WARN)),)
$(error `$(PY) -m mpcgen.build --print-cflags` gave no flags: set PY to an interpreter with mpcgen)
endif
SANITIZE := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
# flavour -> compiler and flags (fuzz: libFuzzer instrumentation; san, o2: replay builds)
CC_fuzz := $(CLANG)
CC_san := $(CC)
CC_o2 := $(CC)
FLAGS_fuzz := -O1 -g $(SANITIZE) -fsanitize=fuzzer-no-link
FLAGS_san := -O1 -g $(SANITIZE)
FLAGS_o2 := -O2
LINK_fuzz := -fsanitize=fuzzer $(SANITIZE)
LINK_san := $(SANITIZE)
LINK_o2 :=
# the CasADi code is long straight-line code: -O0 keeps the gcc builds short (still
# instrumented); for libFuzzer -O1 without coverage (it has no branches to steer)
CASADI_FLAGS_fuzz := -O1 -g $(SANITIZE)
CASADI_FLAGS_san := -O0 -g $(SANITIZE)
CASADI_FLAGS_o2 := -O2
SAN_ENV := ASAN_OPTIONS=detect_leaks=1:halt_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1

TARGETS := solve_exact solve_admm runtime
target_src_solve_exact := fuzz_solve
target_src_solve_admm := fuzz_solve
target_src_runtime := fuzz_runtime
target_prob_solve_exact := $(EXACT_NAME)
target_prob_solve_admm := $(ADMM_NAME)
target_prob_runtime := $(EXACT_NAME)
dir_$(EXACT_NAME) := $(EXACT_DIR)
dir_$(ADMM_NAME) := $(ADMM_DIR)
admm_$(ADMM_NAME) := -DFZ_ADMM

.PHONY: fuzzers replays run replay clean
.DELETE_ON_ERROR:

$(ADMM_DIR)/manifest.json: $(wildcard $(ROOT)/mpcgen/csrc/*)
	$(PY) -m mpcgen.cli generate --robot mini_cheetah --horizon 10 --dt 0.026 --solver admm \
	  --name $(ADMM_NAME) --out $(ADMM_DIR)

# The ADMM problem's sources are known only once it is generated, and the object lists
# below are read from its folder: so the public targets first generate it, then run the
# real build in a second make that sees the folder.
ifndef FZ_STAGE2
.PHONY: fuzzers replays run replay
fuzzers replays run replay: $(ADMM_DIR)/manifest.json
	@$(MAKE) --no-print-directory -f $(HERE)/Makefile FZ_STAGE2=1 $@
else
# Objects of one (flavour, problem): problem sources (not the QP-data file, which _solve
# never calls), runtime, fuzz_common and the target sources, all with the problem's macros.
# $(1) flavour, $(2) problem name
define objects
OBJ_$(1)_$(2) := $(BUILD_DIR)/obj/$(1)/$(2)
$(BUILD_DIR)/obj/$(1)/$(2)/%.o: $$(dir_$(2))/manifest.json $(wildcard $(RUNTIME_DIR)/*.[ch]) $(wildcard $(HERE)/*.[ch])
	@mkdir -p $$(dir $$@)
	$$(CC_$(1)) $(WARN) $$(if $$(findstring casadi,$$*),$$(CASADI_FLAGS_$(1)),$$(FLAGS_$(1))) $$(admm_$(2)) \
	  -DMPC_PROBLEM=$(2) -DMPC_PROBLEM_UPPER=$(shell echo $(2) | tr a-z A-Z) -I$$(dir_$(2)) -I$(RUNTIME_DIR) -I$(HERE) \
	  -c $$(firstword $$(wildcard $$(dir_$(2))/$$*.c $(RUNTIME_DIR)/$$*.c $(HERE)/$$*.c)) -o $$@
LIBOBJ_$(1)_$(2) = $$(addprefix $(BUILD_DIR)/obj/$(1)/$(2)/,$$(addsuffix .o,$$(basename $$(notdir \
  $$(filter-out %_qp_data.c,$$(wildcard $$(dir_$(2))/*.c))))) mpc_runtime.o mpc_gait.o mpc_reference.o fuzz_common.o)
endef
$(foreach f,fuzz san o2,$(foreach p,$(EXACT_NAME) $(ADMM_NAME),$(eval $(call objects,$(f),$(p)))))

# $(1) target; fuzz_<t> (libFuzzer), replay_<t>_san and replay_<t>_o2 (replay_main.c)
define binaries
$(BUILD_DIR)/bin/fuzz_$(1): $(BUILD_DIR)/obj/fuzz/$$(target_prob_$(1))/$$(target_src_$(1)).o \
    $$$$(LIBOBJ_fuzz_$$(target_prob_$(1)))
	@mkdir -p $$(dir $$@)
	$(CLANG) $$(LINK_fuzz) $$^ -o $$@ -lm
$(BUILD_DIR)/bin/replay_$(1)_%: $(BUILD_DIR)/obj/%/$$(target_prob_$(1))/$$(target_src_$(1)).o \
    $(BUILD_DIR)/obj/%/$$(target_prob_$(1))/replay_main.o $$$$(LIBOBJ_$$$$*_$$(target_prob_$(1)))
	@mkdir -p $$(dir $$@)
	$(CC) $$(LINK_$$*) $$^ -o $$@ -lm
endef
.SECONDEXPANSION:
$(foreach t,$(TARGETS),$(eval $(call binaries,$(t))))

FUZZERS := $(addprefix $(BUILD_DIR)/bin/fuzz_,$(TARGETS))
REPLAYS := $(foreach t,$(TARGETS),$(BUILD_DIR)/bin/replay_$(t)_san $(BUILD_DIR)/bin/replay_$(t)_o2)
fuzzers: $(FUZZERS)
replays: $(REPLAYS)

# corpus/<target>/ (seeds) and repro/<target>/ (reproducers of fixed findings)
replay: $(REPLAYS)
	@set -e; for t in $(TARGETS); do \
	  in="$(HERE)/corpus/$$t $$(ls -d $(HERE)/repro/$$t 2>/dev/null)"; \
	  echo "replay_$$t (ASan/UBSan, -O2): $$in"; \
	  $(SAN_ENV) $(BUILD_DIR)/bin/replay_$${t}_san $$in 2>$(BUILD_DIR)/replay_$$t.log; \
	  $(BUILD_DIR)/bin/replay_$${t}_o2 $$in 2>>$(BUILD_DIR)/replay_$$t.log; \
	done

run: $(FUZZERS)
	@set -e; for t in $(TARGETS); do \
	  rm -rf $(BUILD_DIR)/work/$$t; mkdir -p $(BUILD_DIR)/work/$$t $(BUILD_DIR)/artifacts; \
	  echo "fuzz_$$t: $(FUZZ_SECONDS) s, seed $(SEED)"; \
	  rc=0; $(BUILD_DIR)/bin/fuzz_$$t -seed=$(SEED) -max_total_time=$(FUZZ_SECONDS) \
	    -print_final_stats=1 -artifact_prefix=$(BUILD_DIR)/artifacts/$$t- \
	    $(BUILD_DIR)/work/$$t $(HERE)/corpus/$$t > $(BUILD_DIR)/work/$$t.log 2>&1 || rc=$$?; \
	  grep -E '^(stat::number_of_executed_units|Done|SUMMARY|fuzz invariant)' $(BUILD_DIR)/work/$$t.log | head -n 20; \
	  if [ $$rc != 0 ]; then tail -n 40 $(BUILD_DIR)/work/$$t.log; exit $$rc; fi; \
	done
endif

clean:
	rm -rf $(BUILD_DIR)
