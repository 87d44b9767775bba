# Thin targets; each is one documented command.
PY ?= python3

.PHONY: install demo test test-all lint bench

install:
	$(PY) -m pip install -q -e '.[test]'
	$(PY) -m pip install -q --no-deps mavproxy

demo: install
	aar demo

test: install
	$(PY) -m pytest -m "not slow"

test-all: install
	$(PY) -m pytest

lint:
	ruff check . && ruff format --check . && mypy fcs link

bench: install
	aar bench plant --json
