"""Reports: sweep records in, a README.md with PNG figures and tables out.

``build_report(RESULTS.jsonl, OUT_DIR)`` writes

- ``fig2_empty_km_vs_trains.png``: the paper's Fig. 2 analogue, empty km
  against trains per method at ``k = 20`` (every run and the mean +- SEM),
  with the best proven bound as a line and, given a frontier file
  (``rsbench pareto --out``; by default ``frontier.json`` in ``out``), the
  fleet-size frontier as the proven trade-off line under every method, with
  its table and the command that made it;
- ``fig3_empty_km_vs_k.png``: the Fig. 3 analogue, empty km against k with
  the exact subgraph solver and a least-squares line (slope, p, R^2; the
  paper: negative slope, p = 1.0e-9, R^2 = 0.122);
- ``cycle_scaling.png``: enumerated cycle counts against trips, log-log,
  with the fitted exponent beside the appendix estimate and its bound;
- ``README.md``: those figures, tables of mean and SEM of empty km, trains
  and seconds per method and instance, the gap to the best bound (the
  ``colgen`` bound where there is one), HiGHS against SCIP times, the runs
  that could not run and why, corrupt lines, and the command, commit,
  machine and package versions that made it.

When a run key appears more than once (a run redone with
``--retry-errors``), the last record counts. A line that is not a record of
the schema (not JSON, a wrong type, a number out of range) is listed with
its number and left out.

The files are written together or not at all
(:func:`rsbench.instances.files.atomic_write_files`); ``out`` must be a
folder (or not exist yet), and none of the files written may be the results
file.
"""

from __future__ import annotations

import json
import math
import os
import shlex
import sys
from collections import Counter, defaultdict
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

from .plots import mean_sem
from .records import Record, canonical_json, git_commit, machine_info, package_versions, utc_now
from .records import LineProblem, read_records

__all__ = ["ReportData", "load_report_data", "load_frontier", "build_report", "FIG2_K", "PAPER_FIG3",
           "instance_label", "FRONTIER_FILE"]

#: subgraph size of the Fig. 2 analogue
FIG2_K = 20
#: the paper's Fig. 3 fit
PAPER_FIG3 = {"slope": "negative", "p_value": 1.0e-9, "r2": 0.122}
#: subgraph solvers whose runs make the Fig. 3 analogue, in order of preference
EXACT_SOLVERS = ("exact-clique", "exact-ilp")
OK_STATUSES = ("optimal", "feasible", "limit")
#: the frontier file a report folder may hold (``rsbench pareto --out``)
FRONTIER_FILE = "frontier.json"
FAILED_STATUSES = ("unavailable", "error", "infeasible")


def instance_label(inst: dict) -> str:
    """A short name of a spec's instance table: ``paper-190/s0``, ``n40-m5/s1``, ``file.json``."""
    if "preset" in inst:
        return f"{inst['preset']}/s{inst.get('seed', 0)}"
    if "trips" in inst:
        days = f"-d{inst['days']}" if inst.get("days", 2) != 2 else ""
        return f"n{inst['trips']}-m{inst['stations']}{days}/s{inst.get('seed', 0)}"
    if "file" in inst:
        return f"{Path(inst['file']).name}@{inst.get('sha256', '')[:8]}"
    return canonical_json(inst)


def _label(r: Record, fig2_k: int | None = None) -> str:
    lab = r.label
    k, select = r.spec.option("k"), r.spec.option("select")
    if k is not None and k != fig2_k:
        lab += f" (k={k})"
    if select:
        lab += f" [{select}]"
    return lab


def _has_plan(r: Record) -> bool:
    return r.status in OK_STATUSES and r.empty_km is not None and r.trains is not None


