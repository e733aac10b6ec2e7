# Set-up needs only Python >= 3.10 with pip and venv: uv is bootstrapped into .tools/,
# then `uv sync --frozen` installs exactly what uv.lock says into .venv/.
PYTHON ?= python3
TOOLS  := .tools
UV     := $(TOOLS)/bin/uv
VENV   := .venv
export UV_PYTHON_DOWNLOADS := never
export UV_PROJECT_ENVIRONMENT := $(VENV)

.PHONY: demo test bench eval lock clean ocr

demo: $(VENV)/.synced   ## build the knowledge base of the bundled example and answer one question
	$(VENV)/bin/cogmap demo

test: $(VENV)/.synced ocr  ## the whole test suite (what CI runs)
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
