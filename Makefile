# spline-cli: `make demo` converts the bundled samples, `make test` runs the tests.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test golden lint clean bench

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[test]'
	touch $(STAMP)

## demo: convert every case in samples/cases.txt into build/ (SVG and CSV)
demo: $(STAMP)
	$(BIN)/python samples/run_cases.py build

## test: the whole test suite
test: $(STAMP)
	OPENBLAS_NUM_THREADS=1 $(BIN)/python -m pytest -q

## golden: regenerate tests/golden/ on purpose; review `git diff tests/golden` before committing
golden: $(STAMP)
	$(BIN)/python samples/run_cases.py tests/golden

## bench: the benchmark of issue 3 (long: 1M and 10M points); writes bench/RESULTS.md
bench: $(STAMP)
	$(BIN)/python bench/run.py --write-results

lint: $(STAMP)
	$(BIN)/ruff check spline_cli tests samples

clean:
	rm -rf build $(VENV) *.egg-info
