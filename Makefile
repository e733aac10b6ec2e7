# Set-up needs only Python >= 3.10 with pip and venv: uv is bootstrapped into .tools/,
# then `uv sync --frozen` installs exactly what uv.lock says into .venv/.
PYTHON ?= python3
TOOLS  := .tools
UV     := $(TOOLS)/bin/uv
VENV   := .venv
export UV_PYTHON_DOWNLOADS := never
export UV_PROJECT_ENVIRONMENT := $(VENV)

.PHONY: demo test bench eval lock clean browser serve

demo: $(VENV)/.synced   ## build the knowledge base of the bundled example and answer one question
	$(VENV)/bin/cogmap demo

test: $(VENV)/.synced   ## the whole test suite (what CI runs)
	$(VENV)/bin/python -m pytest

serve: $(VENV)/.synced  ## the page and HTTP API over ./knowledge.db on http://127.0.0.1:8000/
	$(VENV)/bin/cogmap serve

browser:                ## Debian's headless chromium + chromedriver for the browser tests (root)
	@command -v chromium >/dev/null && command -v chromedriver >/dev/null || \
	  { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq \
	      chromium chromium-driver >/dev/null; }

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