@dataclass
class ReportData:
    """Records (latest per key) and the problems found reading them."""

    records: list[Record]
    problems: list[LineProblem] = field(default_factory=list)
    source: str = ""

    @property
    def solves(self) -> list[Record]:
        return [r for r in self.records if r.spec.method != "enumerate"]

    @property
    def counts(self) -> list[Record]:
        return [r for r in self.records if r.spec.method == "enumerate"]

    def main_instance(self) -> str | None:
        """The instance with the most runs that have a plan (the Fig. 2 / 3 instance)."""
        c = Counter(instance_label(r.spec.instance) for r in self.solves if _has_plan(r))
        return c.most_common(1)[0][0] if c else None

    def best_bounds(self) -> dict[str, tuple[float, str]]:
        """Per instance: the best proven lower bound on empty km and where it came from.

        The ``colgen`` bound is preferred; otherwise the largest bound any
        method proved. A bound is kept even from a run that ended without a
        plan (column generation stopped by its limit still proved its LP
        bound); the source then names the status.
        """
        out: dict[str, tuple[float, str]] = {}
        for r in self.solves:
            if r.bound is None or r.status in ("unavailable", "infeasible"):
                continue
            inst = instance_label(r.spec.instance)
            cur = out.get(inst)
            is_cg = r.spec.method == "colgen"
            cur_cg = cur is not None and cur[1].startswith("colgen")
            better = cur is None or (is_cg and not cur_cg) or (is_cg == cur_cg and r.bound > cur[0])
            if better:
                src = r.spec.method if r.status in OK_STATUSES else f"{r.spec.method} ({r.status}: {r.termination})"
                out[inst] = (float(r.bound), src)
        return out


def load_report_data(path: str | os.PathLike) -> ReportData:
    records, problems = read_records(path)
    latest: dict[str, Record] = {}
    for r in records:
        latest.pop(r.key, None)  # keep file order, last record of a key wins
        latest[r.key] = r
    return ReportData(list(latest.values()), problems, str(path))


# ---------------------------------------------------------------- tables


def _fmt(v, digits: int = 1) -> str:
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "-"
    if isinstance(v, float):
        return f"{v:,.{digits}f}"
    return f"{v:,}" if isinstance(v, int) else str(v)


def _ms(values, digits: int = 1) -> str:
    values = [v for v in values if v is not None]
    if not values:
        return "-"
    m, s = mean_sem(values)
    return f"{m:,.{digits}f} +- {s:,.{digits}f}" if not math.isnan(s) else f"{m:,.{digits}f}"


def _table(header: list[str], rows: list[list[str]]) -> list[str]:
    if not rows:
        return ["(none)", ""]
    out = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    out += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return out + [""]


def _qpu(values: list) -> str:
    """QPU seconds of a group: "none" when a quantum backend did not report them, "-" when classical."""
    if any(v is None for v in values):
        return "none"
    return _ms(values, 2) if any(values) else "-"


def _method_table(data: ReportData) -> list[str]:
    bounds = data.best_bounds()
    groups: dict[tuple[str, str], list[Record]] = defaultdict(list)
    order: dict[tuple[str, str], tuple] = {}
    for r in data.solves:
        g = (instance_label(r.spec.instance), _label(r, FIG2_K))
        groups[g].append(r)
        order[g] = (g[0], r.spec.method, r.spec.option("subgraph_solver") or "", r.spec.option("k") or 0,
                    r.spec.option("select") or "")
    rows = []
    for (inst, lab), rs in sorted(groups.items(), key=lambda kv: order[kv[0]]):
        ok = [r for r in rs if _has_plan(r)]
        bound = bounds.get(inst)
        gaps = [(r.empty_km - bound[0]) / max(abs(r.empty_km), 1e-9) for r in ok] if bound else []
        best = min((r.empty_km for r in ok), default=None)
        rows.append([
            inst, lab, f"{len(ok)}/{len(rs)}",
            _ms([r.empty_km for r in ok]), _fmt(best, 0), _ms([r.trains for r in ok], 2),
            _ms([r.wall_seconds for r in ok], 2),
            _ms([100 * g for g in gaps], 2) if gaps else "-",
            _qpu([r.qpu_seconds for r in ok]),
        ])
    return _table(["instance", "method", "ok/runs", "empty km (mean +- SEM)", "best empty km",
                   "trains (mean +- SEM)", "seconds (mean +- SEM)", "gap to best bound, %", "QPU s"], rows)


def _bounds_table(data: ReportData) -> list[str]:
    rows = [[inst, _fmt(b, 1), src] for inst, (b, src) in sorted(data.best_bounds().items())]
    return _table(["instance", "best lower bound on empty km", "from"], rows)


