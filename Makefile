# Two commands set everything up on a fresh machine: `make train` and `make test`.
# Each first checks the system libraries (scripts/system_deps.sh: OSMesa for off-screen MuJoCo
# rendering, installed with apt-get where it can be), then builds .venv on first use: torch
# 2.13.0 first, then rlpipe with its extras.
# torch comes from pip's configured index unless TORCH_INDEX_URL names another, e.g.
#   make train TORCH_INDEX_URL=https://download.pytorch.org/whl/cpu    (the CPU build, ~200 MB)
# PyPI's default Linux wheel of torch is the CUDA build (several GB); the install says which
# build it got.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
comma  := ,
EXTRAS ?= dev
TORCH_VERSION ?= 2.13.0
TORCH_INDEX_URL ?=
# pytest-xdist workers for `make test` (auto: one per core); tests are scheduled one by one,
# heaviest first, those sharing a module fixture as a group (tests/conftest.py)
TEST_JOBS ?= auto
# more pytest options for `make test`, e.g. TEST_ARGS="-p randomly" for a random order
TEST_ARGS ?=
STAMP  := $(VENV)/.installed-$(subst $(comma),-,$(EXTRAS))
export MUJOCO_GL ?= osmesa

.PHONY: train test bench notebooks system lint format clean

system:
	@PYTHON=$(PYTHON) scripts/system_deps.sh

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet torch==$(TORCH_VERSION) \
		$(if $(TORCH_INDEX_URL),--index-url $(TORCH_INDEX_URL))
	@$(BIN)/python -c "import torch; cuda = torch.version.cuda; \
		print('torch', torch.__version__, 'installed:', f'the CUDA {cuda} build' if cuda \
		else 'the CPU build')"
	$(BIN)/python -m pip install --quiet -e ".[$(EXTRAS)]"
	touch $@

train: system $(STAMP)
	$(BIN)/rlpipe train experiment=lander_dqn

test: system $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/python -m pytest -q -n $(TEST_JOBS) --dist loadgroup --no-loadscope-reorder --durations=15 $(TEST_ARGS)

bench: system  # SB3 for the comparison, Ray for the scaling figures
	$(MAKE) EXTRAS=dev,bench,distributed $(VENV)/.installed-dev-bench-distributed
	$(BIN)/python -m bench.run_all

notebooks: system $(STAMP)  # executes notebooks/*.ipynb on real runs and keeps their outputs
	$(BIN)/python notebooks/execute.py

lint format: $(STAMP)
	$(BIN)/ruff format .
	$(BIN)/ruff check --fix .

clean:
	rm -rf $(VENV) runs .pytest_cache
