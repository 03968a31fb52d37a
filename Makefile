# alpha69: both quick-start commands create or reuse .venv and install the project into it.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: run test check-long bench docs clean

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q -e '.[dev,jsbsim,sweep,formal]'
	touch $(STAMP)

run: $(STAMP)
	$(BIN)/alpha69 run

test: $(STAMP)
	$(BIN)/python -m pytest -n 2 -q

check-long: $(STAMP)
	HYPOTHESIS_PROFILE=long $(BIN)/python -m pytest -n 2 -q

bench: $(STAMP)
	$(BIN)/python bench/run.py
	$(BIN)/python bench/lanes.py

docs: $(STAMP)
	$(BIN)/alpha69 docs

clean:
	rm -rf build .pytest_cache .hypothesis
