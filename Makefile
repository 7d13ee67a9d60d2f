# tripod: developer entry points.  `make demo` and `make test` create .venv when it is missing.
#
#   make demo          forces along the packaging move, the time-optimal move, the figures, the
#                      controller comparison
#   make test          ruff and lint-imports (the layering), the whole pytest suite, then the
#                      quick tracking benchmark with its regression guard
#                      (benchmarks/tracking.py --quick --guard)
#   make bench         benchmarks/dynamics_speed.py (microseconds per dynamics call)
#   make tune          the classical gains on the training episodes (about 8 CPU-minutes)
#   make tracking      the full tracking benchmark of docs/tracking.md (1204 episodes, 17 min on one core)
#   make train         the trainings of docs/rl.md's comparison: SAC, PPO and TQC, 5 seeds each
#                      (Ray Tune sweeps v1_sac, v1_onpolicy, v1_tqc; 1 h 17 min, 14-33 min per
#                      PPO run and 34-49 min per TQC run on the shared 2-core machine,
#                      docs/rl.md; runs/sweeps/)
#   make train-more    the further sweep of docs/rl.md: SAC on the paper's law (v1_paper_base)
#   make compare       the comparison of docs/rl.md from the runs of `make train`
#   make compare-paper-base  the SAC residual on the paper's law against its base and dob
#   make viewer-shots  the viewer's browser tests, keeping their screenshots in docs/figures
#                      (docs/viewer.md; needs Chromium: apt-get install chromium)
#   make clean         caches and build artefacts (keeps .venv and docs/figures)
#   make distclean     clean, and remove .venv

PY ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
# A CPU build of torch 2.13.0 lies on the development and CI machines; installing it first keeps
# pip from resolving `torch` (from the rl extra) to a CUDA build of several GB.
TORCH_PIN ?= torch==2.13.0
FIGURES_DIR ?= docs/figures

.PHONY: tune tracking train train-more compare compare-paper-base viewer-shots
.PHONY: all demo demo-forces demo-time-optimal demo-figures demo-control test lint pytest bench clean distclean \
	venv params-md

all: test

venv: $(STAMP)

# The C sources are prerequisites too: after a change of the compiled plant (a pull, an edit),
# `make test` and `make demo` rebuild the extension instead of running a stale one.
$(STAMP): pyproject.toml setup.py $(wildcard tripod/model/_csrc/*.c tripod/model/_csrc/*.h)
	test -x $(BIN)/python || $(PY) -m venv $(VENV)
	$(BIN)/pip install $(TORCH_PIN)
	$(BIN)/pip install -e '.[rl,dev,mujoco,sweep,viz]'
	touch $@

demo: demo-forces demo-time-optimal demo-figures demo-control

demo-forces: $(STAMP)
	$(BIN)/tripod forces --model full --tau 3.2 --samples 33

# The fastest packaging move within the LA36 ratings (docs/time_optimal.md; about 3 s).
demo-time-optimal: $(STAMP)
	$(BIN)/tripod optimize-time --model full --margin 1.0 --samples 11

demo-figures: $(STAMP)
	$(BIN)/tripod figures --out $(FIGURES_DIR)

# The comparison of controllers (docs/conventions.md sections 5 and 6): each controller on the
# packaging move (nominal full plant, 1 kHz), tracking error / forces / voltages against time
# (docs/tracking.md).
demo-control: $(STAMP)
	$(BIN)/tripod control --out $(FIGURES_DIR)

test: lint pytest
	$(BIN)/python benchmarks/tracking.py --quick --json build/tracking_quick.json --guard

lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/lint-imports

pytest: $(STAMP)
	$(BIN)/python -m pytest -q

compare-paper-base: $(STAMP)
	$(BIN)/python -m agents.compare --group sac-on-paper $(PAPER_BASE_RUNS) \
		--baselines compensating-reduced dob --episodes 20 --jobs 2 \
		--json docs/data/rl_comparison_paper_base.json \
		--markdown docs/data/rl_comparison_paper_base.md

viewer-shots: $(STAMP)
	TRIPOD_VIEWER_SHOTS=$(FIGURES_DIR) $(BIN)/python -m pytest -q tests/viz/test_browser.py

bench: $(STAMP)
	$(BIN)/python benchmarks/dynamics_speed.py

# The parameter table of README.md, regenerated from tripod.parameters.PARAMETER_INFO.
params-md: $(STAMP)
	@$(BIN)/python -m tripod.cli params --markdown

clean:
	rm -rf build dist *.egg-info .pytest_cache .ruff_cache .hypothesis .coverage htmlcov
	find . -path ./$(VENV) -prune -o -name __pycache__ -type d -print -exec rm -rf {} +

distclean: clean
	rm -rf $(VENV)

tune: $(STAMP)
	$(BIN)/python benchmarks/tune_baselines.py

tracking: $(STAMP)
	$(BIN)/python benchmarks/tracking.py --json docs/data/tracking_full.json \
		--extras-json docs/data/tracking_extras.json

SWEEPS := v1_sac v1_onpolicy v1_tqc
MORE_SWEEPS := v1_paper_base
# The sweeps of $(1), one after the other, 2 trials at a time (2 cores).
define run_sweeps
	for s in $(1); do \
		$(BIN)/python -m agents.sweep --config agents/sweeps/$$s.yml --max-concurrent 2 \
			--cpus-per-trial 1 || exit 1; \
	done
endef

train: $(STAMP)
	$(call run_sweeps,$(SWEEPS))

train-more: $(STAMP)
	$(call run_sweeps,$(MORE_SWEEPS))

RUNS := runs/sweeps
SAC_RUNS ?= $(RUNS)/v1_sac/runs/sac_seed*
PPO_RUNS ?= $(RUNS)/v1_onpolicy/runs/ppo_seed*
TQC_RUNS ?= $(RUNS)/v1_tqc/runs/tqc_seed*
PAPER_BASE_RUNS ?= $(RUNS)/v1_paper_base/runs/sac_seed*
compare: $(STAMP)
	$(BIN)/python -m agents.compare --group sac $(SAC_RUNS) --group ppo $(PPO_RUNS) \
		--group tqc $(TQC_RUNS) --episodes 20 --jobs 2 \
		--json docs/data/rl_comparison.json --markdown docs/data/rl_comparison.md \
		--profile docs/figures/rl_profile_combined.png
	$(BIN)/python -m agents.evaluate --baselines --baseline-dts 0.01 --split validation \
		--conditions combined --episodes 10 --json docs/data/rl_validation_baselines.json
	$(BIN)/python -m agents.curves $(SAC_RUNS) $(PPO_RUNS) $(TQC_RUNS) --out docs/figures/rl_curves.png \
		--json docs/data/rl_curves.json --reference-rows docs/data/rl_validation_baselines.json \
		--reference-controllers dob@10ms adaptive@10ms
