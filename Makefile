# Two-command quickstart: `make reproduce` and `make test`. Both create .venv when missing.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
CORES  ?= all

.PHONY: kernels reproduce ablation test test-browser test-slurm bench bench-cgal lint clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

# Reinstall whenever pyproject.toml changes. pip byte-compiles serially (48 of its 86 s on a fresh
# clone here); compileall does the same on every core (26 s), and the project's own packages
# too, which every job process imports and nothing would cache where PYTHONDONTWRITEBYTECODE is
# set. Like pip, it skips a file that does not compile (its output is a cache, not the install).
$(STAMP): pyproject.toml | $(BIN)/python
	$(BIN)/pip install --quiet --no-compile -e ".[test]"
	$(BIN)/python -m compileall -q -j 0 $$($(BIN)/python -c "import sysconfig as s; print(*sorted({s.get_path('purelib'), s.get_path('platlib')}))") swfg baselines >/dev/null || true
	touch $@

# The numba kernels compiled ahead of time into swfg/_kernels*.so (swfg/jit.py): an extraction
# then never loads numba (~130 MB and 0.5-1 s a process). Checked at every make (~0.2 s) and
# rebuilt when missing or stale (a kernel module edited, another CPU). It needs a C compiler
# (Debian's gcc, installed when missing); should the build fail all the same, numba compiles the
# kernels when first used, as without it, and the reason is kept in .venv/.kernels-failed.
KERNELS_FAILED := $(VENV)/.kernels-failed
kernels: $(STAMP)
	@command -v cc >/dev/null || { apt-get update -q && DEBIAN_FRONTEND=noninteractive apt-get install -y -q gcc; } || true
	@$(BIN)/python -m swfg.jit --if-needed 2>$(KERNELS_FAILED) && rm -f $(KERNELS_FAILED) || \
	  echo "warning: the kernels were not compiled ahead of time ($(KERNELS_FAILED)); numba compiles them when first used"

reproduce: kernels
	$(BIN)/snakemake --cores $(CORES) --profile workflow/profiles/default
	$(BIN)/snakemake --cores 1 --profile workflow/profiles/default --report results/report.html

# The ablation of SWFG's steps (issue #16; config `ablation:`), with its own report page. Not in
# `make reproduce` unless `ablation: {enabled: true}`: it runs SWFG seven more times per model.
ablation: kernels
	$(BIN)/snakemake --cores $(CORES) --profile workflow/profiles/default ablation
	$(BIN)/snakemake --cores 1 --profile workflow/profiles/default --report results/report_ablation.html ablation

# pytest exits 5 when it collects nothing; that must fail CI, and it does (any non-zero fails make).
test: kernels
	$(BIN)/python -m pytest -q

# The headless-browser check of `swfg view` pages (Debian's chromium; installed when missing).
test-browser: kernels
	command -v chromium >/dev/null || { apt-get update && DEBIAN_FRONTEND=noninteractive apt-get install -y chromium; }
	command -v chromium >/dev/null
	$(BIN)/python -m pytest -q -m browser tests/test_view.py

# A real SLURM run: Debian's slurm + munge (installed when missing), a one-node cluster on this
# machine (tests/slurm/start.sh, idempotent), the executor plugin, then tests/test_slurm.py only.
SLURM_STAMP := $(VENV)/.slurm-installed
$(SLURM_STAMP): $(STAMP)
	$(BIN)/pip install --quiet -e ".[test,slurm]"
	touch $@

test-slurm: kernels $(SLURM_STAMP)  # kernels: phony, so not a prerequisite of the stamp (it would reinstall every time)
	command -v slurmctld >/dev/null && command -v slurmd >/dev/null && command -v munged >/dev/null || \
	  { apt-get update && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends slurmctld slurmd slurm-client munge; }
	bash tests/slurm/start.sh
	SWFG_REQUIRE_SLURM=1 $(BIN)/python -m pytest -q -m slurm tests/test_slurm.py

bench: kernels
	$(BIN)/python -m bench.run $(TOPICS)

# VSA beside CGAL's (Debian's header-only CGAL; the driver is compiled by the benchmark itself)
bench-cgal: kernels
	command -v g++ >/dev/null && test -f /usr/include/CGAL/Variational_shape_approximation.h || \
		(apt-get update -q && DEBIAN_FRONTEND=noninteractive apt-get install -y -q g++ libcgal-dev libeigen3-dev libgmp-dev libmpfr-dev)
	$(BIN)/python -m bench.run cgal

lint: $(STAMP)
	$(BIN)/snakemake --lint

clean:
	rm -rf results .snakemake
