# Two commands on a fresh machine: `make demo` and `make test`.
# Both create .venv and install the project with all its dependencies.
PY      ?= python3
VENV    := .venv
BIN     := $(VENV)/bin
STAMP   := $(VENV)/.installed
PYTEST  := $(BIN)/python -m pytest

.PHONY: venv demo test test-slow bench report-reference report-db2019 report-qaoa clean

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
	$(BIN)/rsbench report reports/paper-190/results.jsonl --out reports/paper-190/ --title "rsbench reference report: paper-190" \
		--note "Records made by \`make report-reference\`: \`rsbench sweep reports/paper-190/sweep.toml --out reports/paper-190/results.jsonl --workers 2\` (resumable)."

# The real DB 2019 timetable (needs ../shared/data): import, sweep, report.
report-db2019: $(STAMP)
	$(BIN)/rsbench import-gtfs ../shared/data/gtfs/db-fv-2019 --hubs KOE,MUC,BER,FRA,HAM \
		--dates 2019-05-14,2019-05-15 --name db-2019-5hub-2d \
		--out reports/db-2019/db-2019.json --report reports/db-2019/import-report.json
	$(BIN)/rsbench sweep reports/db-2019/sweep.toml --out reports/db-2019/results.jsonl --workers 2
	$(BIN)/rsbench report reports/db-2019/results.jsonl --out reports/db-2019/ --title "rsbench report: the real DB 2019 timetable (5 hubs, 2 days)"

# Fig. 3 with every subgraph solver, and the QAOA levers (reports/qaoa-frontier/; hours of CPU,
# niced; resumable: rerun to finish an interrupted sweep or table).
report-qaoa: $(STAMP)
	$(BIN)/python -c "import dwave.samplers" 2>/dev/null || $(BIN)/python -m pip install --quiet -e '.[test,anneal]'
	nice -n 10 $(BIN)/rsbench sweep reports/qaoa-frontier/sweep.toml --out reports/qaoa-frontier/results.jsonl --workers 2
	nice -n 10 $(BIN)/python -m rsbench.qaoa_table --k 12,20,26 --subgraphs 50 --out reports/qaoa-frontier
	nice -n 10 $(BIN)/python -m rsbench.qaoa_table --lambda-ablation --k 12,20 --subgraphs 20 --out reports/qaoa-frontier
	$(BIN)/python -m rsbench.qaoa_frontier reports/qaoa-frontier/results.jsonl --out reports/qaoa-frontier

clean:
	rm -rf $(VENV) .pytest_cache .benchmarks build *.egg-info
