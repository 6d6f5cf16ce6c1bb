# Two commands for a fresh machine: `make run` (trim the built-in aircraft) and `make test`.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin

# Setting up ends by compiling the model kernels: numba's cache, and the compiled-ahead extension a trim
# starts with (rotortrim compile exits 1 without a C compiler: every command still runs, on numba's
# kernels, about 0.6 s slower to start).
$(BIN)/rotortrim: pyproject.toml
	$(PY) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q -e '.[dev,docs,jsbsim,fmi,control,sweep,dask]'
	$(BIN)/rotortrim compile || echo "make: rotortrim compile failed (see above); commands use numba's kernels"
	touch $@

.PHONY: setup run test lint bench paper docs
setup: $(BIN)/rotortrim

run: setup
	$(BIN)/rotortrim trim --aircraft bell206 --speed 0

test: setup
	$(BIN)/ruff check src tests benchmarks
	$(BIN)/python -m pytest

bench: setup
	$(BIN)/python benchmarks/bench.py

paper: setup
	$(BIN)/rotortrim paper --out out/paper

docs: setup
	NO_MKDOCS_2_WARNING=1 $(BIN)/mkdocs build --strict
