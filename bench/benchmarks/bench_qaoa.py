"""Benchmarks of the QAOA simulator and solvers (issue 5).

Run with ``.venv/bin/python -m pytest bench/benchmarks/bench_qaoa.py --benchmark-only``
(add ``-m "not slow"`` to skip the 24/26-qubit rounds). Quality and ratios go
to ``benchmark.extra_info``:

- ``test_sim_vs_aer_20q_p5``: our simulator against qiskit-aer on the same
  20-qubit, p = 5 circuit with 10,000 shots, in the same run (``speedup``),
  plus the exact-probability total variation distance between the two; on
  G(20, 0.3) and on a divide-and-conquer subgraph of the paper-sized instance.
- ``test_qokit_peer``: QOKit as a second peer, when it is installed.
- ``test_scaling``: our p = 5 run plus 10,000 samples at 12 .. 26 qubits
  (Aer alongside up to 20 qubits).
- ``test_delta_sweep``: the linear-ramp ablation over ``(Delta_beta,
  Delta_gamma)`` on subgraphs of the paper-sized instance; it fixed
  :data:`rsbench.solvers.qaoa.DEFAULT_DELTAS`.
- ``test_subgraph_solve_seconds``: seconds per divide-and-conquer subgraph
  solve for ``qaoa-p1``, ``qaoa-p5`` (k = 20) and ``qaoa-iqm`` on fake
  Garnet (k = 5 .. 12, 1000 shots).
"""

from __future__ import annotations

import time
from functools import lru_cache

import numpy as np
import pytest

from rsbench.formulations import qubo
from rsbench.formulations.subgraph import Subgraph
from rsbench.solvers import qaoa, qaoa_qiskit, qaoa_sim

SHOTS = 10_000


def gnp_subgraph(k: int, p: float = 0.3, seed: int = 0) -> Subgraph:
    """G(k, p) with weights like mode-1 cycles (2 x full km: 1000 .. 8000)."""
    rng = np.random.default_rng(seed)
    edges = [(i, j) for i in range(k) for j in range(i + 1, k) if rng.random() < p]
    return Subgraph(rng.integers(1000, 8000, k), np.array(edges, dtype=np.int64).reshape(-1, 2))


@lru_cache(maxsize=1)
def _paper_graph():
    from rsbench.formulations.conflict import ConflictGraph
    from rsbench.formulations.enumerate import enumerate_cycles
    from rsbench.instances.generator import generate

    inst = generate("paper-190", seed=0)
    pool = enumerate_cycles(inst.timetable, inst.params, mode=1)
    return ConflictGraph(pool)


def paper_subgraphs(k: int, n: int = 4) -> list[Subgraph]:
    """Subgraphs of the paper-190 conflict graph: the divide-and-conquer "full-trips" pick
    (two tie-break seeds) and uniformly random node sets (the rest)."""
    from rsbench.solvers.dnc import select_subgraph

    g = _paper_graph()
    out = []
    for s in range(n):
        rng = np.random.default_rng(s)
        rank = rng.permutation(g.n_nodes)
        strategy = "full-trips" if s < 2 else "random"
        out.append(g.subgraph(select_subgraph(g, k, strategy, rank, rng)))
    return out


def _ours(model: qubo.Ising, gammas, betas, shots: int, seed: int) -> np.ndarray:
    return qaoa_sim.evolve(model, gammas, betas).sample(shots, np.random.default_rng(seed))