def _highs_scip_table(data: ReportData) -> list[str]:
    by: dict[str, dict[str, list[Record]]] = defaultdict(lambda: defaultdict(list))
    for r in data.solves:
        if r.spec.method in ("ilp-highs", "ilp-scip"):
            by[instance_label(r.spec.instance)][r.spec.method].append(r)
    rows = []
    for inst, d in sorted(by.items()):
        h = [r.wall_seconds for r in d.get("ilp-highs", []) if _has_plan(r)]
        s = [r.wall_seconds for r in d.get("ilp-scip", []) if _has_plan(r)]
        ratio = (mean_sem(s)[0] / mean_sem(h)[0]) if h and s and mean_sem(h)[0] > 0 else None
        eh = [r.empty_km for r in d.get("ilp-highs", []) if _has_plan(r)]
        es = [r.empty_km for r in d.get("ilp-scip", []) if _has_plan(r)]
        rows.append([inst, _ms(h, 2), _ms(s, 2), _fmt(ratio, 2), _ms(eh), _ms(es)])
    return _table(["instance", "HiGHS seconds", "SCIP seconds", "SCIP / HiGHS", "HiGHS empty km",
                   "SCIP empty km"], rows)


def _failures_table(data: ReportData) -> list[str]:
    groups: dict[tuple[str, str, str], list[Record]] = defaultdict(list)
    for r in data.records:
        if r.status in FAILED_STATUSES or (r.status == "limit" and r.spec.method != "enumerate"):
            groups[(_label(r, FIG2_K), instance_label(r.spec.instance), r.status)].append(r)
    rows = []
    for (lab, inst, status), rs in sorted(groups.items()):
        why = rs[0].message or rs[0].termination or "-"
        rows.append([lab, inst, status, str(len(rs)), why.replace("|", "/").replace("\n", " ")[:300]])
    return _table(["method", "instance", "status", "runs", "why (first run)"], rows)


# ---------------------------------------------------------------- figures


def _new_axes():
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7, 5), dpi=110)
    return fig, fig.add_subplot(1, 1, 1)


def _save(fig, files: dict, name: str) -> None:
    """Render ``fig`` as PNG into ``files[name]`` (written with the README, all or none)."""
    import io

    buf = io.BytesIO()
    fig.savefig(buf, format="png", bbox_inches="tight")
    files[name] = buf.getvalue()


def load_frontier(path: str | os.PathLike) -> dict:
    """A frontier file written by ``rsbench pareto --out`` (ValueError naming the file and field otherwise)."""
    try:
        obj = json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise ValueError(f"{path}: not a readable frontier file ({exc})") from None
    if not isinstance(obj, dict) or obj.get("format") != "rsbench-frontier":
        raise ValueError(f"{path}: format: expected 'rsbench-frontier'")
    pts = obj.get("points")
    if not isinstance(pts, list):
        raise ValueError(f"{path}: points: expected a list")
    for i, p in enumerate(pts):
        if not isinstance(p, dict) or not isinstance(p.get("trains"), int) or isinstance(p.get("trains"), bool):
            raise ValueError(f"{path}: points[{i}].trains: expected a whole number")
        km = p.get("empty_km")
        if km is not None and (not isinstance(km, (int, float)) or isinstance(km, bool)):
            raise ValueError(f"{path}: points[{i}].empty_km: expected a number or null")
    return obj


def _frontier_table(fr: dict) -> list[str]:
    rows = []
    for p in fr["points"]:
        gap = p.get("gap")
        rows.append([str(p["trains"]), _fmt(p.get("empty_km"), 0), _fmt(p.get("bound"), 0),
                     "-" if gap is None else f"{100 * gap:.2f}", p.get("status", "-"),
                     "yes" if p.get("proven") else "no",
                     "-" if p.get("empty_km") is None else ("no" if p.get("dominated") else "yes"),
                     _fmt(p.get("seconds"), 1)])
    return _table(["trains", "least empty km", "bound", "gap, %", "status", "proven", "pareto", "seconds"], rows)


def _frontier_text(fr: dict, path: str) -> list[str]:
    n = len(fr["points"])
    proven = sum(bool(p.get("proven")) for p in fr["points"])
    how = ("branch-and-price with the fleet-size row in the master" if fr.get("method") == "colgen"
           else f"the partitioning ILP with the fleet-size row over the full mode-2 pool ({fr.get('solver')})")
    lines = [f"Solid line: the fleet-size frontier of `{fr.get('instance')}`, the least empty km for every number "
             f"of trains from the minimum fleet to the fleet of the empty-km optimum ({how}; every plan judged by "
             f"the validator). {proven} of {n} points proven optimal"
             + ("" if proven == n else " (hollow squares: a gap, in the table)") + "; "
             + ("monotone" if fr.get("monotone") else "not monotone")
             + ("" if fr.get("complete") else " over the plans found") + f". From `{path}`"
             + (f", made by `{fr['command']}`" if fr.get("command") else "")
             + (f" in {fr['seconds']:.0f} s" if isinstance(fr.get("seconds"), (int, float)) else "")
             + (f" ({fr['run_note']})" if fr.get("run_note") else "") + ".", ""]
    return lines + _frontier_table(fr)


