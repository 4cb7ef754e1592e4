# One entry point for people and CI. Every install uses constraints.txt (pinned versions),
# so stored notebook outputs stay true on a fresh machine.
PYTHON ?= python3
VENV   ?= .venv
PY     := $(VENV)/bin/python
PIP    := $(PY) -m pip install --quiet --disable-pip-version-check -c constraints.txt

.PHONY: run test lint book student course clean

$(VENV)/.core: pyproject.toml constraints.txt
	$(PYTHON) -m venv $(VENV)
	$(PIP) -e .
	touch $@

$(VENV)/.dev: $(VENV)/.core
	$(PIP) -e ".[test,book,cluster,course]"
	$(PY) -m ipykernel install --sys-prefix --name python3 >/dev/null
	touch $@

## the main job: derive, simulate the paper's start-up, print the summary
run: $(VENV)/.core
	$(VENV)/bin/dhmu simulate

## every test: unit tests, CLI, exports (Octave, gcc), notebooks (strict nbval), book,
## sweeps on a dask LocalCluster, lint
test: $(VENV)/.dev
	$(VENV)/bin/ruff check .
	$(PY) -m pytest

## the static HTML book in book/_build/html (offline, MathJax vendored from npm)
book: $(VENV)/.dev
	$(PY) book/build.py

## the student edition in build/student: notebooks without answers and their offline book
student: $(VENV)/.dev
	$(PY) course/edition.py student

## nbgrader's source folder course/source (one assignment per chapter; see course/)
course: $(VENV)/.dev
	$(PY) course/edition.py source

clean:
	rm -rf $(VENV) book/_build book/node_modules .pytest_cache build course/source
