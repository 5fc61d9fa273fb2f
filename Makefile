# Two-command quickstart: `make reproduce` and `make test`. Both create .venv when missing.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
CORES  ?= all

.PHONY: reproduce test test-browser test-slurm bench lint clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

# Reinstall whenever pyproject.toml changes.
$(STAMP): pyproject.toml | $(BIN)/python
	$(BIN)/pip install --quiet -e ".[test]"
	touch $@

reproduce: $(STAMP)
	$(BIN)/snakemake --cores $(CORES) --profile workflow/profiles/default
	$(BIN)/snakemake --cores 1 --profile workflow/profiles/default --report results/report.html

# pytest exits 5 when it collects nothing; that must fail CI, and it does (any non-zero fails make).
test: $(STAMP)
	$(BIN)/python -m pytest -q

# The headless-browser check of `swfg view` pages (Debian's chromium; installed when missing).
test-browser: $(STAMP)
	command -v chromium >/dev/null || { apt-get update && DEBIAN_FRONTEND=noninteractive apt-get install -y chromium; }
	command -v chromium >/dev/null
	$(BIN)/python -m pytest -q -m browser tests/test_view.py

bench: $(STAMP)
	$(BIN)/python -m bench.run $(TOPICS)

lint: $(STAMP)
	$(BIN)/snakemake --lint

clean:
	rm -rf results .snakemake
