"""The IQM path at the paper's scale: routing per k, and noisy runs on fake Aphrodite (Emerald stand-in).

``python -m rsbench.iqm_scale [--out reports/qaoa-frontier/iqm-scale.md]``
writes one Markdown file with two tables, both on the subgraphs that
divide-and-conquer meets on ``paper-190`` (seed 0, mode-1 pool, the paper's
``full-trips`` selection, each solved exactly before the next is selected):

1. **Routing**: for k = 8 .. 16 and ``--routing-subgraphs`` subgraphs per k,
   the transpiled depth and CZ count of the p = 1 circuit on fake Garnet and
   fake Aphrodite for ``optimization_level`` 1 and 3 with qiskit's SABRE
   routing and with the swap network
   (:func:`rsbench.solvers.iqm.transpile_qaoa`), against the ideal ``2 |E|``
   CZ of an all-to-all device.
2. **Scale**: for k = 8 .. 16 and ``--subgraphs`` subgraphs per k, the
   ``qaoa-iqm`` solver with its defaults on fake Aphrodite: transpiled depth,
   CZ count, seconds, ``p_optimum`` of the noisy run (with its binomial
   standard error) against the noiseless state's, the best pruned weight
   against the optimum, and what 10,000 shots would cost in QPU seconds as
   far as the fake backend's own figures tell (its gate durations; see the
   note the file carries).

Shots per k are ``--shots`` (``k:shots`` pairs); noisy simulation time grows
with shots x 2^k. The file is written atomically.
"""

from __future__ import annotations

import argparse
import platform
import sys
import time
from pathlib import Path

import numpy as np

__all__ = ["dnc_subgraphs", "routing_rows", "scale_rows", "render", "main"]

ROUTING_CONFIGS = (("sabre", 1), ("sabre", 3), ("swap-network", 1), ("swap-network", 3))
DEFAULT_SHOTS = {8: 1000, 9: 1000, 10: 1000, 11: 1000, 12: 1000, 13: 500, 14: 500, 15: 250, 16: 250}
PAPER_SHOTS = 10_000


def dnc_subgraphs(k: int, n: int, seed: int = 0) -> list:
    """The first ``n`` subgraphs divide-and-conquer selects on paper-190 at size ``k``.

    Selection ``full-trips`` (ties by the seed's permutation), each subgraph
    solved exactly (``exact-clique``) and removed with its neighbours before
    the next one is selected, as in Algorithm 1.
    """
    from .formulations.conflict import ConflictGraph
    from .formulations.enumerate import enumerate_cycles
    from .instances.generator import generate
    from .solvers.dnc import make_subgraph_solver, select_subgraph
    from .solvers.greedy import tie_rank

    inst = generate("paper-190", seed=seed)
    graph = ConflictGraph(enumerate_cycles(inst.timetable, inst.params, mode=1))
    rank = tie_rank(graph.n_nodes, seed)
    rng = np.random.default_rng(seed)
    exact = make_subgraph_solver("exact-clique")
    out = []
    while len(out) < n and graph.n_active:
        sub = graph.subgraph(select_subgraph(graph, k, "full-trips", rank, rng))
        out.append(sub)
        chosen = sub.nodes[exact(sub, rng).nodes]
        graph.remove_with_neighbours(chosen) if chosen.size else graph.remove(sub.nodes)
    return out


def routing_rows(backends: dict, subgraphs: dict[int, list]) -> list[dict]:
    """Mean depth and CZ count per (backend, k, routing, level) over the subgraphs of each k."""
    from .formulations.qubo import ising
    from .solvers.iqm import transpile_qaoa, transpile_stats
    from .solvers.qaoa import train_p1

    rows = []
    for bname, backend in backends.items():
        for k, subs in subgraphs.items():
            models = [ising(s) for s in subs]
            angles = [train_p1(m) for m in models]
            ideal = [2 * int(np.count_nonzero(m.couplings)) for m in models]
            for routing, level in ROUTING_CONFIGS:
                cz, depth, secs = [], [], []
                for m, a in zip(models, angles):
                    t = time.perf_counter()
                    tc = transpile_qaoa(m, a["gammas"], a["betas"], backend, routing=routing, optimization_level=level, seed=1)
                    secs.append(time.perf_counter() - t)
                    st = transpile_stats(tc)
                    cz.append(st["two_qubit_gates"])
                    depth.append(st["depth"])
                rows.append({
                    "backend": bname, "k": k, "routing": routing, "level": level, "n": len(subs),
                    "ideal_cz": float(np.mean(ideal)), "cz": float(np.mean(cz)), "depth": float(np.mean(depth)),
                    "cz_ratio": float(np.mean(np.divide(cz, ideal))), "seconds": float(np.mean(secs)),
                })
    return rows