def _fig2(data: ReportData, inst: str, out: dict, frontier: dict | None = None) -> tuple[str | None, list[str]]:
    from .plots import plot_empty_km_vs_trains

    runs: dict[str, tuple[list, list]] = {}
    chosen: dict[str, list[Record]] = defaultdict(list)
    rs = [r for r in data.solves if instance_label(r.spec.instance) == inst and _has_plan(r)]
    ks_by_solver: dict[str, set] = defaultdict(set)
    for r in rs:
        if r.spec.option("k") is not None:
            ks_by_solver[r.label].add(r.spec.option("k"))
    for r in rs:
        if r.spec.option("k") is None:
            chosen[_label(r, FIG2_K)].append(r)
        else:
            ks = ks_by_solver[r.label]
            k_use = FIG2_K if FIG2_K in ks else max(ks)  # a method out of reach at k=20 shows its largest k
            if r.spec.option("k") == k_use:
                chosen[_label(r, FIG2_K)].append(r)
    for lab, group in chosen.items():
        runs[lab] = ([r.trains for r in group], [r.empty_km for r in group])
    if not runs:
        return None, []
    bound = data.best_bounds().get(inst)
    fig, ax = _new_axes()
    pts = None
    if frontier is not None:
        pts = [(p["trains"], p["empty_km"], bool(p.get("proven"))) for p in frontier["points"]
               if p.get("empty_km") is not None]
    plot_empty_km_vs_trains(runs, bound=bound[0] if bound else None, frontier=pts,
                            frontier_label=("fleet-size frontier (proven)" if frontier and frontier.get("complete")
                                            else "fleet-size frontier: best plan found per fleet size"),
                            title=f"Empty km against trains, k = {FIG2_K} ({inst})", ax=ax)
    name = "fig2_empty_km_vs_trains.png"
    _save(fig, out, name)
    rows = []
    for lab, group in sorted(chosen.items()):
        rows.append([lab, str(len(group)), _ms([r.empty_km for r in group]), _ms([r.trains for r in group], 2)])
    return name, _table(["method", "runs", "empty km (mean +- SEM)", "trains (mean +- SEM)"], rows)


def _fig3(data: ReportData, inst: str, out: dict) -> tuple[str | None, list[str]]:
    from .plots import plot_empty_km_vs_k

    for solver in EXACT_SOLVERS:
        rs = [r for r in data.solves if instance_label(r.spec.instance) == inst and r.spec.option("subgraph_solver") == solver
              and r.spec.option("k") is not None and _has_plan(r)]
        if len({r.spec.option("k") for r in rs}) >= 2:
            break
    else:
        return None, ["Fewer than two subgraph sizes with an exact subgraph solver: no Fig. 3 analogue.", ""]
    fig, ax = _new_axes()
    ax, fit = plot_empty_km_vs_k([r.spec.option("k") for r in rs], [r.empty_km for r in rs],
                                 title=f"Empty km against subgraph size, {solver} ({inst})", ax=ax)
    name = "fig3_empty_km_vs_k.png"
    _save(fig, out, name)
    ks = sorted({r.spec.option("k") for r in rs})
    lines = [
        f"Subgraph solver `{solver}`, {len(rs)} runs at k = {', '.join(map(str, ks))}.",
        "",
        f"Linear fit: slope **{fit.slope:.4g}** km per unit of k (+- {fit.stderr:.2g}), intercept "
        f"{fit.intercept:.1f}, p = **{fit.p_value:.2g}**, R^2 = **{fit.r2:.3f}** (n = {fit.n}). "
        f"The paper: a {PAPER_FIG3['slope']} slope, p = {PAPER_FIG3['p_value']:.1e}, R^2 = {PAPER_FIG3['r2']}.",
        "",
    ]
    rows = [[str(k), _ms([r.empty_km for r in rs if r.spec.option("k") == k]), _ms([r.trains for r in rs if r.spec.option("k") == k], 2),
             _ms([r.wall_seconds for r in rs if r.spec.option("k") == k], 2)] for k in ks]
    return name, lines + _table(["k", "empty km (mean +- SEM)", "trains", "seconds"], rows)


