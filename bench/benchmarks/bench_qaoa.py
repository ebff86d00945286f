"""Benchmarks of the QAOA simulator and solvers.

Run with ``.venv/bin/python -m pytest bench/benchmarks/bench_qaoa.py --benchmark-only``
(add ``-m "not slow"`` to skip the 24/26-qubit rounds). Quality and ratios go
to ``benchmark.extra_info``:

- ``test_sim_vs_aer_20q_p5``: our simulator against qiskit-aer on the same
  20-qubit, p = 5 circuit with 10,000 shots, in the same run (``speedup``),
  plus the exact-probability total variation distance between the two; on
  G(20, 0.3) and on a divide-and-conquer subgraph of the paper-sized instance.
- ``test_peers``: ours against qulacs, qsim, PennyLane Lightning and Aer
  (:mod:`rsbench.sim_peers`), each gate by gate and with the cost layer as
  one diagonal operator where it offers one, at 16, 20, 24 and 26 qubits,
  p = 5, the full state plus 10,000 samples, on the paper-190 "full-trips"
  subgraph and on G(n, 0.3), timed in the same process (min of N rounds,
  each peer's alternating with ours), every peer's state checked against ours first; peak RSS of each.
  A peer form projected (from a smaller size in the same process) past
  ``MAX_PROJECTED_SECONDS`` (``RSBENCH_PEER_MAX_SECONDS``) is recorded as not
  run, with the projection; ``RSBENCH_PEERS`` selects forms. On a
  shared host run it with ``OMP_WAIT_POLICY=passive`` (recorded in
  ``extra_info``): every OpenMP runtime in the process reads it when it
  loads (numba's, which ours runs on, and each peer's), and spinning
  threads otherwise lose their share of an oversubscribed CPU.
- ``test_peers_single_precision``: the peers that offer complex64 (qsim
  only has it), beside ours in double precision.
- ``test_peer_fusion``: qulacs' and qsim's fusion sizes at 20 qubits (it
  chose :data:`rsbench.sim_peers.DEFAULT_FUSION`).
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

import gc
import os
import re
import time
from functools import lru_cache

import numpy as np
import pytest

from rsbench.formulations import qubo
from rsbench.formulations.subgraph import Subgraph
from rsbench import sim_peers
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


# --- speed peers (rsbench.sim_peers) ------------------------------------------------

PEER_QUBITS = [16, 20, pytest.param(24, marks=pytest.mark.slow), pytest.param(26, marks=pytest.mark.slow)]
PEER_ROUNDS = {16: 5, 20: 3, 24: 2, 26: 2}  # per peer form, each beside a run of ours
#: A runner whose first round takes longer than this gets no second round.
LONG_ROUND_SECONDS = 30.0
#: A peer form projected to take longer than this per round (build plus run) is not run;
#: the projection is its time at the largest size already run in this process, x 2^(extra qubits).
MAX_PROJECTED_SECONDS = float(os.environ.get("RSBENCH_PEER_MAX_SECONDS", "120"))
#: ``RSBENCH_PEERS="lightning/diagonal/double,..."`` runs only the forms listed (the rest are
#: recorded as not selected): for a single large size without the smaller ones before it.
SELECTED_FORMS = [f for f in os.environ.get("RSBENCH_PEERS", "").split(",") if f]
_PEER_SECONDS: dict = {}  # (graph, label) -> (qubits, build + min run seconds), for the projection


def _peak_reset() -> float:
    """Reset this process's peak RSS (``/proc/self/clear_refs``); return the current RSS in MiB."""
    gc.collect()
    with open("/proc/self/clear_refs", "w") as f:
        f.write("5")
    return _status_mib("VmRSS")


def _status_mib(key: str) -> float:
    with open("/proc/self/status") as f:
        return int(re.search(rf"{key}:\s+(\d+)", f.read()).group(1)) / 1024


