# pamc-torchrl: set-up, tests and recipes.
#
#   make setup       .venv + editable install of every extra (pinned) + a Vulkan driver SAPIEN can use
#   make test        setup (cheap when done), then pytest with the Vulkan env exported
#   make demo        recipes/demo.py
#   make benchmark   recipes/benchmark.py
#   make table       recipes/make_table.py: docs/results.md/.csv/.png (the paper's Table 1)
#   make train       recipes/train_all.py: every shipped weight from scratch, all stages in order (about 5.8 h here)
#   make train-vision  recipes/train_vision.py schedule=full env.scenario=families: phase 2 from scratch, every stage
#   make check-render  scripts/check_render.py (RGB + segmentation pictures, timings)
#   make lock        rewrite requirements/constraints.txt from .venv
#   make clean       remove caches (.cache, __pycache__, .pytest_cache); keeps .venv
#   make distclean   clean, and remove .venv
#
# Set-up is keyed on content: .venv/.pamc-setup-<hash of pyproject.toml + constraints>
# and .cache/vulkan/.setup-<hash of that + scripts/setup_vulkan.sh>, so a second
# `make setup` only compares two file names.

SHELL := /bin/bash
.SHELLFLAGS := -eu -o pipefail -c
.DEFAULT_GOAL := help

PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
PIP := $(PY) -m pip
CONSTRAINTS := requirements/constraints.txt
VK_DIR := .cache/vulkan
PYTEST_ARGS ?=
TABLE_ARGS ?=
TRAIN_ARGS ?=

hash = $(shell cat $(1) 2>/dev/null | sha256sum | cut -c1-12)
PY_KEY := $(call hash,pyproject.toml $(CONSTRAINTS))
VK_KEY := $(call hash,pyproject.toml $(CONSTRAINTS) scripts/setup_vulkan.sh scripts/check_render.py)
PY_STAMP := $(VENV)/.pamc-setup-$(PY_KEY)
VK_STAMP := $(VK_DIR)/.setup-$(VK_KEY)
CV_VERSION := $(shell sed -n 's/^opencv-contrib-python-headless==//p' $(CONSTRAINTS))

# Prefix for commands that render: exports VK_ICD_FILENAMES / LD_LIBRARY_PATH when
# scripts/setup_vulkan.sh installed the software driver (env.sh is empty otherwise).
WITH_VK := if [ -f $(VK_DIR)/env.sh ]; then . ./$(VK_DIR)/env.sh; fi;

export PIP_DISABLE_PIP_VERSION_CHECK := 1

.PHONY: help setup test demo benchmark table train train-vision check-render lock clean distclean

help:
	@sed -n '3,13s/^#  //p' Makefile

setup: $(PY_STAMP) $(VK_STAMP)

$(PY_STAMP):
	@if [ ! -x $(PY) ]; then echo "+ $(PYTHON) -m venv $(VENV)"; $(PYTHON) -m venv $(VENV); fi
	$(PIP) install -q --upgrade pip
	$(PIP) install -e '.[all,dev]' -c $(CONSTRAINTS)
	@# sapien depends on opencv-python, which writes the same cv2/ folder: make the
	@# contrib headless build (KCF, CSRT, TLD...) own it.
	@test -n "$(CV_VERSION)" || { echo "no opencv-contrib-python-headless pin in $(CONSTRAINTS)"; exit 1; }
	$(PIP) install -q --force-reinstall --no-deps opencv-contrib-python-headless==$(CV_VERSION)
	$(PY) -c "import cv2; \
	names = ['TrackerCSRT_create', 'TrackerKCF_create', 'TrackerMIL_create', 'legacy.TrackerTLD_create']; \
	missing = [n for n in names if not hasattr(cv2.legacy if n.startswith('legacy.') else cv2, n.split('.')[-1])]; \
	assert not missing, f'cv2 {cv2.__version__} lacks {missing}'; \
	print('cv2', cv2.__version__, 'has', ', '.join(names))"
	@rm -f $(VENV)/.pamc-setup-*
	@touch $@

$(VK_STAMP): | $(PY_STAMP)
	bash scripts/setup_vulkan.sh $(PY)
	@rm -f $(VK_DIR)/.setup-*
	@touch $@

test: setup
	$(WITH_VK) $(PY) -m pytest -x -q tests $(PYTEST_ARGS)

demo: setup
	$(WITH_VK) $(PY) recipes/demo.py

benchmark: setup
	$(WITH_VK) $(PY) recipes/benchmark.py

table: setup
	$(WITH_VK) $(PY) recipes/make_table.py $(TABLE_ARGS)

# Every shipped weight from scratch, one manifest (resumable: run it again after a crash or Ctrl-C);
# TRAIN_ARGS="export=true" copies the results into checkpoints/.
train: setup
	$(WITH_VK) $(PY) recipes/train_all.py $(TRAIN_ARGS)

# The shipped phase-2 system from scratch (resumable: run it again after a crash or Ctrl-C).
train-vision: setup
	$(WITH_VK) $(PY) recipes/train_vision.py schedule=full env.scenario=families output_dir=runs/train_vision_full $(TRAIN_ARGS)

check-render: setup
	$(WITH_VK) $(PY) scripts/check_render.py

# Rewrites the lock from what is installed in .venv (after changing pyproject.toml,
# e.g. `.venv/bin/pip install -e .[dev]`, then `make lock`).
lock:
	@test -x $(PY) || { echo "no $(VENV); run make setup"; exit 1; }
	@{ \
	echo "# Pinned lock of the versions that resolved in .venv (pip freeze --all --exclude-editable),"; \
	echo "# used by \`make setup\`: pip install -e .[all,dev] -c requirements/constraints.txt"; \
	echo "# Regenerate with \`make lock\` after changing dependencies in pyproject.toml."; \
	echo "#"; \
	echo "# Resolved on $$(. /etc/os-release; echo $$PRETTY_NAME) / CPython $$($(PY) -c 'import platform; print(platform.python_version())') / $$(uname -m), $$(date -u +%Y-%m-%d)."; \
	echo "# torch $$($(PY) -c 'import torch; print(torch.__version__)') is the CUDA build (CUDA $$($(PY) -c 'import torch; print(torch.version.cuda)')): PyPI has no CPU-only"; \
	echo "# torch wheel, and the CUDA build runs fine on CPU (the nvidia-* packages below are its CUDA libs)."; \
	echo "# opencv-python is pulled in by sapien; \`make setup\` reinstalls opencv-contrib-python-headless"; \
	echo "# afterwards (--force-reinstall --no-deps) so that the contrib build owns cv2/."; \
	echo "# pip itself is not pinned."; \
	$(PIP) freeze --all --exclude-editable | grep -viE '^(pip|pamc[-_]torchrl)(==| @)'; \
	} > $(CONSTRAINTS).new
	@mv $(CONSTRAINTS).new $(CONSTRAINTS)
	@echo "wrote $(CONSTRAINTS) ($$(grep -c '==' $(CONSTRAINTS)) pins)"

clean:
	rm -rf .cache .pytest_cache
	find . -path ./$(VENV) -prune -o \( -name __pycache__ -o -name '*.egg-info' \) -type d -print0 | xargs -0 rm -rf

distclean: clean
	rm -rf $(VENV)
