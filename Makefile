# quadshake — every target works from a fresh clone with only Python 3.11 and the package registries.
PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed-stamp
DEMO_DIR ?= $(shell mktemp -d -t quadshake-demo-XXXXXX)

.PHONY: install test test-fast lint demo bench chaos clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[dev,cluster]'
	touch $(STAMP)

install: $(STAMP)

lint: install
	$(BIN)/ruff check quadshake_cli tests bench
	$(BIN)/ruff format --check quadshake_cli tests bench
	$(BIN)/python -m pytest -q -p no:cacheprovider -n 0 tests/test_layers.py  # the import contract (layers)

# bytecode caching on even where PYTHONDONTWRITEBYTECODE is set (these machines set it): otherwise each
# worker, each later run and each CLI subprocess compiles its modules again (~3 s of CPU per worker)
test: install lint
	env -u PYTHONDONTWRITEBYTECODE $(BIN)/python -m pytest

# the development lane: no slow tests (whole sessions, UDP against the emulator), stop at the first failure
test-fast: install
	$(BIN)/python -m pytest -m "not slow" -x

demo: install
	$(BIN)/python bench/demo.py --dir $(DEMO_DIR)

bench: install
	$(BIN)/python bench/run_all.py

# 50 random SIGKILLs of a session (some resumes killed again), each checked against the
# uninterrupted run of the same seed (tests/study/test_chaos.py; `make test` runs 3).
chaos: install
	QUADSHAKE_CHAOS_KILLS=50 $(BIN)/python -m pytest -n 0 tests/study/test_chaos.py -q

clean:
	rm -rf $(VENV) build dist .pytest_cache .ruff_cache
