# Set-up and the two commands of the README. Every target is idempotent:
# the venv is rebuilt only when pyproject.toml changes.
PY ?= python3
VENV := .venv
STAMP := $(VENV)/.installed
# The provers and model checkers of `eventplan verify-code` (issue 10 §4; the main job's
# step 4 runs it), and the headless browser that checks the main job's report page (issue
# 11 §1, tests only): Debian packages.
GATE_TOOLS := frama-c why3 z3 cvc4 spin cppcheck
GATE_PACKAGES := frama-c-base why3 z3 cvc4 spin cppcheck
CODE_TOOLS := $(GATE_TOOLS) chromium-headless-shell
CODE_PACKAGES := $(GATE_PACKAGES) chromium-headless-shell

.PHONY: demo test test-fast bench clean code-tools gate-tools

$(STAMP): pyproject.toml
	@command -v gcc >/dev/null 2>&1 && $(PY) -c "import venv, ensurepip" 2>/dev/null || \
	  { if [ "$$(id -u)" = 0 ]; then apt-get update -qq && apt-get install -y -qq python3-venv python3-dev gcc; \
	    else echo "need python3-venv and gcc: sudo apt-get install python3-venv python3-dev gcc" >&2; exit 1; fi; }
	$(PY) -m venv $(VENV)
	$(VENV)/bin/python -m pip install -q --upgrade pip
	$(VENV)/bin/python -m pip install -q -e '.[test]'
	touch $(STAMP)

demo: $(STAMP) gate-tools
	$(VENV)/bin/eventplan demo

# Installs the tools of $(1) that are missing (Debian packages $(2)) when this is root;
# otherwise stops with the one command that installs them.
define install_missing
	@missing=""; for t in $(1); do command -v $$t >/dev/null 2>&1 || missing="$$missing $$t"; done; \
	if [ -n "$$missing" ]; then \
	  if [ "$$(id -u)" = 0 ]; then echo "installing$$missing (Debian packages)" >&2; \
	    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $(2) >/dev/null; \
	  else echo "missing$$missing: sudo apt-get install -y $(2)" >&2; exit 1; fi; \
	fi
endef

gate-tools:
	$(call install_missing,$(GATE_TOOLS),$(GATE_PACKAGES))

code-tools:
	$(call install_missing,$(CODE_TOOLS),$(CODE_PACKAGES))

test: $(STAMP) code-tools
	$(VENV)/bin/ruff check .
	$(VENV)/bin/mypy
	$(VENV)/bin/python -m pytest

# The default suite without the tests marked slow (what a developer runs while working).
test-fast: $(STAMP)
	$(VENV)/bin/python -m pytest -m "not slow"

bench: $(STAMP)
	$(VENV)/bin/python -m pip install -q -e '.[test,bench]'
	$(VENV)/bin/python -m benchmarks

clean:
	rm -rf $(VENV) build *.egg-info
