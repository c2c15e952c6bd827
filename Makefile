# The two commands: `make test` and `make bench`. Both create the virtual
# environment and install the package on first use, from nothing.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed-stamp

# Bytecode (and pytest's rewritten tests) cached on disk even where the environment turns it off: the suite and
# a sweep start many Python processes, each of which would otherwise compile the package's sources again.
unexport PYTHONDONTWRITEBYTECODE

.PHONY: venv test test-all bench studies perf baseline regression lint mutation wheel-check docs clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test]'
	$(BIN)/python -m compileall -q nlhinf
	$(BIN)/python -m nlhinf.app.warm
	touch $(STAMP)

# The virtual environment alone (what `make test` builds first when it is missing): CI times it apart from the suite.
# Its last steps compile the package's bytecode (as a wheel's install does; an editable install does not) and the
# laws' kernels into numba's cache (nlhinf/app/warm.py, about 25 CPU-s once), so that no process of the suite or
# worker of a sweep compiles them again.
venv: $(STAMP)

# Two test processes (pytest-xdist), whole files to each so that a file's fixtures are built once. The slowest
# tests are listed at the end (the fast suite's budget is three minutes on two cores; @pytest.mark.slow marks
# what runs only in test-all).
TEST_PROCS ?= 2

test: $(STAMP)
	$(BIN)/python -m pytest -m "not slow" -n $(TEST_PROCS) --dist loadfile --durations=15

test-all: $(STAMP)
	$(BIN)/python -m pytest -n $(TEST_PROCS) --dist loadfile

# The benchmark: every shipped scenario x the four controllers x its seeds
# (32 unless the scenario file sets fewer), MCAP recordings, summary.json/csv,
# report.md with plots, under results/. BENCH_ARGS adds options, e.g.
# BENCH_ARGS="--seeds 8 --no-record".
bench: $(STAMP)
	$(BIN)/python -m nlhinf bench --out results --overwrite $(BENCH_ARGS)

# The studies the docs quote beside the bench (nlhinf/app/studies.py: two robustness profiles, the per-joint
# exponent study; about 10 min) into benchmarks/data/; `python -m nlhinf docs --committed` then renders them.
studies: $(STAMP)
	$(BIN)/python -m nlhinf.app.studies --rerun results/studies

# The speed measurements of docs/performance.md into benchmarks/data/performance.json (not the bench itself unless
# PERF_ARGS="--only bench"); `python -m nlhinf docs --committed` then rewrites the page's blocks.
perf: $(STAMP)
	$(BIN)/python benchmarks/performance.py $(PERF_ARGS)

# The CI regression baseline of the peak-error ratios (tests/app/test_regression.py checks it).
baseline: $(STAMP)
	$(BIN)/python -m nlhinf baseline benchmarks/data/baseline.json

# CI's regression on the peak-error ratios: a fresh run of the whole baseline subset (the 2-link's and the
# RM-10's) against benchmarks/data/baseline.json; the fast suite checks only the 2-link part.
regression: $(STAMP)
	$(BIN)/python -m nlhinf baseline --check benchmarks/data/baseline.json

# The wheel carries its data and runs anywhere: build it, install it alone in a fresh virtual
# environment, run a run and a one-seed sweep from /, then add the [viewer] extra and view the sweep.
WHEEL_DIR := build/wheel
wheel-check: $(STAMP)
	rm -rf $(WHEEL_DIR) build/wheel-venv build/wheel-bench build/wheel-view.rrd
	$(BIN)/python -m pip wheel --quiet --no-deps . -w $(WHEEL_DIR)
	$(PYTHON) -m venv build/wheel-venv
	build/wheel-venv/bin/python -m pip install --quiet $(WHEEL_DIR)/nlhinf-*.whl
	cd / && $(CURDIR)/build/wheel-venv/bin/nlhinf run two_link --controller pid --seed 0 > /dev/null
	cd / && $(CURDIR)/build/wheel-venv/bin/nlhinf bench two_link --seeds 1 --no-speed \
		--out $(CURDIR)/build/wheel-bench > /dev/null
	build/wheel-venv/bin/python -m pip install --quiet "$$(ls $(WHEEL_DIR)/nlhinf-*.whl)[viewer]"
	cd / && $(CURDIR)/build/wheel-venv/bin/nlhinf view $(CURDIR)/build/wheel-bench --scenario two_link --seed 0 \
		--save $(CURDIR)/build/wheel-view.rrd
	test -s build/wheel-view.rrd
	@echo "wheel-check: the installed wheel runs from / (run and bench; view with [viewer])"

# The pages of docs/ (MkDocs, Material theme, API reference from the docstrings) into build/site/,
# warnings as errors. Their tables are generated: `python -m nlhinf docs results` after `make bench`.
docs: $(STAMP)
	$(BIN)/python -m pip install --quiet -e '.[docs]'
	NO_MKDOCS_2_WARNING=1 $(BIN)/python -m mkdocs build --strict --site-dir build/site

# Plausible one-line bugs applied to a copy of the tree; each must make a test fail.
mutation: $(STAMP)
	$(BIN)/python benchmarks/tools/mutation.py

lint: $(STAMP)
	$(BIN)/python -m pip install --quiet ruff
	$(BIN)/ruff check nlhinf tests

clean:
	rm -rf $(VENV) results build .pytest_cache
