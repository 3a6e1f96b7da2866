# The two user commands are `make demo` and `make test`; both build .venv first.
PYTHON ?= python3
VENV := .venv
STAMP := $(VENV)/.requirements-stamp
PY := $(VENV)/bin/python

.PHONY: venv test demo lint bench clean

venv: $(STAMP)

# The stamp makes `make venv` a no-op until requirements.txt changes.
$(STAMP): requirements.txt
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -r requirements.txt
	touch $(STAMP)

test: venv
	$(PY) -m pytest test

demo: venv
	$(PY) -m ratmotion_ros.tools.demo

bench: venv
	$(PY) benchmarks/bench_core.py

clean:
	rm -rf $(VENV) build install log demo_output
