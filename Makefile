# Two commands set everything up on a fresh machine: `make run`, `make test`.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: run test lint clean system-deps test-deps

# Graphviz's dot draws the diagram; install it where we may (root + apt).
system-deps:
	@command -v dot >/dev/null 2>&1 || { \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then \
	    echo "installing graphviz (Debian package) for diagram drawing"; \
	    (apt-get update -qq && DEBIAN_FRONTEND=noninteractive \
	      apt-get install -y -qq graphviz >/dev/null) || \
	      echo "graphviz not installed: diagrams stay .dot only"; \
	  else echo "graphviz (dot) not found: diagrams stay .dot only"; fi; }

# Debian's chromium renders a saved Meshcat recording in one test (skipped
# without it); installed where we may.
test-deps:
	@command -v chromium >/dev/null 2>&1 || { \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then \
	    echo "installing chromium (Debian package) for the Meshcat test"; \
	    (apt-get update -qq && DEBIAN_FRONTEND=noninteractive \
	      apt-get install -y -qq chromium >/dev/null) || \
	      echo "chromium not installed: its test is skipped"; \
	  else echo "chromium not found: the Meshcat rendering test is skipped"; \
	  fi; }

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)

$(STAMP): $(BIN)/python pyproject.toml
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[test]"
	touch $(STAMP)

run: $(STAMP) system-deps
	MPLBACKEND=Agg $(BIN)/python scripts/run_diagram.py --plant flex2 --ctrl dynamic

test: $(STAMP) system-deps test-deps
	MPLBACKEND=Agg $(BIN)/python -m pytest -n auto

lint: $(STAMP)
	$(BIN)/ruff check drake_flex scripts tests benchmarks

clean:
	rm -rf $(VENV) results .pytest_cache
