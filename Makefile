# Set-up needs only Python >= 3.10 with pip and venv: uv is bootstrapped into .tools/,
# then `uv sync --frozen` installs exactly what uv.lock says into .venv/.
PYTHON ?= python3
TOOLS  := .tools
UV     := $(TOOLS)/bin/uv
VENV   := .venv
export UV_PYTHON_DOWNLOADS := never
export UV_PROJECT_ENVIRONMENT := $(VENV)

.PHONY: demo test bench eval lock clean

demo: $(VENV)/.synced   ## build the knowledge base of the bundled example and answer one question
	$(VENV)/bin/cogmap demo

test: $(VENV)/.synced   ## the whole test suite (what CI runs)
	$(VENV)/bin/python -m pytest

bench: $(VENV)/.synced  ## benchmarks, on demand; figures go to docs/benchmarks.md
	$(VENV)/bin/python -m bench

$(UV):
	$(PYTHON) -m venv $(TOOLS)
	$(TOOLS)/bin/python -m pip install --quiet "uv>=0.5,<1"

$(VENV)/.synced: $(UV) pyproject.toml uv.lock
	$(UV) sync --frozen --python $(PYTHON)
	@touch $@

lock: $(UV)
	$(UV) lock

clean:
	rm -rf $(TOOLS) $(VENV) knowledge.db
