# mpcgen: generate, build and validate embedded convex-MPC solvers.
# `make demo` and `make test` install what they need first (see README).

PYTHON ?= python3
VENV   ?= .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed-stamp
CC     ?= cc
# The strict flags live in mpcgen/build.py (one source); read after setup, hence "=".
CFLAGS_STRICT = $(shell $(PY) -m mpcgen.build --print-cflags)
BUILD  := build

DEFAULT_PROBLEMS := mini_cheetah_n10

.PHONY: setup generate build test test-c demo sim sim-validate bench clean

$(STAMP): pyproject.toml scripts/install-system-deps.sh
	bash scripts/install-system-deps.sh
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test]'
	touch $(STAMP)

setup: $(STAMP) ## create .venv and install mpcgen with its test dependencies

generate: setup ## regenerate the committed problems under generated/
	$(PY) -m mpcgen.cli generate --robot mini_cheetah --horizon 10 --dt 0.026 --out generated/mini_cheetah_n10

build: setup ## compile the committed problems with strict flags
	@mkdir -p $(BUILD)
	@for p in $(DEFAULT_PROBLEMS); do \
	  echo "cc generated/$$p"; \
	  $(CC) $(CFLAGS_STRICT) -O2 -fPIC -shared -Igenerated/$$p generated/$$p/*.c -o $(BUILD)/lib$$p.so -lm || exit 1; \
	done

test: setup ## run the whole test suite (Python, and through it the C tests, ASan/UBSan and valgrind)
	$(PY) -m pytest -q --durations=20

test-c: setup ## only the C runtime tests (cmocka), the ASan/UBSan soak and the valgrind soak
	$(MAKE) -C tests/c check PROBLEM_DIR=$(CURDIR)/generated/mini_cheetah_n10 PROBLEM=mini_cheetah_n10

demo: setup ## generate + build the default problem, solve a standing case, simulate a short trot
	$(PY) -m mpcgen.cli demo

sim: setup ## the default simulation demo: Mini Cheetah trotting at 1 m/s for 10 s, log and plot in out/
	@mkdir -p out
	$(PY) -m mpcgen.cli sim --robot mini_cheetah --scenario trot --vx 1.0 --duration 10 --log out/sim.npz --plot out/sim.png

sim-validate: setup ## every acceptance scenario of the simulation, as a table
	$(PY) -m mpcgen.sim.validate

bench: setup ## benchmark ours vs qpOASES/OSQP/DAQP/ProxQP/HPIPM -> bench/results.json, README.md, PNG (QUICK=1: --quick)
	$(PY) -m mpcgen.bench.run $(if $(QUICK),--quick,)

clean:
	rm -rf $(BUILD) .pytest_cache
	find . -name __pycache__ -type d -prune -exec rm -rf {} +

.PHONY: embedded
embedded: setup ## Cortex-M4F (float) + Cortex-M7 (double) bare-metal builds of N = 10, 16 at -O2/-Os, run once in QEMU; sizes table (embedded/run.py)
	$(PY) embedded/run.py build

# ---- fuzzing (tests/fuzz/): libFuzzer + ASan/UBSan on the generated solvers and the runtime ----
FUZZ_SECONDS ?= 60
.PHONY: fuzz
fuzz: setup ## run each fuzz target (solve_exact, solve_admm, runtime) for FUZZ_SECONDS (default 60), seed SEED (1)
	$(MAKE) -C tests/fuzz run FUZZ_SECONDS=$(FUZZ_SECONDS) SEED=$(or $(SEED),1) PY=$(CURDIR)/$(PY)
