# Thin wrapper over the Python entry points; pytest owns test orchestration.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

.PHONY: setup test sim bench verilog synth calibrate clean

setup: $(STAMP)

# The virtual environment is created with pip on first use; re-installed when pyproject changes.
$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[synth]'
	touch $(STAMP)

test: $(STAMP)
	$(PY) -m pytest $(PYTEST_ARGS)

# Until the evolution systems exist: the cycle-accurate free roll on Verilator, with its trace.
sim: $(STAMP)
	$(VENV)/bin/evohw freeroll --engine rtl --plot build/freeroll.png $(SIM_ARGS)

bench: $(STAMP)
	$(VENV)/bin/evohw bench $(BENCH_ARGS)

synth: $(STAMP)
	$(VENV)/bin/evohw synth $(SYNTH_ARGS)

calibrate: $(STAMP)
	$(PY) -m sim.calibrate

clean:
	rm -rf build .pytest_cache
