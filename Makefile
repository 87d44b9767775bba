# Thin targets; each is one documented command.
PY ?= python3

.PHONY: install install-dev demo test test-all lint bench

install:
	$(PY) -m pip install -q -e '.[test]'
	$(PY) -m pip install -q --no-deps mavproxy

demo: install
	aar demo

test: install
	$(PY) -m pytest -m "not slow"

test-all: install
	$(PY) -m pytest

install-dev:
	$(PY) -m pip install -q -e '.[dev]'

lint: install-dev
	$(PY) -m ruff check . && $(PY) -m ruff format --check . && $(PY) -m mypy fcs link plant_sim tools

bench: install
	aar bench plant --json
