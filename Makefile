# The two commands of the README: `make demo` (main job on built-in defaults) and
# `make test` (lint, type check, tests). Each creates .venv and installs what it needs.
PYTHON ?= python3
# Optional extras to install besides dev, e.g. `make test EXTRAS=dev,drake`.
EXTRAS ?= dev
VENV := .venv
BIN := $(VENV)/bin
comma := ,
STAMP := $(VENV)/.installed-$(subst $(comma),-,$(EXTRAS))

.PHONY: demo test lint lock lock-check golden-cpus bench bench-compare mutate clean

# Every package at the version and hash its lock file names (requirements/, tools/lock.py):
# pip and the build back end first, then the set of EXTRAS, then biped itself, built with
# those and with nothing else fetched.
LOCK := requirements/$(subst $(comma),-,$(EXTRAS)).txt
PIP := $(BIN)/python -m pip install --quiet --require-hashes --only-binary :all:
$(STAMP): pyproject.toml requirements/build.txt $(wildcard $(LOCK))
	@test -f $(LOCK) || { echo "no lock file for EXTRAS=$(EXTRAS): requirements/ has" \
		"$$(cd requirements && ls *.txt | grep -v build | sed 's/.txt$$//' | tr - , | tr '\n' ' ')"; exit 2; }
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(PIP) -r requirements/build.txt
	$(PIP) -r $(LOCK)
	$(BIN)/python -m pip install --quiet --no-deps --no-build-isolation -e .
	touch $(STAMP)

# Write the lock files again after a change of pyproject.toml's dependencies, keeping every
# pin that still fits (`make lock ARGS=--upgrade` takes the newest versions instead).
UV_VERSION := 0.13.15
lock: $(STAMP)
	$(BIN)/python -m pip install --quiet uv==$(UV_VERSION)
	PATH="$(abspath $(BIN)):$$PATH" $(BIN)/python tools/lock.py $(ARGS)

# Fails where a lock file and pyproject.toml disagree (CI runs it first).
lock-check: $(STAMP)
	$(BIN)/python tools/lock.py --check

demo: $(STAMP)
	MPLBACKEND=Agg $(BIN)/biped walk

lint: $(STAMP)
	$(BIN)/ruff check src tests benchmarks examples tools
	$(BIN)/ruff format --check src tests benchmarks examples tools
	$(BIN)/mypy

# The suite on every core (pytest-xdist), then the tests that keep real time (ptys, the
# live viewer) alone, so that no other test takes the processor they wait on.
JOBS ?= auto
test: lint
	MPLBACKEND=Agg $(BIN)/python -m pytest -q -rs -n $(JOBS) -m "not realtime"
	MPLBACKEND=Agg $(BIN)/python -m pytest -q -rs -m realtime

# The reference robots' recorded outputs under other CPUs' arithmetic: OpenBLAS's default
# kernel choice, its oldest x86-64 kernel (Prescott), and numba's kernels compiled for a
# generic x86-64 (tests/golden/golden_compare.py has the tolerances and why). CI runs it.
GOLDEN_CPUS := default OPENBLAS_CORETYPE=Prescott NUMBA_CPU_NAME=generic
golden-cpus: $(STAMP)
	@for setting in $(GOLDEN_CPUS); do \
		echo "golden outputs with $$setting"; \
		env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE $$(test $$setting = default || echo $$setting) MPLBACKEND=Agg \
			$(BIN)/python -m pytest -q -n $(JOBS) -p no:cacheprovider tests/golden || exit 1; \
	done

# One BLAS thread: on a 2-core machine the many small LAPACK calls (Riccati, 4x4 solves) of
# the planners otherwise wait on thread wake-ups, which swamps what is measured.
bench: $(STAMP)
	OPENBLAS_NUM_THREADS=1 MPLBACKEND=Agg $(BIN)/python benchmarks/run_all.py

# The benchmarks of revision BASE and of the working tree, alternated in one run, side by side
# (benchmarks/compare.py): `make bench-compare BASE=v0.3 ONLY=bench_mujoco_walk`.
BASE ?= HEAD
ONLY ?=
REPEAT ?= 2
bench-compare: $(STAMP)
	$(BIN)/python benchmarks/compare.py $(BASE) --repeat $(REPEAT) $(if $(ONLY),--only $(ONLY))

# Mutation check of the core modules (tools/mutate.toml), each against its own unit tests;
# not part of `make test`. `make mutate MODULE=biped.gait.spline` checks one module,
# `make mutate ARGS=--survivors-only` reruns only what the last run did not kill.
MODULE ?=
ARGS ?=
mutate: $(STAMP)
	OPENBLAS_NUM_THREADS=1 MPLBACKEND=Agg $(BIN)/python tools/mutate.py $(ARGS) $(MODULE)

clean:
	rm -rf $(VENV) out .pytest_cache .mypy_cache .ruff_cache .mutate
