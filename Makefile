# spline-cli: `make demo` converts the bundled samples, `make test` runs the tests.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
## Two stamps in one venv: the package alone (what demo, golden and bench need),
## then the test extras on top (test, fuzz, lint, gallery). Each is redone when
## pyproject.toml changes; `make test` on a fresh clone makes both.
STAMP := $(VENV)/.installed
TEST_STAMP := $(VENV)/.installed-test

.PHONY: demo test fuzz golden lint clean bench

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e .
	touch $(STAMP)

$(TEST_STAMP): $(STAMP)
	$(BIN)/pip install --quiet -e '.[test]'
	touch $(TEST_STAMP)

## demo: convert every case in samples/cases.txt into build/ (SVG and CSV); needs only the package
demo: $(STAMP)
	$(BIN)/python samples/run_cases.py build

## test: the whole test suite, spread over the cores there are (pytest-xdist)
test: $(TEST_STAMP)
	OPENBLAS_NUM_THREADS=1 $(BIN)/python -m pytest -q -n auto

## fuzz: the property tests of issue 4 with many random examples (SPLINE_FUZZ_EXAMPLES each, default 5000)
fuzz: $(TEST_STAMP)
	SPLINE_FUZZ=1 OPENBLAS_NUM_THREADS=1 $(BIN)/python -m pytest -q -s tests/test_properties.py

## golden: regenerate tests/golden/ on purpose; review `git diff tests/golden` before committing
golden: $(STAMP)
	$(BIN)/python samples/run_cases.py tests/golden

## bench: the benchmarks of issues 3, 10 and 13 (long: 1M and 10M points); writes bench/RESULTS.md.
## It measures spline-cli as users install it: a regular (not editable) install
## in its own venv, with compiled bytecode. One group alone: make bench BENCH_ARGS="--only issue13"
## (issue 13's table, a few minutes).
BENCH_VENV := bench/.venv
BENCH_ARGS ?=
bench: $(STAMP)
	rm -rf $(BENCH_VENV)
	$(PYTHON) -m venv $(BENCH_VENV)
	$(BENCH_VENV)/bin/pip install --quiet '.[dask]' scipy  # scipy: the peer script; dask: the Dask recipe's row
	env -u PYTHONDONTWRITEBYTECODE $(BENCH_VENV)/bin/python bench/run.py --write-results $(BENCH_ARGS)

lint: $(TEST_STAMP)
	$(BIN)/ruff check spline_cli tests samples

## gallery: every curve type x end policy, the tensions, and two curvature combs, into docs/ (SVG and PNG)
.PHONY: gallery
gallery: $(TEST_STAMP)
	$(BIN)/python docs/make_gallery.py docs

## fit-pictures: the two pictures of spline-cli fit in docs/fit/ (input points, fitted pieces, joints)
.PHONY: fit-pictures
fit-pictures: $(TEST_STAMP)
	$(BIN)/spline-cli fit samples/gps-hike.csv --tolerance 5 --draw-input --show joints --svg-style path \
	    --width 800 --stroke-width 3 --background white -o docs/fit/gps-hike.png
	$(BIN)/spline-cli fit samples/pen-hey.csv --tolerance 1 --draw-input --show points,joints --svg-style path \
	    --width 800 --stroke-width 1 --y-down --background white -o docs/fit/pen-hey.png

## dist: build the sdist and the wheel into dist/ (python -m build) and check them (twine check)
DEV_STAMP := $(VENV)/.installed-dev
.PHONY: dist dist-test
$(DEV_STAMP): $(TEST_STAMP)
	$(BIN)/pip install --quiet -e '.[test,dev]'
	touch $(DEV_STAMP)

dist: $(DEV_STAMP)
	rm -rf dist
	$(BIN)/python -m build --outdir dist .
	$(BIN)/twine check --strict dist/*

## dist-test: install the built wheel into a fresh venv and run it (CI runs it after make test)
dist-test: dist
	PYTHON=$(PYTHON) bash tests/dist_check.sh dist

clean:
	rm -rf build dist $(VENV) *.egg-info
