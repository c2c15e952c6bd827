# The two commands: `make test` and `make bench`. Both create the virtual
# environment and install the package on first use, from nothing.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed-stamp
SEEDS  ?= 16
PAPER_SEEDS ?= 4

.PHONY: test test-all bench lint clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $(STAMP)

test: $(STAMP)
	$(BIN)/python -m pytest -m "not slow"

test-all: $(STAMP)
	$(BIN)/python -m pytest

# Until the benchmark runner lands: every controller on the same perturbed
# plants of each shipped scenario, medians and paired peak-error ratios.
bench: $(STAMP)
	$(BIN)/python -m nlhinf compare two_link --seeds $(SEEDS)
	$(BIN)/python -m nlhinf compare two_link_paper --seeds $(PAPER_SEEDS)
	$(BIN)/python -m nlhinf compare rm10 --seeds $(SEEDS)
	$(BIN)/python -m nlhinf compare rm10_rule --seeds $(SEEDS)
	$(BIN)/python -m nlhinf compare rm10_gearless --seeds $(SEEDS)

lint: $(STAMP)
	$(BIN)/python -m pip install --quiet ruff
	$(BIN)/ruff check nlhinf tests

clean:
	rm -rf $(VENV) results .pytest_cache
