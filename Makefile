# Two commands on a fresh machine: `make demo` and `make test`.
# Both create .venv and install the project with all its dependencies.
PY      ?= python3
VENV    := .venv
BIN     := $(VENV)/bin
STAMP   := $(VENV)/.installed
PYTEST  := $(BIN)/python -m pytest

.PHONY: venv demo test test-slow bench report-reference clean

venv: $(STAMP)

$(STAMP): pyproject.toml
	$(PY) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $(STAMP)

demo: $(STAMP)
	$(BIN)/python -m rsbench.demo

test: $(STAMP)
	$(PYTEST) -q -m "not slow" --benchmark-skip

test-slow: $(STAMP)
	$(PYTEST) -q -m slow --benchmark-skip

bench: $(STAMP)
	$(PYTEST) --benchmark-only bench/

# The committed reference report (resumable: rerun to finish an interrupted sweep).
report-reference: $(STAMP)
	$(BIN)/rsbench sweep reports/paper-190/sweep.toml --out reports/paper-190/results.jsonl --workers 2
	$(BIN)/rsbench report reports/paper-190/results.jsonl --out reports/paper-190/ --title "rsbench reference report: paper-190"

clean:
	rm -rf $(VENV) .pytest_cache .benchmarks build *.egg-info