def _scaling(data: ReportData, out: dict) -> tuple[str | None, list[str]]:
    from .appendix import estimate, fit_growth, upper_bound
    from .plots import plot_cycle_scaling

    pts = []
    for r in data.counts:
        n = r.instance_info.get("trips")
        m = r.instance_info.get("stations")
        if n is None or r.cycles is None:
            continue
        secs = r.extra.get("enumerate_seconds", r.wall_seconds)
        pts.append((int(n), int(m or 5), int(r.cycles), r.status == "optimal", secs,
                    instance_label(r.spec.instance), r.spec.options.get("mode", 1), r.termination))
    if not pts:
        return None, ["No `enumerate` runs in these records: no cycle-count scaling.", ""]
    pts.sort()
    # the scaling law: generated timetables (generate_sized) of the commonest stations and mode;
    # other counts (presets, files, other modes) are listed in the table only
    sized = [p for p in pts if p[5].startswith("n")] or pts
    m0, mode0 = Counter((p[1], p[6]) for p in sized).most_common(1)[0][0]
    series = [p for p in sized if p[1] == m0 and p[6] == mode0]
    est_n = sorted({p[0] for p in series})
    est_c = [estimate(n, m0).total_from_0 for n in est_n]
    done = [p for p in series if p[3] and p[2] > 0]
    fit = None
    if len({p[0] for p in done}) >= 3:
        fit = fit_growth([p[0] for p in done], [p[2] for p in done], stations=m0)
    fig, ax = _new_axes()
    plot_cycle_scaling([p[0] for p in series], [p[2] for p in series], complete=[p[3] for p in series],
                       estimate=(est_n, est_c), exponent=fit.exponent if fit else None,
                       title=f"Cycle count against trips (m = {m0} stations, mode {mode0})", ax=ax)
    name = "cycle_scaling.png"
    _save(fig, out, name)
    lines = []
    if fit:
        lines += [f"Log-log fit over {fit.n_points} complete counts: cycles ~ n^**{fit.exponent:.2f}** "
                  f"(+- {fit.exponent_stderr:.2f}, R^2 {fit.r2_loglog:.3f}); the appendix estimate's own "
                  f"log-log slope over the same sizes: "
                  + (f"{fit.estimate_exponent:.2f}" if fit.estimate_exponent is not None else "-")
                  + f"; the appendix's asymptotic O(n^(T'/t')) = O(n^{fit.appendix_exponent:g}).", "",
                  f"Verdict: {fit.verdict}.", ""]
    stops = [p for p in series if not p[3]]
    if stops:
        s = stops[0]
        lines += [f"Enumeration stops at n = {s[0]} ({s[7] or 'budget exceeded'}; {s[2]:,} cycles found before).", ""]
    ub = upper_bound(max(p[0] for p in pts))
    lines += [f"The appendix upper bound n^(T/t) (T = 48 h, t = 1.1 h) at n = {ub.trips}: 10^{ub.log10:.1f}, "
              f"far off this plot.", ""]
    rows = [[p[5], str(p[0]), str(p[1]), str(p[6]), f"{p[2]:,}", "yes" if p[3] else "no (budget)", f"{p[4]:.2f}",
             f"{estimate(p[0], p[1]).total_from_0:,}"] for p in pts]
    return name, lines + _table(["instance", "trips", "stations", "mode", "cycles", "complete", "seconds",
                                 "appendix estimate"],
                                rows)


# ---------------------------------------------------------------- provenance


def _provenance(data: ReportData, command: str) -> list[str]:
    commits = Counter(r.commit for r in data.records if r.commit)
    machines = Counter(canonical_json(r.machine) for r in data.records if r.machine)
    versions: dict[str, Counter] = defaultdict(Counter)
    for r in data.records:
        for k, v in (r.versions or {}).items():
            versions[k][v] += 1
    started = sorted(r.started_at for r in data.records if r.started_at)
    lines = [
        f"- Report command: `{command}`",
        f"- Report written {utc_now()} at commit `{git_commit()}`",
        f"- Records: `{data.source}`, {len(data.records)} runs"
        + (f", started {started[0]} to {started[-1]}" if started else ""),
        "- Sweep commits: " + (", ".join(f"`{c}` ({n} runs)" for c, n in commits.most_common()) or "-"),
    ]
    for mj, n in machines.most_common():
        m = json.loads(mj)
        lines.append(f"- Machine ({n} runs): {m.get('cpu')}, {m.get('cores')} cores, {m.get('memory_gb')} GiB, "
                     f"{m.get('os', '')}, host sha256 {m.get('hostname_sha256')}")
    if not machines:
        m = machine_info()
        lines.append(f"- Machine (report): {m['cpu']}, {m['cores']} cores, {m['memory_gb']} GiB")
    vers = versions or {k: Counter({v: 1}) for k, v in package_versions().items()}
    lines.append("- Package versions: " + ", ".join(
        f"{k} " + "/".join(v for v, _ in c.most_common()) for k, c in sorted(vers.items())))
    return lines + [""]