def scale_rows(subgraphs: dict[int, list], shots: dict[int, int], backend: str = "fake-aphrodite", progress=None) -> list[dict]:
    """One row per subgraph: the default ``qaoa-iqm`` solver on ``backend`` (seeded, rng 1)."""
    from .solvers.iqm import make_qaoa_iqm

    rows = []
    solvers = {}
    for k, subs in subgraphs.items():
        n_shots = int(shots[k])
        solver = solvers.setdefault(n_shots, make_qaoa_iqm(backend, shots=n_shots, max_qubits=max(subgraphs)))
        for j, sub in enumerate(subs):
            t = time.perf_counter()
            i = solver(sub, np.random.default_rng(1)).info
            ns = i["gate_ns_per_shot"]
            p = i["p_optimum"]
            rows.append({
                "k": k, "subgraph": j, "couplings": int(len(sub.edges)), "shots": n_shots,
                "depth": i["depth"], "cz": i["two_qubit_gates"], "ideal_cz": i["ideal_two_qubit_gates"],
                "qubits": len(i["physical_qubits"]),
                "seconds": time.perf_counter() - t, "seconds_run": i["seconds_run"],
                "p_optimum": p, "p_optimum_se": float(np.sqrt(p * (1 - p) / n_shots)), "p_optimum_ideal": i["p_optimum_ideal"],
                "best_ratio": i["best_weight"] / i["optimum_weight"], "fraction_independent": i["fraction_independent"],
                "gate_ns_per_shot": ns, "qpu_seconds": i["qpu_seconds"],
                "gate_seconds_10k": None if ns is None else ns * 1e-9 * PAPER_SHOTS,
            })
            if progress:
                progress(rows[-1])
    return rows


def _f(x, nd=1) -> str:
    return "-" if x is None else f"{x:.{nd}f}"


