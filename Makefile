# Set-up and the two main jobs; every target creates the virtual environment if needed.
VENV ?= .venv
PY := $(VENV)/bin/python

.PHONY: run test test-quick lint bench clean chromium

# torch's CPU build goes in first (pinned as cogarch-gym's peers extra pins it), so that pip
# pulls no CUDA build for Stable-Baselines3.
$(VENV)/.installed: pyproject.toml plugins/cogarch-gwr/pyproject.toml plugins/cogarch-gym/pyproject.toml
	python3 -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e ".[test]"
	$(PY) -m pip install --quiet -e plugins/cogarch-gwr
	$(PY) -m pip install --quiet torch==2.13.0
	$(PY) -m pip install --quiet -e "plugins/cogarch-gym[peers]"
	touch $@

run: $(VENV)/.installed
	$(VENV)/bin/cogarch run --out runs/thesis --overwrite

# headless Chromium (Debian's package, as root) for the viewer's browser tests; skipped without it.
# Only chromium, its driver and what they depend on are installed (no recommends); apt's output
# goes to $(APT_LOG).
APT_LOG ?= /tmp/cogarch-apt.log
chromium:
	@command -v chromium >/dev/null || { echo "installing Debian's chromium with apt-get (log: $(APT_LOG))"; \
		(apt-get update && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
		chromium chromium-driver) >$(APT_LOG) 2>&1; } || echo "no chromium: browser tests skip"

# the whole suite, as CI runs it, on two workers (pytest-xdist): on two cores its 1,300 tests
# took 5 min 52 s against 11 min 13 s in one process (docs/performance.md)
test: $(VENV)/.installed chromium
	$(VENV)/bin/ruff check cogarch tests plugins
	$(VENV)/bin/mypy
	$(PY) -m pytest -n 2

# while working: the suite without the tests marked slow (30 of them, about 60% of its time)
test-quick: $(VENV)/.installed
	$(VENV)/bin/ruff check cogarch tests plugins
	$(VENV)/bin/mypy
	$(PY) -m pytest -n 2 -m "not slow"

bench: $(VENV)/.installed
	$(VENV)/bin/cogarch bench learning --body kinematic --seeds 5 --iterations 50 --json

clean:
	rm -rf $(VENV) runs
