# Two commands for a fresh machine: `make run` (trim the built-in aircraft) and `make test`.
# Installs take the tested versions of constraints.txt (scripts/install.sh: uv when it can be had, else pip).
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
# what running needs is the package alone; the tests, the docs and the foreign-model adapters need the rest
EXTRAS := dev,docs,jsbsim,fmi,control,sweep,dask

# Setting up ends by compiling the model kernels: numba's cache, and the compiled-ahead extension a trim
# starts with (rotortrim compile exits 1 without a C compiler: every command still runs, on numba's
# kernels, about 0.6 s slower to start).
$(VENV)/.installed-run: pyproject.toml constraints.txt scripts/install.sh
	test -x $(BIN)/python || $(PY) -m venv $(VENV)
	scripts/install.sh $(VENV) -e .
	$(BIN)/rotortrim compile || echo "make: rotortrim compile failed (see above); commands use numba's kernels"
	touch $@

$(VENV)/.installed-test: $(VENV)/.installed-run
	scripts/install.sh $(VENV) -e '.[$(EXTRAS)]'
	touch $@

.PHONY: setup setup-test run test test-portable test-latest constraints lint bench atlas paper docs
setup: $(VENV)/.installed-run
setup-test: $(VENV)/.installed-test

run: setup
	$(BIN)/rotortrim trim --aircraft bell206 --speed 0

test: setup-test
	$(BIN)/ruff check src tests benchmarks
	$(BIN)/python -m mypy
	$(BIN)/python -m pytest --cov=rotortrim --cov-report=term:skip-covered

# the suite under every BLAS kernel set this CPU runs, numba's generic CPU, and numba's kernels alone
# (no compiled-ahead extension); one line per variant, the log of each in out/portable/
test-portable: setup-test
	scripts/test_portable.sh $(BIN)/python

# the suite on the newest releases of every dependency, in a venv of its own (.venv-latest); if it passes,
# `make constraints VENV=.venv-latest` makes them the tested set
test-latest:
	test -x .venv-latest/bin/python || $(PY) -m venv .venv-latest
	ROTORTRIM_CONSTRAINTS= scripts/install.sh .venv-latest --upgrade -e '.[$(EXTRAS)]'
	.venv-latest/bin/rotortrim compile || true
	.venv-latest/bin/ruff check src tests benchmarks
	.venv-latest/bin/python -m mypy
	.venv-latest/bin/python -m pytest

# write constraints.txt from $(VENV) (run after the suite passed there)
constraints:
	$(BIN)/python scripts/freeze_constraints.py > constraints.txt.tmp && mv constraints.txt.tmp constraints.txt

lint: setup-test
	$(BIN)/ruff check src tests benchmarks
	$(BIN)/python -m mypy

bench: setup-test
	$(BIN)/python benchmarks/bench.py

# the robustness atlas (issue 24): every aircraft's Monte-Carlo variants over the envelope, from zero and along
# sweeps, on all cores; the table, the cost and out/atlas/failures.json (docs/performance.md, docs/validation.md)
atlas: setup-test
	$(BIN)/python benchmarks/atlas.py --out out/atlas

paper: setup
	$(BIN)/rotortrim paper --out out/paper

docs: setup-test
	NO_MKDOCS_2_WARNING=1 $(BIN)/mkdocs build --strict
