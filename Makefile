# Set-up needs only Python >= 3.10 with pip and venv: uv is bootstrapped into .tools/,
# then `uv sync --frozen` installs exactly what uv.lock says into .venv/.
PYTHON ?= python3
TOOLS  := .tools
UV     := $(TOOLS)/bin/uv
VENV   := .venv
export UV_PYTHON_DOWNLOADS := never
export UV_PROJECT_ENVIRONMENT := $(VENV)

.PHONY: demo test bench eval lock clean ocr compile browser serve

demo: compile  ## build the knowledge base of the bundled example and answer one question
	$(VENV)/bin/cogmap demo

test: compile ocr  ## the whole test suite (what CI runs)
	$(VENV)/bin/python -m pytest

# The OCR engine that reads room names printed on plans: Debian's tesseract-ocr (its English
# model ships in the package). Installed when missing and apt-get can (root); otherwise a
# note, and cogmap builds without reading printed names (their tests are skipped).
ocr:
	@command -v tesseract >/dev/null 2>&1 || { \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then \
	    (apt-get install -y --no-install-recommends tesseract-ocr tesseract-ocr-eng >/dev/null 2>&1 || \
	     { apt-get update >/dev/null 2>&1 && \
	       apt-get install -y --no-install-recommends tesseract-ocr tesseract-ocr-eng >/dev/null 2>&1; }) && \
	    echo "installed tesseract-ocr" || \
	    echo "note: could not install tesseract-ocr: printed room names are not read"; \
	  else echo "note: tesseract-ocr is not installed (sudo apt-get install tesseract-ocr): printed room names are not read"; fi; }

serve: $(VENV)/.synced  ## the page and HTTP API over ./knowledge.db on http://127.0.0.1:8000/
	$(VENV)/bin/cogmap serve

browser:                ## Debian's headless chromium + chromedriver for the browser tests (root)
	@command -v chromium >/dev/null && command -v chromedriver >/dev/null || \
	  { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq \
	      chromium chromium-driver >/dev/null; }

bench: compile ## benchmarks, on demand; figures go to docs/benchmarks.md
	$(VENV)/bin/python -m bench

$(UV):
	$(PYTHON) -m venv $(TOOLS)
	$(TOOLS)/bin/python -m pip install --quiet "uv>=0.5,<1"

# --compile-bytecode and compileall: many machines and Docker images set
# PYTHONDONTWRITEBYTECODE=1, and without stored bytecode every run compiles ~650 modules
# again (9 s of a build, most of a `cogmap ask`). The project's own modules are compiled
# on every make (a no-op when up to date), since the editable install leaves them here.
$(VENV)/.synced: $(UV) pyproject.toml uv.lock
	$(UV) sync --frozen --compile-bytecode --python $(PYTHON)
	@touch $@

compile: $(VENV)/.synced  ## bytecode of the project's own modules (kept by PYTHONDONTWRITEBYTECODE runs)
	@$(VENV)/bin/python -m compileall -q cognitive_map kbs perception bench

lock: $(UV)
	$(UV) lock

clean:
	rm -rf $(TOOLS) $(VENV) knowledge.db