@pytest.mark.parametrize("graph", ["gnp-0.3", "paper-190-full-trips"])
def test_sim_vs_aer_20q_p5(benchmark, graph):
    """Min of 10 rounds of ours against the min of 3 Aer runs (build, transpile, run), same process.

    ``gnp-0.3`` is G(20, 0.3); ``paper-190-full-trips`` is the 20-node subgraph
    divide-and-conquer picks first on the paper-sized instance (denser: more
    RZZ gates for Aer, the same cost for us).
    """
    sub = gnp_subgraph(20, 0.3, seed=1) if graph == "gnp-0.3" else paper_subgraphs(20, 1)[0]
    m = qubo.ising(sub)
    ang = qaoa.linear_ramp(m, 5)
    g, b = ang["gammas"], ang["betas"]
    _ours(m, g, b, SHOTS, 0)  # compile / load the kernels outside the timing
    aer_times = []
    for seed in range(3):
        t = time.perf_counter()
        qaoa_qiskit.aer_counts(m, g, b, SHOTS, seed=seed)
        aer_times.append(time.perf_counter() - t)
    benchmark.pedantic(_ours, args=(m, g, b, SHOTS, 0), rounds=10, iterations=1)
    ours = benchmark.stats.stats.min
    aer = min(aer_times)
    probs_ours = qaoa_sim.evolve(m, g, b).probabilities()
    probs_aer = qaoa_qiskit.aer_probabilities(m, g, b)
    benchmark.extra_info.update(
        graph=graph,
        qubits=20,
        edges=int(len(sub.edges)),
        p=5,
        shots=SHOTS,
        aer_seconds=aer,
        ours_seconds=ours,
        speedup=aer / ours,
        tvd_exact=float(0.5 * np.abs(probs_ours - probs_aer).sum()),
    )


def test_qokit_peer(benchmark):
    qokit = pytest.importorskip("qokit", reason="QOKit not installed (its registry wheel has only the numpy simulator)")
    sub = gnp_subgraph(20, 0.3, seed=1)
    m = qubo.ising(sub).scaled(1 / qubo.ising(sub).scale)
    ang = qaoa.linear_ramp(m, 5)
    terms = [(float(v), (i,)) for i, v in enumerate(m.h)] + [
        (float(v), (int(a), int(c))) for (a, c), v in zip(m.edges, m.couplings)
    ]
    sim = qokit.fur.choose_simulator(name="auto")(20, terms=terms)

    def run():
        r = sim.simulate_qaoa(list(ang["gammas"]), list(-ang["betas"]))
        return sim.get_probabilities(r)

    benchmark.pedantic(run, rounds=1, iterations=1)
    benchmark.extra_info.update(qubits=20, p=5, simulator=type(sim).__name__)


@pytest.mark.parametrize(
    "n", [12, 16, 20, pytest.param(24, marks=pytest.mark.slow), pytest.param(26, marks=pytest.mark.slow)]
)
def test_scaling(benchmark, n):
    sub = gnp_subgraph(n, 0.3, seed=n)
    m = qubo.ising(sub)
    ang = qaoa.linear_ramp(m, 5)
    g, b = ang["gammas"], ang["betas"]
    rounds = 1 if n >= 24 else 10
    if n < 24:
        _ours(m, g, b, SHOTS, 0)
    benchmark.pedantic(_ours, args=(m, g, b, SHOTS, 0), rounds=rounds, iterations=1)
    info = {"qubits": n, "p": 5, "shots": SHOTS, "ours_seconds": benchmark.stats.stats.min}
    if n <= 20:  # min of two Aer runs: the first in a process also pays for qiskit's imports
        aer = []
        for seed in range(2):
            t = time.perf_counter()
            qaoa_qiskit.aer_counts(m, g, b, SHOTS, seed=seed)
            aer.append(time.perf_counter() - t)
        info["aer_seconds"] = min(aer)
        info["speedup"] = info["aer_seconds"] / info["ours_seconds"]
    benchmark.extra_info.update(info)


DELTA_BETAS = (0.15, 0.3, 0.55, 0.8)
DELTA_GAMMAS = (0.3, 0.6, 1.0, 2.0, 5.0)