def build_report(
    results: str | os.PathLike,
    out: str | os.PathLike,
    *,
    title: str | None = None,
    command: str | None = None,
    notes: Sequence[str] = (),
    frontier: str | os.PathLike | None = None,
) -> Path:
    """Write ``out/README.md`` and the PNG figures from a results file; returns the README path.

    ``notes`` are paragraphs placed under the title (for example the sweep
    commands that made the records). ``frontier``: a frontier file of the
    report's instance (``rsbench pareto --out``) drawn in Fig. 2; None:
    ``out/frontier.json`` when it exists.
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    from .instances.files import atomic_write_files, same_file

    out = Path(out)
    if out.exists() and not out.is_dir():
        raise ValueError(f"--out {out}: is a file; expected a folder for README.md and the figures")
    data = load_report_data(results)
    if not data.records:
        raise ValueError(f"{results}: no readable records" + (f" ({len(data.problems)} corrupt lines)"
                                                              if data.problems else ""))
    files: dict[str, bytes] = {}
    command = command or "rsbench " + " ".join(shlex.quote(a) for a in sys.argv[1:])
    inst = data.main_instance()
    if frontier is None and (out / FRONTIER_FILE).is_file():
        frontier = out / FRONTIER_FILE
    fr = load_frontier(frontier) if frontier is not None else None
    status = Counter(r.status for r in data.records)
    lines = [f"# {title or 'rsbench report: ' + out.name}", "",
             f"{len(data.records)} runs: " + ", ".join(f"{n} {s}" for s, n in status.most_common()) + ".", ""]
    for note in notes:
        lines += [str(note), ""]
    if data.problems:
        lines += ["**Corrupt lines skipped** (reported, not silently dropped):", ""]
        lines += [f"- line {p.line}: {p.message}" for p in data.problems] + [""]

    lines += ["## Fig. 2 analogue: empty km against trains", ""]
    if inst:
        name, tab = _fig2(data, inst, files, fr)
        if name:
            lines += [f"![Fig. 2 analogue]({name})", "",
                      f"Instance `{inst}`; divide-and-conquer at k = {FIG2_K} (a method that could not run at "
                      f"k = {FIG2_K} is shown at its largest k, labelled). Small dots: every run; large markers: "
                      f"the mean with its standard error; dashed: the best proven bound.", ""] + tab
            if fr is not None:
                shown = os.path.relpath(frontier, out)  # as seen from the report folder
                lines += ["", "### The fleet-size frontier", ""] + _frontier_text(fr, shown)
    else:
        lines += ["No run with a plan.", ""]

    lines += ["## Fig. 3 analogue: empty km against subgraph size", ""]
    if inst:
        name, tab = _fig3(data, inst, files)
        lines += ([f"![Fig. 3 analogue]({name})", ""] if name else []) + tab

    lines += ["## Cycle-count scaling against the appendix", ""]
    name, tab = _scaling(data, files)
    lines += ([f"![cycle scaling]({name})", ""] if name else []) + tab

    lines += ["## Every method: mean and standard error", "",
              "Gap to the best bound: (empty km - bound) / empty km, per run, against the best proven lower bound "
              "of that instance (the `colgen` bound where present).", ""]
    lines += _method_table(data)
    lines += ["### Best bounds", ""] + _bounds_table(data)
    lines += ["### HiGHS against SCIP", ""] + _highs_scip_table(data)
    lines += ["## Runs that did not run or failed", "",
              "Unavailable (a missing backend or credentials), error (the message), infeasible, or stopped by a "
              "limit without a plan of its own:", ""] + _failures_table(data)
    lines += ["## Provenance", ""] + _provenance(data, command)
    files["README.md"] = "\n".join(lines).encode("utf-8")
    for name in files:
        if same_file(out / name, results):
            raise ValueError(f"--out {out}: would write {name} over the results file {results}; expected another folder")
    atomic_write_files({out / name: content for name, content in files.items()})
    return out / "README.md"
