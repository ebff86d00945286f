"""The scale ladder of column generation (issue 12.4): ``make report-scale`` -> ``reports/scale/``.

Rows (two-day part): the real DB Fernverkehr 2019 timetable of 2019-05-14/15
between 5, 9 and 13 hubs, and ``generate_sized(n, 13, days=2)`` for ``n`` =
400, 800, 1,600, 3,200 and 6,400 trips (the issue's ladder) and 100 and 200
(below it, so that the exponent has three rows that finish optimal). Week-long part: the same feed
between the 5 hubs from 2019-05-14 over 3, 4 and 7 days under the
maintenance rule ``"interval"`` at HAM and MUC, built as in README
"Week-long instances" (:data:`WEEK`).

Each row runs in its own interpreter (``python -m rsbench.scale_report
--row NAME``) under a wall-clock timeout, so that its peak RSS is its own;
it prints one JSON record: trips, columns, the root LP value, the best plan
(empty km and trains, checked by the validator), the proven bound, the gap,
seconds and peak RSS, and the paper's pipelines (``greedy``, ``dnc``) where
they finish within their run timeout. The driver writes ``results.jsonl``,
``README.md`` (the table and how it was made) and ``seconds_vs_trips.png``
(log-log, with the exponent of a least-squares line through the colgen
rows), each atomically.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import subprocess
import sys
import time
from pathlib import Path

__all__ = ["ROWS", "PENDING", "run_row", "main"]

FEED = Path("../shared/data/gtfs/db-fv-2019")
DATES = "2019-05-14,2019-05-15"
#: name -> how to make the instance: ("gtfs", hubs) or ("sized", trips)
ROWS = {
    "db-5hub-2d": ("gtfs", 5),
    "db-9hub-2d": ("gtfs", 9),
    "db-13hub-2d": ("gtfs", 13),
    "gen-100": ("sized", 100),
    "gen-200": ("sized", 200),
    "gen-400": ("sized", 400),
    "gen-800": ("sized", 800),
    "gen-1600": ("sized", 1600),
    "gen-3200": ("sized", 3200),
    "gen-6400": ("sized", 6400),
    "db-5hub-3d-interval": ("week", 3),
    "db-5hub-4d-interval": ("week", 4),
    "db-5hub-7d-interval": ("week", 7),
}
#: the week-long rows of issue 12.3/12.4 (README "Week-long instances"): hubs, rule, maintenance stations
WEEK = {"hubs": "KOE,MUC,BER,FRA,HAM", "maintenance_rule": "interval", "maintenance_stations": ["HAM", "MUC"]}
#: rows listed in the report without a run (none left: the pricing has the rule "interval")
PENDING: list[str] = []
COLGEN_LIMIT_S = 600.0
PIPELINE_TIMEOUT_S = 600.0
#: a row's run may take this much longer than its time limit before it is stopped (validation, the record)
RUN_GRACE_S = 120.0
#: the child's start (imports, the instance, the kernels' compilation) before its run, at most
STARTUP_S = 1800.0
#: the line a child prints when its clock starts
READY = "ready"


def _instance(name: str, feed: Path):
    from rsbench.instances.generator import generate_sized
    from rsbench.instances.gtfs import import_gtfs
    from rsbench.instances.networks import HUBS_13

    kind, size = ROWS[name]
    if kind == "week":
        return _week_instance(feed, size)
    if kind == "gtfs":
        inst, _ = import_gtfs(feed, ",".join(HUBS_13[:size]), DATES, name=name)
        return inst
    return generate_sized(size, 13, seed=0, days=2, name=name)


def _week_instance(feed: Path, days: int):
    """DB 2019, 5 hubs, ``days`` days from 2019-05-14, rule "interval" at HAM and MUC (README "Week-long instances")."""
    from rsbench.instances.gtfs import import_gtfs_entry

    inst, _ = import_gtfs_entry({"feed": str(feed), "dates": f"2019-05-14..2019-05-{13 + days}",
                                 "name": f"db-2019-5hub-{days}d", **WEEK})
    return inst


def _peak_rss_mib() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # kB on Linux


def run_row(name: str, feed: Path, method: str = "colgen", time_limit: float = COLGEN_LIMIT_S, ready=None) -> dict:
    """Solve one row with ``method`` in this process; the record of :mod:`rsbench.scale_report`.

    ``ready()`` is called once the instance is built and the kernels are
    compiled, just before the solver's clock starts.
    """
    from rsbench.formulations.validate import validate
    from rsbench.solvers.api import solve
    from rsbench.solvers.warmup import warm_up

    load = " ".join(f"{v:.1f}" for v in os.getloadavg())
    inst = _instance(name, feed)
    opts = {"time_limit": time_limit}
    warm_up(method, opts)
    if ready is not None:
        ready()
    t0 = time.perf_counter()
    res = solve(inst, method, seed=0, **opts)
    secs = time.perf_counter() - t0
    rec = {"row": name, "method": method, "trips": inst.timetable.n_trips, "status": res.status.value,
           "seconds": round(secs, 2), "peak_rss_mib": round(_peak_rss_mib(), 1), "termination": res.termination,
           "load": load}
    if res.plan is not None:
        rep = validate(res.plan, inst.timetable, inst.params)
        rec.update(empty_km=rep.empty_km, trains=rep.trains, valid=bool(rep.valid and rep.complete))
    if method == "colgen":
        rec.update(bound=res.bound, gap=res.gap, columns=res.raw.get("n_columns"), lp_bound=res.raw.get("lp_bound"),
                   root_bound=res.raw.get("root_bound"), nodes=res.raw.get("nodes"))
        log = res.raw.get("log") or []  # where the time went: pricing against the restricted master LP
        rec.update(rounds=len(log), price_s=round(sum(e.get("price_s", 0.0) for e in log), 2),
                   lp_s=round(sum(e.get("lp_s", 0.0) for e in log), 2),
                   max_labels=max((e.get("labels", 0) for e in log), default=0))
        ts = [e["empty_km"] for e in log if e.get("phase") == "timespace" and "empty_km" in e]
        tr = [e["empty_km"] for e in log if e.get("phase") == "transport"]
        rec.update(timespace_bound=max(ts) if ts else None, transport_bound=max(tr) if tr else None)
    return rec


def _child(name: str, feed: Path, method: str, timeout: float, cmd: list[str] | None = None) -> dict:
    """Run one row in its own interpreter; ``timeout + RUN_GRACE_S`` seconds from the child's :data:`READY` line.

    The imports, the instance and the kernels' compilation (an empty numba
    cache on a fresh clone) come before that line and have their own, wide
    limit :data:`STARTUP_S`: the run's timeout never counts them.
    """
    import queue
    import threading

    cmd = cmd or [sys.executable, "-m", "rsbench.scale_report", "--row", name, "--method", method, "--feed", str(feed)]
    t0 = time.perf_counter()
    lines: queue.Queue = queue.Queue()
    err: list[str] = []
    with subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) as proc:
        def pump(stream, put):
            for ln in stream:
                put(ln.rstrip("\n"))
            put(None)

        threading.Thread(target=pump, args=(proc.stdout, lines.put), daemon=True).start()
        threading.Thread(target=pump, args=(proc.stderr, lambda ln: ln is not None and err.append(ln)),
                         daemon=True).start()
        started, out = None, []
        while True:
            end = (t0 + STARTUP_S) if started is None else (started + timeout + RUN_GRACE_S)
            try:
                ln = lines.get(timeout=max(0.0, end - time.perf_counter()))
            except queue.Empty:
                proc.kill()
                proc.wait()
                what = "before the run (imports, instance, compilation)" if started is None else "in the run"
                return {"row": name, "method": method, "status": "timeout", "termination": f"timeout {what}",
                        "seconds": round(time.perf_counter() - (started or t0), 1)}
            if ln is None:
                break
            if ln == READY:
                started = time.perf_counter()
            elif ln.startswith("{"):
                out.append(ln)
        proc.wait()
    if proc.returncode != 0 or not out:
        return {"row": name, "method": method, "status": "error", "termination": "\n".join(err).strip()[-300:]}
    return json.loads(out[-1])


def _fmt(v, nd=0):
    if v is None:
        return "-"
    if isinstance(v, float):
        return f"{v:,.{nd}f}"
    return f"{v:,}" if isinstance(v, int) else str(v)


def _markdown(records: list[dict], command: str, load: str) -> str:
    cg = {r["row"]: r for r in records if r["method"] == "colgen"}
    pipes = {(r["row"], r["method"]): r for r in records if r["method"] != "colgen"}
    lines = [
        "# Scale ladder: column generation (issue 12.4: two-day and week-long rows)", "",
        f"Made by `{command}` on {platform.node()} ({os.cpu_count()} cores), load before the run: {load}.",
        f"colgen: `time_limit` {COLGEN_LIMIT_S:g} s per row (whole run; numba kernels compiled before the clock); "
        f"pipelines: `greedy`, `dnc` with the same time limit and a run timeout. Each row in its own process "
        "(peak RSS is that process's). Every plan checked by `rsbench.formulations.validate`.", "",
        "| row | trips | columns | root LP | transport / time-space bound | bound | best plan (empty km / trains) | gap "
        "| seconds | peak RSS MiB | load (1/5/15 min) | greedy | dnc |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for name in ROWS:
        r = cg.get(name)
        if r is None:
            continue
        plan = f"{_fmt(r.get('empty_km'))} / {_fmt(r.get('trains'))}" if "empty_km" in r else r["status"]
        gap = "-" if r.get("gap") is None else f"{100 * r['gap']:.2f} %"
        cells = []
        for m in ("greedy", "dnc"):
            p = pipes.get((name, m))
            if p is None:
                cells.append("not run")
            elif "empty_km" in p:
                cells.append(f"{_fmt(p['empty_km'])} / {_fmt(p['trains'])} in {p['seconds']:.0f} s")
            else:
                cells.append(p["status"])
        lp = r.get("lp_bound")
        first = " / ".join("-" if r.get(k) is None else _fmt(r[k]) for k in ("transport_bound", "timespace_bound"))
        lines.append(f"| {name} | {_fmt(r.get('trips'))} | {_fmt(r.get('columns'))} | "
                     f"{_fmt(lp, 1) if lp is not None else '-'} | {first} | {_fmt(r.get('bound'))} | {plan} | {gap} | "
                     f"{_fmt(r.get('seconds'), 1)} | {_fmt(r.get('peak_rss_mib'))} | {r.get('load', '-')} | "
                     f"{cells[0]} | {cells[1]} |")
    for name in PENDING:
        lines.append(f"| {name} | pending: the `interval` maintenance rule is not in the pricing yet | | | | | | | | | | | |")
    # one family only: the generated rows differ in trips alone (13 hubs, 2 days, one generator); the DB rows
    # differ in hubs, days and rule too, so a fit across them would not be a scaling law in trips
    done = [r for r in cg.values() if r.get("status") == "optimal" and r.get("trips") and r.get("seconds")
            and str(r["row"]).startswith("gen-")]
    exp = _exponent(done)
    fit = (f"Fitted exponent of seconds against trips (least squares in log-log over the {len(done)} generated "
           f"rows that finished optimal; rows stopped by the limit left out): {exp:.2f}, from "
           + ", ".join(f"{_fmt(r['trips'])} trips in {r['seconds']:.1f} s" for r in sorted(done, key=lambda r: r["trips"]))
           + (" (the seconds are not monotone in trips: a row's branch-and-price tree varies, so this is a rough "
              "guide)." if not _monotone(done) else ".") if exp is not None
           else f"Fitted exponent: only {len(done)} generated row(s) finished optimal (3 needed), none fitted; "
                "the DB rows differ in hubs, days and rule as well as trips, so they are not fitted.")
    if any(pipes.get((n, m)) is None for n in cg for m in ("greedy", "dnc")):
        lines += ["", "`not run`: no pipeline record for that row in this report. The paper's pipelines enumerate "
                  "the cycle pool first; on DB 2019 5 hubs (623 trips) neither finishes (reports/db-2019: mode-1 "
                  "enumeration passes its 30-million-cycle budget, greedy's completion exceeds its budget, dnc "
                  "does not finish in 600 s)."]
    lines += ["", fit, "", "![seconds against trips](seconds_vs_trips.png)", ""]
    return "\n".join(lines)


def _monotone(rows: list[dict]) -> bool:
    """Whether seconds grow with trips over ``rows``."""
    secs = [r["seconds"] for r in sorted(rows, key=lambda r: r["trips"])]
    return all(a <= b for a, b in zip(secs, secs[1:]))


def _exponent(rows: list[dict]) -> float | None:
    import numpy as np

    if len(rows) < 3:  # two points of different instance families say nothing about a growth rate
        return None
    x = np.log([r["trips"] for r in rows])
    y = np.log([max(r["seconds"], 1e-3) for r in rows])
    return float(np.polyfit(x, y, 1)[0])


def _plot(records: list[dict], path: Path) -> bytes:
    import io

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    series = (("colgen", "o", "colgen (optimal)", True), ("colgen", "x", "colgen (stopped by the limit)", False),
              ("greedy", "s", "greedy", None), ("dnc", "^", "dnc", None))
    for method, marker, label, optimal in series:
        pts = sorted((r["trips"], r["seconds"]) for r in records
                     if r["method"] == method and r.get("trips") and r.get("seconds") and "empty_km" in r
                     and (optimal is None or (r.get("status") == "optimal") == optimal))
        if pts:
            ax.loglog(*zip(*pts), marker=marker, linestyle="-" if optimal is not False else "none", label=label)
    ax.set_xlabel("trips")
    ax.set_ylabel("wall seconds")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=120, bbox_inches="tight")
    plt.close(fig)
    return buf.getvalue()


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m rsbench.scale_report", description=__doc__.splitlines()[0])
    p.add_argument("--out", type=Path, help="report folder (results.jsonl, README.md, seconds_vs_trips.png)")
    p.add_argument("--rows", default=",".join(ROWS), help="comma-separated rows (default: all)")
    p.add_argument("--pipelines", action=argparse.BooleanOptionalAction, default=True,
                   help="also run greedy and dnc on each row")
    p.add_argument("--feed", type=Path, default=FEED, help="DB 2019 GTFS folder")
    p.add_argument("--rebuild", action="store_true",
                   help="rewrite README.md and the plot from the folder's results.jsonl (no runs)")
    p.add_argument("--row", help=argparse.SUPPRESS)
    p.add_argument("--method", default="colgen", help=argparse.SUPPRESS)
    a = p.parse_args(argv)
    if a.row:  # child: one row, one JSON line
        if a.row not in ROWS:
            p.error(f"--row: expected one of {', '.join(ROWS)}, got {a.row!r}")
        print(json.dumps(run_row(a.row, a.feed, a.method, ready=lambda: print(READY, flush=True))))
        return 0
    if a.out is None:
        p.error("--out: required")
    from rsbench.instances.files import atomic_write_files

    if a.rebuild:
        from rsbench.instances.files import read_text

        meta = json.loads(read_text(a.out / "meta.json", error=ValueError))
        records = [json.loads(ln) for ln in read_text(a.out / "results.jsonl", error=ValueError).splitlines() if ln.strip()]
        atomic_write_files({a.out / "README.md": _markdown(records, meta["command"], meta["load"]),
                            a.out / "seconds_vs_trips.png": _plot(records, a.out / "seconds_vs_trips.png")})
        return 0
    rows = [r.strip() for r in a.rows.split(",") if r.strip()]
    bad = [r for r in rows if r not in ROWS]
    if bad:
        p.error(f"--rows: unknown {', '.join(bad)}; valid: {', '.join(ROWS)}")
    load = " ".join(f"{v:.2f}" for v in os.getloadavg())
    records = []
    for name in rows:
        if ROWS[name][0] in ("gtfs", "week") and not a.feed.is_dir():
            records.append({"row": name, "method": "colgen", "status": f"skipped: no feed at {a.feed}"})
            continue
        for method in ("colgen",) + (("greedy", "dnc") if a.pipelines else ()):
            rec = _child(name, a.feed, method, COLGEN_LIMIT_S if method == "colgen" else PIPELINE_TIMEOUT_S)
            records.append(rec)
            print(json.dumps(rec), file=sys.stderr)
    command = "make report-scale" if len(rows) == len(ROWS) and a.pipelines else (
        f"python -m rsbench.scale_report --rows {a.rows}{'' if a.pipelines else ' --no-pipelines'} --out {a.out}")
    a.out.mkdir(parents=True, exist_ok=True)
    atomic_write_files({
        a.out / "results.jsonl": "".join(json.dumps(r) + "\n" for r in records),
        a.out / "meta.json": json.dumps({"command": command, "load": load}) + "\n",
        a.out / "README.md": _markdown(records, command, load),
        a.out / "seconds_vs_trips.png": _plot(records, a.out / "seconds_vs_trips.png"),
    })
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
