# Two commands do everything on a fresh machine with Python >= 3.11 and pip:
#   make demo   set up .venv with pinned dependencies, run the paper's default case, write its figure
#   make test   the same set-up, then the test suite
#   make test-nojit  the tests marked nojit with numba's JIT disabled (the kernels as Python)
# and the documentation:
#   make docs        the same set-up and the pinned docs tools (requirements/docs.txt), then the
#                    HTML site into build/docs/html (offline; examples run, warnings are errors)
#   make docs-check  the site opened in headless Chromium (installed from Debian's packages if
#                    missing): screenshots into build/docs/screenshots, broken links fail
# the first interpreter that runs and is >= 3.11 (a pyenv shim of a version that is not
# installed is found by `command -v` but does not run); 3.11 first, the version the lock is
# tested with
ifeq ($(origin PYTHON),undefined)
PYTHON := $(shell for p in python3.11 python3.12 python3.13 python3; do \
            command -v $$p >/dev/null 2>&1 && \
            $$p -c "import sys; sys.exit(sys.version_info < (3, 11))" >/dev/null 2>&1 && \
            { command -v $$p; break; }; done)
endif
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed
OUT    := out
DOCS_STAMP := $(VENV)/.docs-installed
DOCS_HTML  := build/docs/html
# exits 0 on Python >= 3.11 (pyproject's requires-python), 1 on an older one
IS_311 := -c "import sys; sys.exit(sys.version_info < (3, 11))"

# A .venv made by an older or a broken Python (or by one that has since been removed) is
# rebuilt: its stamp counts as out of date, and the recipe removes it first.
ifneq ($(shell $(PY) $(IS_311) >/dev/null 2>&1 && echo ok),ok)
$(STAMP): FORCE
endif

.PHONY: demo test test-nojit bench setup docs docs-check chromium clean FORCE

setup: $(STAMP)

$(STAMP): pyproject.toml requirements/lock.txt
	@test -n "$(PYTHON)" || { echo "make: no Python >= 3.11 found (tried python3.11," \
	    "python3.12, python3.13, python3); run e.g. make $(MAKECMDGOALS) PYTHON=/path/to/python3.11"; exit 1; }
	@$(PYTHON) $(IS_311) 2>/dev/null || { echo "make: '$(PYTHON)' is not Python >= 3.11;" \
	    "run e.g. make $(MAKECMDGOALS) PYTHON=python3.11"; exit 1; }
	@if [ -e $(VENV) ] && ! $(PY) $(IS_311) 2>/dev/null; then \
	    echo "make: $(VENV) has no working Python >= 3.11: rebuilding it"; rm -rf $(VENV); fi
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -r requirements/lock.txt
	$(PY) -m pip install --quiet --no-deps -e .
	touch $(STAMP)

demo: $(STAMP)
	mkdir -p $(OUT)
	$(VENV)/bin/wheelrail run --preset paper --out $(OUT)/figure7a.nc --plot $(OUT)/figure7a.png --overwrite

test: $(STAMP)
	$(VENV)/bin/ruff check .
	$(PY) -m pytest -n 2 -q

# the kernels' Python paths: the tests marked nojit (small models) with numba's JIT disabled,
# so that every kernel runs as the Python it is written in (a few minutes on 2 cores)
test-nojit: $(STAMP)
	NUMBA_DISABLE_JIT=1 $(PY) -m pytest -n 2 -q -m nojit tests

$(DOCS_STAMP): $(STAMP) requirements/docs.txt
	$(PY) -m pip install --quiet -r requirements/docs.txt
	touch $(DOCS_STAMP)

docs: $(DOCS_STAMP)
	$(PY) -m sphinx -b html -W --keep-going -q docs $(DOCS_HTML)
	@echo "make: the site is in $(DOCS_HTML)/index.html"

# Chromium from Debian's packages, for docs-check (root, or run it yourself with sudo)
chromium:
	@command -v chromium >/dev/null 2>&1 || { apt-get update -qq && \
	    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null; }

docs-check: docs chromium
	$(PY) tests/docs_check.py $(DOCS_HTML) build/docs/screenshots

bench: $(STAMP)
	$(PY) benchmarks/bench_single.py

clean:
	rm -rf $(VENV) $(OUT) .wheelrail-cache build/docs docs/api/generated docs/auto_examples \
	    docs/sg_execution_times.rst

FORCE:
