# Set-up and the two main jobs; every target creates the virtual environment if needed.
VENV ?= .venv
PY := $(VENV)/bin/python

.PHONY: run test lint bench clean

$(VENV)/.installed: pyproject.toml plugins/cogarch-gwr/pyproject.toml
	python3 -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e ".[test]"
	$(PY) -m pip install --quiet -e plugins/cogarch-gwr
	touch $@

run: $(VENV)/.installed
	$(VENV)/bin/cogarch run --out runs/thesis

test: $(VENV)/.installed
	$(VENV)/bin/ruff check cogarch tests plugins
	$(PY) -m pytest

bench: $(VENV)/.installed
	$(VENV)/bin/cogarch bench learning --body kinematic --seeds 5 --iterations 50 --json

clean:
	rm -rf $(VENV) runs