def test_delta_sweep(benchmark):
    """Linear-ramp p = 5 ablation: mean p_optimum and mean expectation gap per (Delta_beta, Delta_gamma)."""
    k = 14
    subs = paper_subgraphs(k, 4)
    data = []
    for sub in subs:
        m = qubo.ising(sub)
        om = qaoa.optimum_mask(sub)
        d = qubo.diagonal(m)
        data.append((m, om, d, float(-d.min())))

    def sweep():
        table = {}
        for db in DELTA_BETAS:
            for dg in DELTA_GAMMAS:
                popt, ratio, indep = [], [], []
                for m, om, d, wopt in data:
                    ang = qaoa.linear_ramp(m, 5, (db, dg))
                    pr = qaoa_sim.evolve(m, ang["gammas"], ang["betas"]).probabilities()
                    popt.append(float(pr[om].sum()))
                    ratio.append(float(-(pr @ d)) / wopt)  # <-H> / W*, negative when penalties dominate
                    indep.append(float(pr[d <= 0].sum()))  # mass on states with energy <= 0
                table[f"{db}/{dg}"] = {
                    "p_optimum": float(np.mean(popt)),
                    "energy_ratio": float(np.mean(ratio)),
                    "p_nonpositive": float(np.mean(indep)),
                }
        return table

    table = benchmark.pedantic(sweep, rounds=1, iterations=1)
    best = max(table, key=lambda key: table[key]["p_optimum"])
    benchmark.extra_info.update(
        k=k,
        subgraphs=len(subs),
        table=table,
        best=best,
        default=f"{qaoa.DEFAULT_DELTAS[0]}/{qaoa.DEFAULT_DELTAS[1]}",
    )


@pytest.mark.parametrize("name,k", [("qaoa-p1", 20), ("qaoa-p5", 20), ("random-baseline", 20)])
def test_subgraph_solve_seconds(benchmark, name, k):
    subs = paper_subgraphs(k, 2)
    if name == "random-baseline":

        def solver(sub, rng):  # uniform samples, same pruning (the paper's "random" solver)
            states = rng.integers(0, 2**sub.k, SHOTS)
            nodes, info = qaoa.solve_samples(sub, states)
            return nodes, info

    else:
        solver = qaoa.make_qaoa_p1() if name == "qaoa-p1" else qaoa.make_qaoa_p5()
    solver(subs[0], np.random.default_rng(0))  # warm up

    def run():
        return [solver(s, np.random.default_rng(i)) for i, s in enumerate(subs)]

    sols = benchmark.pedantic(run, rounds=1, iterations=1)
    if name == "random-baseline":
        weights = [int(info["best_weight"]) for _, info in sols]
        info = {}
    else:
        weights = [int(s.info["best_weight"]) for s in sols]
        info = {
            "p_optimum": [s.info["p_optimum"] for s in sols],
            "fraction_independent": [s.info["fraction_independent"] for s in sols],
        }
    opt = [int(-qubo.diagonal(s).min()) for s in subs]
    benchmark.extra_info.update(
        solver=name,
        k=k,
        seconds_per_subgraph=benchmark.stats.stats.min / len(subs),
        best_weight=weights,
        optimum_weight=opt,
        **info,
    )


@pytest.mark.parametrize("k", [5, 8, 10, 12])
def test_fake_garnet_seconds(benchmark, k):
    pytest.importorskip("iqm.qiskit_iqm.fake_backends")
    from rsbench.solvers.iqm import make_qaoa_iqm

    sub = paper_subgraphs(k, 1)[0]
    solver = make_qaoa_iqm("fake-garnet", shots=1000)
    solver(paper_subgraphs(5, 1)[0], np.random.default_rng(0))  # import and load the backend once
    sol = benchmark.pedantic(solver, args=(sub, np.random.default_rng(1)), rounds=1, iterations=1)
    i = sol.info
    benchmark.extra_info.update(
        backend="fake-garnet",
        k=k,
        shots=1000,
        depth=i["depth"],
        two_qubit_gates=i["two_qubit_gates"],
        seconds_transpile=i["seconds_transpile"],
        seconds_run=i["seconds_run"],
        p_optimum=i["p_optimum"],
        p_optimum_ideal=i["p_optimum_ideal"],
        best_weight=i["best_weight"],
        optimum_weight=i["optimum_weight"],
    )
