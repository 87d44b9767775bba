# Thin targets; each is one documented command.
PY ?= python3

.PHONY: install install-dev demo test test-all lint bench

# The package's bytecode written once (compileall): an editable install writes none, and where
# PYTHONDONTWRITEBYTECODE is set no import does, so every process compiled the sources again
# (0.1 s of each start; docs/performance.md, "Start-up and exit")
install:
	$(PY) -m pip install -q -e '.[test]'
	$(PY) -m pip install -q --no-deps mavproxy
	$(PY) -m compileall -q fcs plant_sim link tools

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
