# Two commands set everything up on a fresh machine: `make run`, `make test`.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: run test lint docs clean system-deps test-deps

# apt_install COMMAND PACKAGE WHY: install a Debian package where we may
# (root + apt) when COMMAND is missing; otherwise say what goes without it.
define apt_install
	@command -v $(1) >/dev/null 2>&1 || { \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then \
	    echo "installing $(2) (Debian package) $(3)"; \
	    (apt-get update -qq && DEBIAN_FRONTEND=noninteractive \
	      apt-get install -y -qq $(2) >/dev/null) || \
	      echo "$(2) not installed: $(4)"; \
	  else echo "$(1) not found: $(4)"; fi; }
endef

# Graphviz's dot draws the diagram.
system-deps:
	$(call apt_install,dot,graphviz,for diagram drawing,diagrams stay .dot only)

# Debian's chromium renders a saved Meshcat recording in one test.
test-deps:
	$(call apt_install,chromium,chromium,for the Meshcat test,the Meshcat rendering test is skipped)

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

# The API reference and docs/ as a site in site/ (strict: warnings fail).
docs: $(STAMP)
	$(BIN)/mkdocs build --strict

lint: $(STAMP)
	$(BIN)/ruff check drake_flex scripts tests benchmarks examples

clean:
	rm -rf $(VENV) results site .pytest_cache
