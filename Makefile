VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: run run-drainage test test-slow bench clean

$(STAMP): pyproject.toml
	python3 -m venv $(VENV)
	$(PY) -m pip install --upgrade pip >/dev/null
	$(PY) -m pip install -e '.[test]'
	touch $(STAMP)

run: $(STAMP)
	$(VENV)/bin/eqsolve --heel 0:5:90 --out results/run

run-drainage: $(STAMP)
	$(VENV)/bin/eqsolve --heel 0:5:90 --method drainage --out results/run-drainage

# -n auto --dist loadfile (pytest-xdist): one worker a core, each test module on one
# worker so that its module fixtures are built once; it halves the wall on 2 cores.
test: $(STAMP)
	$(PY) -m pytest -q -n auto --dist loadfile

test-slow: $(STAMP)
	$(PY) -m pytest -q -m slow -n auto --dist loadfile

bench: $(STAMP)
	$(PY) benchmarks/run_all.py

clean:
	rm -rf $(VENV)
