# Two commands on a fresh machine: `make demo` and `make test`.
# Both create .venv and install the project with all its dependencies.
PY      ?= python3
VENV    := .venv
BIN     := $(VENV)/bin
STAMP   := $(VENV)/.installed
PYTEST  := $(BIN)/python -m pytest

.PHONY: venv demo test test-slow ci-fresh bench report-reference report-db2019 report-qaoa report-hybrid report-scale clean

venv: $(STAMP)

$(STAMP): pyproject.toml
	$(PY) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[all,test]'
	touch $(STAMP)

demo: $(STAMP)
	$(BIN)/python -m rsbench.demo --out reports/demo

test: $(STAMP)
	$(PYTEST) -q -m "not slow" --benchmark-skip

test-slow: $(STAMP)
	$(PYTEST) -q -m slow --benchmark-skip

# `make test` as CI and a new user meet it: a fresh clone of the committed HEAD
# in a temporary folder, ../shared linked beside it, an empty numba cache.
ci-fresh:
	@set -e; tmp=$$(mktemp -d); trap 'rm -rf "$$tmp"' EXIT; \
	git clone -q "$(CURDIR)" "$$tmp/rsbench"; \
	if [ -d ../shared ]; then ln -s "$$(cd ../shared && pwd)" "$$tmp/shared"; fi; \
	mkdir "$$tmp/numba-cache"; start=$$(date +%s); \
	cd "$$tmp/rsbench" && NUMBA_CACHE_DIR="$$tmp/numba-cache" $(MAKE) --no-print-directory test PY=$(PY); \
	echo "ci-fresh: passed in $$(( $$(date +%s) - start )) s (fresh clone of $$(git -C "$$tmp/rsbench" rev-parse --short HEAD), empty numba cache)"

# Passive OpenMP waiting for every runtime in the process (ours and the simulator
# peers alike): on a shared 2-core host, spinning waits cost the simulator 2.7x.
bench: $(STAMP)
	OMP_WAIT_POLICY=passive $(PYTEST) --benchmark-only bench/

# The committed reference report (resumable: rerun to finish an interrupted sweep).
report-reference: $(STAMP)
	$(BIN)/rsbench sweep reports/paper-190/sweep.toml --out reports/paper-190/results.jsonl --workers 2
	$(BIN)/rsbench report reports/paper-190/results.jsonl --out reports/paper-190/ --title "rsbench reference report: paper-190" \
		--note "Records made by \`make report-reference\`: \`rsbench sweep reports/paper-190/sweep.toml --out reports/paper-190/results.jsonl --workers 2\` (resumable)."

# Column generation's scale ladder (issue 12.4; DB 2019 rows need ../shared/data): each row
# in its own process with a 600 s limit, plus greedy and dnc where they finish.
report-scale: $(STAMP)
	$(BIN)/python -m rsbench.scale_report --out reports/scale

# The real DB 2019 timetable (needs ../shared/data): import, sweep, report.
report-db2019: $(STAMP)
	$(BIN)/rsbench import-gtfs ../shared/data/gtfs/db-fv-2019 --hubs KOE,MUC,BER,FRA,HAM \
		--dates 2019-05-14,2019-05-15 --name db-2019-5hub-2d \
		--out reports/db-2019/db-2019.json --report reports/db-2019/import-report.json
	$(BIN)/rsbench sweep reports/db-2019/sweep.toml --out reports/db-2019/results.jsonl --workers 2
	$(BIN)/rsbench report reports/db-2019/results.jsonl --out reports/db-2019/ --title "rsbench report: the real DB 2019 timetable (5 hubs, 2 days)"

# Fig. 3 with every subgraph solver, and the QAOA levers (reports/qaoa-frontier/; hours of CPU,
# niced; resumable: rerun to finish an interrupted sweep or table).
report-hybrid: $(STAMP)
	test -f reports/db-2019/db-2019.json || $(BIN)/rsbench import-gtfs ../shared/data/gtfs/db-fv-2019 \
		--hubs KOE,MUC,BER,FRA,HAM --dates 2019-05-14,2019-05-15 --name db-2019-5hub-2d \
		--out reports/db-2019/db-2019.json --report reports/db-2019/import-report.json
	nice -n 10 $(BIN)/rsbench sweep reports/hybrid-real/sweep.toml --out reports/hybrid-real/results.jsonl --workers 1
	$(BIN)/python -m rsbench.hybrid_report reports/hybrid-real/results.jsonl --out reports/hybrid-real

report-qaoa: $(STAMP)
	nice -n 10 $(BIN)/rsbench sweep reports/qaoa-frontier/sweep.toml --out reports/qaoa-frontier/results.jsonl --workers 2
	nice -n 10 $(BIN)/python -m rsbench.qaoa_table --k 12,20,26 --subgraphs 50 --out reports/qaoa-frontier
	nice -n 10 $(BIN)/python -m rsbench.qaoa_table --lambda-ablation --k 12,20 --subgraphs 20 --out reports/qaoa-frontier
	$(BIN)/python -m rsbench.qaoa_frontier reports/qaoa-frontier/results.jsonl --out reports/qaoa-frontier

clean:
	rm -rf $(VENV) .pytest_cache .benchmarks build *.egg-info
