# The two user commands are `make demo` and `make test`; both build .venv first.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
# Each step's stamp makes `make venv` a no-op until that step's inputs change.
REQUIREMENTS_STAMP := $(VENV)/.requirements-stamp
INSTALL_STAMP := $(VENV)/.install-stamp
KERNELS_STAMP := $(VENV)/.kernels-stamp
CORE_SOURCES := $(shell find ratmotion_ros/core -name "*.py")

.PHONY: venv test demo lint bench clean

venv: $(KERNELS_STAMP)

$(REQUIREMENTS_STAMP): requirements.txt
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -r requirements.txt
	touch $@

# The package itself, editable: source edits take effect without reinstalling, and the console
# scripts (ratmotion_bag, ratmotion_node, ratmotion_report) go to .venv/bin.
$(INSTALL_STAMP): $(REQUIREMENTS_STAMP) setup.py setup.cfg
	$(PY) -m pip install --quiet --no-deps --editable .
	touch $@

# numba compiles every kernel variant once (saying so) and caches it beside the sources; a
# changed core source needs its kernels compiled again.
$(KERNELS_STAMP): $(INSTALL_STAMP) $(CORE_SOURCES)
	$(PY) -c 'from ratmotion_ros.core.warm_up import warm_up; warm_up(print)'
	touch $@

test: venv
	$(PY) -m pytest test

demo: venv
	$(PY) -m ratmotion_ros.tools.demo

bench: venv
	$(PY) benchmarks/bench_core.py

clean:
	rm -rf $(VENV) build install log demo_output