def _workload(graph: str, n: int):
    sub = gnp_subgraph(n, 0.3, seed=n) if graph == "gnp-0.3" else paper_subgraphs(n, 1)[0]
    m = qubo.ising(sub)
    ang = qaoa.linear_ramp(m, 5)
    return sub, m, ang["gammas"], ang["betas"]


@lru_cache(maxsize=1)
def _warm_everything() -> bool:
    """One run of ours and of every available peer form at 12 qubits: imports, numba kernels
    (loaded from the cache or compiled), Aer's and Lightning's first-call costs, before any clock."""
    _, m, g, b = _workload("gnp-0.3", 12)
    _ours(m, g, b, SHOTS, 0)
    for peer in sim_peers.PEERS:
        if sim_peers.availability(peer):
            for mode in sim_peers.MODES[peer]:
                for prec in sim_peers.PRECISIONS[peer]:
                    sim_peers.build(peer, m, g, b, mode=mode, precision=prec).sample(SHOTS, 0)
    return True


def _check(run, ours_psi, ours_probs, tol) -> dict:
    """Fidelity and TVD of the peer's final state against ours; fails the benchmark when off."""
    psi = run.state()
    fid = abs(np.vdot(ours_psi, psi)) ** 2
    tvd = 0.5 * float(np.abs(ours_probs - (psi.real**2 + psi.imag**2)).sum())
    del psi
    if not (abs(1 - fid) <= tol and tvd <= tol):
        raise AssertionError(f"{run.peer}/{run.mode}: state differs from ours (1 - fidelity {1 - fid:.2e}, TVD {tvd:.2e})")
    return {"one_minus_fidelity": float(1 - fid), "tvd": tvd}


def _forms(precision_of_peers: str):
    """``(peer, mode, precision)`` to run: each peer's forms in that precision; in double
    precision qsim (single only) runs alongside, in single precision qulacs (double only) does not."""
    for peer in sim_peers.PEERS:
        offered = sim_peers.PRECISIONS[peer]
        precs = [p for p in offered if p == precision_of_peers] or (offered[:1] if precision_of_peers == "double" else [])
        for mode in sim_peers.MODES[peer]:
            for prec in precs:
                yield peer, mode, prec


def _timed(func, times: list, mem: dict | None = None) -> None:
    """Append the seconds of ``func()`` to ``times``; with ``mem``, record the peak RSS it reached."""
    base = _peak_reset() if mem is not None else 0.0
    t = time.perf_counter()
    func()
    times.append(time.perf_counter() - t)
    if mem is not None:
        peak = _status_mib("VmHWM")
        mem.update(peak_rss_mib=peak, peak_rss_added_mib=peak - base)


