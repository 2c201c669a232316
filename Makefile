# Two commands set everything up on a fresh machine: `make train` and `make test`.
# Each builds .venv on first use: torch 2.13.0 (CPU build) first, then rlpipe with its extras.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
comma  := ,
EXTRAS ?= dev
STAMP  := $(VENV)/.installed-$(subst $(comma),-,$(EXTRAS))
export MUJOCO_GL ?= osmesa
export PYOPENGL_PLATFORM ?= osmesa

.PHONY: train test bench lint format clean

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet torch==2.13.0
	$(BIN)/python -m pip install --quiet -e ".[$(EXTRAS)]"
	touch $@

train: $(STAMP)
	$(BIN)/rlpipe train experiment=lander_dqn

test: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/python -m pytest -q --durations=15

bench:  # SB3 for the comparison, Ray for the scaling figures
	$(MAKE) EXTRAS=dev,bench,distributed $(VENV)/.installed-dev-bench-distributed
	$(BIN)/python -m bench.run_all

lint format: $(STAMP)
	$(BIN)/ruff format .
	$(BIN)/ruff check --fix .

clean:
	rm -rf $(VENV) runs .pytest_cache
