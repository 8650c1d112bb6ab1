# quadshake — every target works from a fresh clone with only Python 3.11 and the package registries.
PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed-stamp
DEMO_DIR ?= $(shell mktemp -d -t quadshake-demo-XXXXXX)

.PHONY: install test lint demo bench clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[dev,cluster]'
	touch $(STAMP)

install: $(STAMP)

lint: install
	$(BIN)/ruff check quadshake_cli tests bench
	$(BIN)/ruff format --check quadshake_cli tests bench

test: install lint
	$(BIN)/python -m pytest

demo: install
	$(BIN)/python bench/demo.py --dir $(DEMO_DIR)

bench: install
	$(BIN)/python bench/run_all.py

clean:
	rm -rf $(VENV) build dist .pytest_cache .ruff_cache