def _compare(benchmark, graph, n, precision_of_peers):
    """Ours against every peer form, one peer at a time (its rounds alternate with ours), so
    only one peer's circuit and state are in memory; build, check, time, free; fill ``extra_info``."""
    _warm_everything()
    sub, m, g, b = _workload(graph, n)
    diag = qubo.diagonal(m)
    st = qaoa_sim.evolve(m, g, b)
    ours_psi, ours_probs = st.amplitudes(), st.probabilities()
    del st
    info = {"peers": {}, "skipped": {}, "ours": {}}
    ours_times: list = []
    _timed(lambda: _ours(m, g, b, SHOTS, 0), ours_times, info["ours"])
    rounds = PEER_ROUNDS[n]
    for peer, mode, prec in _forms(precision_of_peers):
        label = f"{peer}/{mode}/{prec}"
        av = sim_peers.availability(peer)
        if not av:
            info["skipped"][label] = av.reason
            continue
        if SELECTED_FORMS and label not in SELECTED_FORMS:
            info["skipped"][label] = "not selected (RSBENCH_PEERS)"
            continue
        if (graph, label) in _PEER_SECONDS:
            n0, sec = _PEER_SECONDS[(graph, label)]
            if sec * 2 ** (n - n0) > MAX_PROJECTED_SECONDS:
                info["skipped"][label] = f"projected {sec * 2 ** (n - n0):.0f} s (build + run: {sec:.1f} s at {n0} qubits x 2^{n - n0})"
                continue
        run = sim_peers.build(peer, m, g, b, mode=mode, precision=prec, diag=diag)
        e = {"build_seconds": run.build_seconds, "settings": run.settings}
        e.update(_check(run, ours_psi, ours_probs, 1e-10 if prec == "double" else 1e-4))
        times: list = []
        for r in range(rounds):
            if r > 0 and times[0] > LONG_ROUND_SECONDS:
                break
            _timed(lambda: run.sample(SHOTS, r), times, e if r == 0 else None)
            _timed(lambda: _ours(m, g, b, SHOTS, r), ours_times)
        e.update(seconds=min(times), rounds=len(times))
        info["peers"][label] = e
        _PEER_SECONDS[(graph, label)] = (n, min(times) + run.build_seconds)
        del run
    del ours_psi, ours_probs
    ours = min(ours_times)
    info["ours"].update(seconds=ours, rounds=len(ours_times))
    for e in info["peers"].values():
        e.update(ratio=e["seconds"] / ours, ratio_with_build=(e["seconds"] + e["build_seconds"]) / ours)
    double = [e["seconds"] for lab, e in info["peers"].items() if lab.endswith("/double")]
    benchmark.pedantic(_ours, args=(m, g, b, SHOTS, 0), rounds=1, iterations=1)
    benchmark.extra_info.update(
        graph=graph,
        qubits=n,
        couplings=int(len(sub.edges)),
        p=5,
        shots=SHOTS,
        **info,
        fastest_double_peer=min(double) if double else None,
        ratio_to_fastest_double_peer=min(double) / ours if double else None,
        versions=sim_peers.versions(),
        load_average=_loadavg(),
        omp_wait_policy=os.environ.get("OMP_WAIT_POLICY"),
    )


def _loadavg() -> list[float]:
    with open("/proc/loadavg") as f:
        return [float(x) for x in f.read().split()[:3]]


@pytest.mark.parametrize("n", PEER_QUBITS)
@pytest.mark.parametrize("graph", ["paper-190-full-trips", "gnp-0.3"])
def test_peers(benchmark, graph, n):
    """Ours against every peer in double precision (qsim, single only, alongside), same process."""
    _compare(benchmark, graph, n, "double")


@pytest.mark.parametrize("n", [20, pytest.param(26, marks=pytest.mark.slow)])
def test_peers_single_precision(benchmark, n):
    """The complex64 forms of Lightning and Aer (and qsim) against ours in complex128, on G(n, 0.3)."""
    _compare(benchmark, "gnp-0.3", n, "single")


@pytest.mark.parametrize("peer,sizes", [("qulacs", (0, 1, 2, 3, 4)), ("qsim", (2, 3, 4, 5, 6))])
def test_peer_fusion(benchmark, peer, sizes):
    """Min of 3 runs per fusion size (qulacs block size, 0 = no fusion; qsim max_fused_gate_size)
    on the 20-qubit paper-190 subgraph, gate by gate; the fastest is :data:`sim_peers.DEFAULT_FUSION`."""
    if not sim_peers.availability(peer):
        pytest.skip(sim_peers.availability(peer).reason)
    _warm_everything()
    _, m, g, b = _workload("paper-190-full-trips", 20)
    table = {}
    for f in sizes:
        run = sim_peers.build(peer, m, g, b, fusion=f)
        ts = []
        for r in range(3):
            t = time.perf_counter()
            run.sample(SHOTS, r)
            ts.append(time.perf_counter() - t)
        table[f] = {"seconds": min(ts), "build_seconds": run.build_seconds, **run.settings}
    benchmark.pedantic(_ours, args=(m, g, b, SHOTS, 0), rounds=1, iterations=1)
    best = min(table, key=lambda f: table[f]["seconds"])
    benchmark.extra_info.update(peer=peer, table=table, fastest=best, default=sim_peers.DEFAULT_FUSION[peer], load_average=_loadavg())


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