def render(routing: list[dict], scale: list[dict], *, command: str, machine: str, seconds: float, done: bool = True) -> str:
    """The Markdown of ``reports/qaoa-frontier/iqm-scale.md`` (``done=False``: a run in progress)."""
    out = [
        "# QAOA on IQM backends at the paper's scale (k = 8 .. 16)",
        "",
        *([] if done else [f"**Run in progress** ({len(scale)} noisy runs so far); rerun the command to redo it.", ""]),
        f"Generated by `{command}` on {machine} in {seconds:.0f} s. Subgraphs: the first ones",
        "divide-and-conquer selects on `paper-190` (seed 0, mode-1 pool, `full-trips`, each solved",
        "exactly and removed with its neighbours before the next), p = 1 with the analytic angles,",
        "lambda = 4 max w. Fake backends are iqm-client's noisy simulators; **fake Aphrodite is the",
        "stand-in for Emerald** (54 qubits, same lattice family, not Emerald's calibration).",
        "",
        "## Routing: CZ count and depth per k",
        "",
        "Mean over the subgraphs of each k of the transpiled p = 1 circuit; *ideal* is `2 |E|`, one",
        "RZZ (2 CZ) per coupling on an all-to-all device. `swap-network`: the couplings routed on a",
        "line of k physical qubits by qiskit's `Commuting2qGateRouter` (`SwapStrategy.from_line`),",
        "the line as the initial layout; `sabre`: qiskit's preset pass manager alone.",
        "",
        "| backend | k | n | ideal CZ | sabre L1 CZ / depth | sabre L3 CZ / depth | swap-network L1 CZ / depth | swap-network L3 CZ / depth | best CZ / ideal |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    keyed = {(r["backend"], r["k"], r["routing"], r["level"]): r for r in routing}
    for bname, k in dict.fromkeys((r["backend"], r["k"]) for r in routing):
        cells = [keyed[(bname, k, ro, lv)] for ro, lv in ROUTING_CONFIGS]
        best = min(cells, key=lambda r: r["cz"])
        out.append(
            f"| {bname} | {k} | {cells[0]['n']} | {cells[0]['ideal_cz']:.0f} | "
            + " | ".join(f"{c['cz']:.0f} / {c['depth']:.0f}" for c in cells)
            + f" | {best['cz_ratio']:.2f} ({best['routing']} L{best['level']}) |"
        )
    out += [
        "",
        "## Noisy runs on fake Aphrodite (Emerald stand-in)",
        "",
        "The `qaoa-iqm` solver with its defaults (`routing=\"swap-network\"`, `optimization_level=3`),",
        "seeded (`rng = default_rng(1)`). *p_opt noisy*: share of the shots that are an optimal",
        "independent set (+- binomial standard error); *noiseless*: the exact probability of the same",
        "circuit's state (our statevector). *best / opt*: best pruned weight over the optimum.",
        "*seconds*: the whole solve on this machine (noisy simulation dominates).",
        "",
        "| k | sub | couplings | shots | qubits | depth | CZ (ideal) | seconds | p_opt noisy | p_opt noiseless | noisy / noiseless | best / opt | raw independent | gate time per shot | 10,000 shots, gate time |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in scale:
        ratio = r["p_optimum"] / r["p_optimum_ideal"] if r["p_optimum_ideal"] else None
        out.append(
            f"| {r['k']} | {r['subgraph']} | {r['couplings']} | {r['shots']} | {r['qubits']} | {r['depth']} | "
            f"{r['cz']} ({r['ideal_cz']}) | {r['seconds']:.1f} | {r['p_optimum']:.4f} +- {r['p_optimum_se']:.4f} | "
            f"{r['p_optimum_ideal']:.4f} | {_f(ratio, 2)} | {r['best_ratio']:.3f} | {r['fraction_independent']:.3f} | "
            f"{_f(r['gate_ns_per_shot'] and r['gate_ns_per_shot'] / 1000, 2)} us | {_f(r['gate_seconds_10k'], 3)} s |"
        )
    out += [
        "",
        "## What the paper's 10,000 shots would cost in QPU seconds",
        "",
        "On hardware the solver records the backend's own figure: `qpu_seconds` is the span from",
        "`execution_started` to `execution_ended` in the job timeline iqm-client returns with the",
        "result (`result.timeline`), next to the job ids and the submission and completion times.",
        "**The fake backends expose no execution timing**: their `run` is a local Aer simulation with",
        "no job timeline, so every fake-backend record says `qpu_seconds: null` (none), never 0.",
        "",
        "The only timing figures a fake backend carries are the gate durations of its error profile",
        "(fake Aphrodite: prx 40 ns, cz 120 ns). The last two columns above are the critical-path gate",
        "time of one shot of the transpiled circuit with those durations, and 10,000 times that. This",
        "is a **lower bound** on the QPU time, not an estimate of it: readout, qubit reset or the",
        "repetition delay between shots, and the server's compilation are not in the fake backend",
        "and are left out, and on real devices they take far longer than the gates. A hardware run",
        "(not possible here: no credentials) would record the real figure per job.",
        "",
    ]
    return "\n".join(out)


def _parse_shots(text: str | None) -> dict[int, int]:
    shots = dict(DEFAULT_SHOTS)
    for part in (text or "").split(","):
        if part.strip():
            k, _, n = part.partition(":")
            try:
                shots[int(k)] = int(n)
            except ValueError:
                raise SystemExit(f"--shots: expected k:shots pairs such as 16:500, got {part!r}") from None
    return shots


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m rsbench.iqm_scale", description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default="reports/qaoa-frontier/iqm-scale.md")
    ap.add_argument("--k", default="8-16", help="sizes, e.g. 8-16 or 8,12,16")
    ap.add_argument("--subgraphs", type=int, default=2, help="noisy runs per k")
    ap.add_argument("--routing-subgraphs", type=int, default=3, help="subgraphs per k in the routing table")
    ap.add_argument("--shots", help="k:shots overrides, e.g. 15:500,16:300 (default 1000; 500 for k = 13, 14; 250 for 15, 16)")
    args = ap.parse_args(argv)
    a, _, b = args.k.partition("-")
    ks = list(range(int(a), int(b) + 1)) if b else [int(x) for x in args.k.split(",")]
    shots = _parse_shots(args.shots)
    missing = [k for k in ks if k not in shots]
    if missing:
        raise SystemExit(f"--shots: no shot count for k = {missing}")
    from .instances.io import atomic_write_text
    from .solvers.iqm import load_backend

    machine = _machine()
    t0 = time.perf_counter()
    n = max(args.subgraphs, args.routing_subgraphs)
    subs = {k: dnc_subgraphs(k, n) for k in ks}
    backends = {name: load_backend(name) for name in ("fake-garnet", "fake-aphrodite")}
    routing = routing_rows(backends, {k: s[: args.routing_subgraphs] for k, s in subs.items()})
    print(f"routing table done ({time.perf_counter() - t0:.0f} s)", file=sys.stderr, flush=True)

    command = ("python -m rsbench.iqm_scale " + " ".join(argv if argv is not None else sys.argv[1:])).strip()
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    so_far: list[dict] = []

    def progress(r):
        so_far.append(r)
        print(f"k={r['k']} sub {r['subgraph']}: {r['shots']} shots, {r['seconds']:.0f} s, "
              f"p_opt {r['p_optimum']:.4f} / {r['p_optimum_ideal']:.4f}", file=sys.stderr, flush=True)
        atomic_write_text(out, render(routing, so_far, command=command, machine=machine,
                                      seconds=time.perf_counter() - t0, done=False))

    scale = scale_rows({k: s[: args.subgraphs] for k, s in subs.items()}, shots, progress=progress)
    atomic_write_text(out, render(routing, scale, command=command, machine=machine, seconds=time.perf_counter() - t0))
    print(f"wrote {out}", file=sys.stderr)
    return 0


def _machine() -> str:
    import os

    model = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as fh:
            model = next((ln.split(":", 1)[1].strip() for ln in fh if ln.startswith("model name")), model)
    except OSError:
        pass
    load = ", load average %.1f at the start" % os.getloadavg()[0] if hasattr(os, "getloadavg") else ""
    return f"{model}, {os.cpu_count()} cores{load}"


if __name__ == "__main__":
    sys.exit(main())
