"""Divide-and-conquer MWIS, the paper's Algorithm 1.

.. code-block:: text

    I <- {} ;  G' <- G
    while G' is not empty:
        G'' <- SelectSubgraph(G', k)        # k nodes of the current graph
        I'  <- SolveSubgraph(G'')           # an independent set of G''
        I   <- I  u  I'
        G'  <- G' \\ (I' u N_G'(I'))         # global update

SelectSubgraph strategies (:data:`SELECTORS`), all over the *current* graph,
ties broken by a seeded permutation (:func:`rsbench.solvers.greedy.tie_rank`):

- ``full-trips`` (the paper's default): the k cycles with the most full
  (scheduled) trips;
- ``random``: k nodes uniformly at random;
- ``top-weight``: the k heaviest nodes;
- ``weight-degree``: the k nodes with the largest :math:`w / (\\deg_{G'} + 1)`.
  With ``k = 1`` and an exact solver this is exactly the greedy Algorithm 2
  (on positive weights; same seed, same tie rank).

SolveSubgraph is any subgraph solver of the registry (by name) or a callable
``solver(sub, rng) -> SubgraphSolution``.

Termination: when I' is empty (every node of G'' has w <= 0 for the exact
solvers, or a sampler found nothing) the global update would not shrink G';
then the nodes of G'' are dropped from G' instead (they are recorded in the
log as ``dropped``), so the loop always ends.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ..formulations.conflict import ConflictGraph
from ..formulations.pool import CyclePool
from ..formulations.subgraph import SubgraphSolution
from ..instances.args import one_of, whole
from . import registry
from .greedy import tie_rank
from .options import make_options
from .pipeline import LoopOptions, outer_loop, pipeline_result, run_clock

__all__ = ["SELECTORS", "PRACTICAL_K", "MAX_SUBGRAPH_NODES", "DncOptions", "select_subgraph", "make_subgraph_solver", "dnc_mwis", "run_dnc"]

SELECTORS = ("full-trips", "random", "top-weight", "weight-degree")

#: subgraph sizes above which a registered subgraph solver is no longer practical (``rsbench solve``
#: warns above them). Measured on random paper-190 subgraphs (one solve, 2 shared cores): exact-clique
#: 0.7 s at 150 nodes, 29 s at 200; exact-ilp 1.1 s at 200, 19 s at 400; random (10,000 samples) 1 s
#: at 100, 68 s at 1000; the QAOA simulators refuse more than 26 qubits and the fake IQM backends 10
PRACTICAL_K = {"exact-clique": 150, "exact-ilp": 200, "random": 100, "qaoa-p1": 26, "qaoa-p5": 26, "qaoa-iqm": 10}
#: largest subgraph that is built at all: its adjacency matrix is dense (k^2 bytes); each round
#: caps k at its pool size first, so a k beyond the pool means "the whole pool"
MAX_SUBGRAPH_NODES = 8192


def _check(k, select) -> int:
    one_of(select, "select", SELECTORS, error=registry.UnknownNameError)
    return whole(k, "k", 1, hint="subgraph size")


@dataclass(frozen=True)
class DncOptions(LoopOptions):
    """Options of the ``dnc`` method (and the outer loop's, :class:`LoopOptions`).

    Attributes
    ----------
    k : int
        Subgraph size.
    select : str
        SelectSubgraph strategy, one of :data:`SELECTORS`.
    subgraph_solver : str
        A name of :data:`rsbench.solvers.registry.SUBGRAPH_SOLVERS`.
    solver_options : dict or None
        Options of the subgraph solver's factory (built once per run).
    """

    k: int = field(default=20, metadata={"min": 1})
    select: str = field(default="full-trips", metadata={"choices": SELECTORS})
    subgraph_solver: str = field(default="exact-clique", metadata={"registry": "subgraph_solvers"})
    solver_options: dict | None = None

    def __post_init__(self):
        super().__post_init__()
        _check(self.k, self.select)
        registry.get_subgraph_solver(self.subgraph_solver)
        if self.solver_options is not None and not isinstance(self.solver_options, dict):
            raise ValueError(f"solver_options: expected a table of options, got {self.solver_options!r}")


def select_subgraph(graph: ConflictGraph, k: int, strategy: str, rank: np.ndarray, rng) -> np.ndarray:
    """The global indices of ``min(k, |G'|)`` active nodes chosen by ``strategy``."""
    nodes = graph.active_nodes()
    k = min(int(k), len(nodes))
    if strategy == "full-trips":
        return nodes[np.lexsort((rank[nodes], -graph.n_full[nodes]))[:k]]
    if strategy == "top-weight":
        return nodes[np.lexsort((rank[nodes], -graph.weight[nodes]))[:k]]
    if strategy == "random":
        return np.sort(rng.choice(nodes, size=k, replace=False))
    if strategy == "weight-degree":
        return graph.top_ratio(k, rank)
    raise registry.UnknownNameError(f"unknown selection strategy {strategy!r}; valid: {', '.join(SELECTORS)}")


def make_subgraph_solver(name: str, **options) -> Callable:
    """Build a registered subgraph solver by name (availability checked)."""
    spec = registry.get_subgraph_solver(name)
    avail = spec.availability()
    if not avail:
        raise registry.UnavailableError(f"subgraph solver {name!r} is unavailable: {avail.reason}")
    return spec.load()(**options)


#: Largest list or dict of solver info kept per subgraph (``physical_qubits`` of a 54-qubit device fits).
INFO_MAX_ITEMS = 64


def _json_ready(v, depth: int = 0) -> bool:
    """Whether a solver info value goes into the round log as it is: ``None``, a bool, int, finite
    or not float, a str, or a list / str-keyed dict of at most :data:`INFO_MAX_ITEMS` such values
    (nested at most twice: ``attempts`` is a list of small dicts). Arrays and objects are left out."""
    if v is None or isinstance(v, (bool, int, float, str)):
        return True
    if depth >= 2 or not isinstance(v, (list, tuple, dict)) or len(v) > INFO_MAX_ITEMS:
        return False
    if isinstance(v, dict):
        return all(isinstance(k, str) and _json_ready(x, depth + 1) for k, x in v.items())
    return all(_json_ready(x, depth + 1) for x in v)


def dnc_mwis(
    graph,
    *,
    k: int = DncOptions.k,
    select: str = DncOptions.select,
    solver: str | Callable = DncOptions.subgraph_solver,
    seed: int = 0,
    solver_options: dict | None = None,
    stop: Callable[[], bool] | None = None,
) -> tuple[np.ndarray, dict]:
    """Algorithm 1 on ``graph`` (a ConflictGraph, consumed, or a CyclePool).

    ``stop`` (a stopping criterion, see :mod:`rsbench.solvers.stop`) is asked
    before every subgraph; once it fires, the rest of the graph is finished
    by greedy MWIS (Algorithm 2) and ``info["greedy_after_limit"]`` counts
    the nodes it picked.

    Returns
    -------
    picks : ndarray
        Global node indices of I, in the order added (independent).
    info : dict
        ``subgraphs``: one entry per iteration with ``size``, ``edges``,
        ``chosen``, ``weight``, ``removed``, ``dropped``, ``seconds`` and the
        solver's own info (``fraction_independent``, ...); and totals.
    """
    k = _check(k, select)
    if isinstance(graph, CyclePool):
        graph = ConflictGraph(graph)
    if not isinstance(graph, ConflictGraph):
        raise TypeError(f"dnc_mwis: expected a ConflictGraph or CyclePool, got {type(graph).__name__}")
    k = min(k, graph.n_active)  # k beyond the pool: the whole pool is one subgraph
    if k > MAX_SUBGRAPH_NODES:
        raise ValueError(f"k: a subgraph of {k:,} nodes (k capped at the pool size) is too large to build; "
                         f"expected k <= {MAX_SUBGRAPH_NODES} (its adjacency matrix is dense)")
    name = solver if isinstance(solver, str) else getattr(solver, "__name__", "callable")
    solve = make_subgraph_solver(solver, **(solver_options or {})) if isinstance(solver, str) else solver
    rank = tie_rank(graph.n_nodes, seed)
    ss = np.random.SeedSequence(int(seed))
    select_rng = np.random.default_rng(ss.spawn(1)[0])
    solver_ss = ss.spawn(1)[0]
    picks: list[int] = []
    log: list[dict] = []
    it = 0
    after_limit = None
    while graph.n_active:
        if stop is not None and stop():
            from .greedy import greedy_mwis

            rest, _ = greedy_mwis(graph, rank=rank)
            picks.extend(rest.tolist())
            after_limit = int(len(rest))
            break
        t0 = time.perf_counter()
        nodes = select_subgraph(graph, k, select, rank, select_rng)
        sub = graph.subgraph(nodes)
        t1 = time.perf_counter()
        sol = solve(sub, np.random.default_rng(solver_ss.spawn(1)[0]))
        t2 = time.perf_counter()
        if not isinstance(sol, SubgraphSolution):
            raise TypeError(f"subgraph solver {name!r}: expected a SubgraphSolution, got {type(sol).__name__}")
        local = np.unique(np.asarray(sol.nodes, dtype=np.int64))
        if local.size and (local[0] < 0 or local[-1] >= sub.k):
            raise RuntimeError(f"subgraph solver {name!r}: node index out of range 0..{sub.k - 1}")
        mask = np.zeros(sub.k, dtype=bool)
        mask[local] = True
        if not sub.is_independent(mask):
            raise RuntimeError(f"subgraph solver {name!r} returned a set that is not independent")
        chosen = sub.nodes[local]
        if chosen.size:
            removed = graph.remove_with_neighbours(chosen)
            dropped = 0
        else:
            removed = graph.remove(nodes)
            dropped = len(nodes)
        picks.extend(chosen.tolist())
        entry = {
            "iteration": it,
            "size": int(sub.k),
            "edges": int(len(sub.edges)),
            "chosen": int(len(chosen)),
            "weight": int(sub.weights[local].sum()),
            "removed": int(len(removed)),
            "dropped": dropped,
            "remaining": int(graph.n_active),
            "select_seconds": t1 - t0,
            "solve_seconds": t2 - t1,
            "seconds": time.perf_counter() - t0,
        }
        entry.update({f"solver_{key}": v for key, v in sol.info.items() if _json_ready(v)})
        log.append(entry)
        it += 1
    picks_a = np.asarray(picks, dtype=np.int64)
    info = {
        "subgraphs": log,
        "iterations": it,
        "weight": int(graph.weight[picks_a].sum()) if picks else 0,
        "k": k,
        "select": select,
        "solver": name,
    }
    if after_limit is not None:
        info["greedy_after_limit"] = after_limit
    return picks_a, info


# --------------------------------------------------------------------------- the method
def run_dnc(instance, *, seed: int = 0, options: DncOptions | None = None,
            enumerate_fn: Callable | None = None, **overrides):
    """Method ``dnc``: the outer loop with divide-and-conquer MWIS (Algorithm 1) in every round.

    The subgraph solver is built once from ``subgraph_solver`` and
    ``solver_options``; round ``r`` uses seed ``seed + r``. ``overrides`` are
    fields of :class:`DncOptions`.
    """
    opts = make_options(DncOptions, options, overrides)
    solver = make_subgraph_solver(opts.subgraph_solver, **(opts.solver_options or {}))
    stop = run_clock("dnc", opts)
    t0, c0 = time.perf_counter(), time.process_time()
    qpu = _QpuLedger()

    def mwis(pool, r):
        picks, info = dnc_mwis(pool, k=opts.k, select=opts.select, solver=solver, seed=seed + r, stop=stop)
        subs = info["subgraphs"]
        qpu.add(subs)
        out = {
            "iterations": info["iterations"],
            "subgraph_solve_seconds": float(sum(s["solve_seconds"] for s in subs)),
            "subgraphs": subs,
        }
        fr = [s["solver_fraction_independent"] for s in subs if "solver_fraction_independent" in s]
        if fr:
            out["mean_fraction_independent"] = float(np.mean(fr))
        if "greedy_after_limit" in info:
            out["greedy_after_limit"] = info["greedy_after_limit"]
            out["after_limit"] = True
        return picks, out

    plan, rounds = outer_loop(instance, mwis, seed=seed, options=opts, enumerate_fn=enumerate_fn, stop=stop)
    all_opts = {"seed": seed, **opts.to_dict()}
    all_opts["solver_options"] = opts.solver_options or {}
    res = pipeline_result(instance, "dnc", plan, rounds, t0, c0, all_opts)
    res.qpu_seconds = qpu.seconds()
    res.raw.update(qpu.summary())
    return res


class _QpuLedger:
    """QPU time and jobs over a run's subgraphs.

    A subgraph solver that ran on a quantum backend reports ``qpu_seconds``
    (the backend's own execution time, or None when the backend does not say,
    as on fake backends), ``job_ids``, ``submitted_at`` and ``completed_at``.
    The run's QPU seconds are their sum, or None ("none") as soon as one
    subgraph's are unknown; classical solvers report nothing and the run's
    QPU seconds stay 0.
    """

    def __init__(self):
        self.total, self.unknown, self.quantum = 0.0, False, False
        self.job_ids: list[str] = []
        self.first: str | None = None
        self.last: str | None = None

    def add(self, subgraphs: list[dict]) -> None:
        for s in subgraphs:
            if "solver_qpu_seconds" in s:
                self.quantum = True
                v = s["solver_qpu_seconds"]
                if v is None:
                    self.unknown = True
                else:
                    self.total += float(v)
            self.job_ids += [str(j) for j in s.get("solver_job_ids") or []]
            for key, pick in (("solver_submitted_at", min), ("solver_completed_at", max)):
                v = s.get(key)
                if v is not None:
                    cur = self.first if pick is min else self.last
                    v = v if cur is None else pick(cur, v)
                    if pick is min:
                        self.first = v
                    else:
                        self.last = v

    def seconds(self) -> float | None:
        return None if self.unknown else self.total

    def summary(self) -> dict:
        if not self.quantum:
            return {}
        return {"qpu_seconds_known": not self.unknown, "job_ids": self.job_ids,
                "jobs_submitted_at": self.first, "jobs_completed_at": self.last}
