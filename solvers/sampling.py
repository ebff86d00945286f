r"""What every sampling subgraph solver does after it has drawn its samples.

A sampling solver (``random``, ``qaoa-p1``, ``qaoa-p5``, ``sa``; ``qaoa-iqm``
can use the same :func:`finish`) draws ``shots`` node sets, then

1. prunes each to an independent set by the paper's procedure
   (:func:`rsbench.solvers.prune_batch.prune_masks`);
2. optionally completes each pruned set to a maximal one
   (``complete="greedy"``, :func:`rsbench.solvers.prune_batch.complete_masks`,
   ties by a permutation drawn from the solver's generator *after* the
   samples, so ``complete="none"`` consumes exactly what it did before);
3. keeps the heaviest.

:func:`finish` does these on the distinct samples with their counts and
returns an :class:`Outcome` that also carries the whole distribution of the
final weights, from which the statistics of the comparison table come:

- ``best_weight``: the heaviest final set;
- ``mean_weight``: the mean final weight of one shot;
- ``best_of_m``: the expected best of ``m`` shots drawn from the solver's
  own ``shots`` (with replacement). With the final weights ``v_1 < ... <
  v_r`` and their empirical distribution function ``F``,

  .. math:: E\left[\max_{s \le m} W_s\right] = \sum_j v_j \left(F(v_j)^m - F(v_{j-1})^m\right);

- ``fraction_independent``: the share of raw samples that needed no pruning.

Options of the sampling solvers are frozen dataclasses;
:func:`build_options` applies keyword overrides to them and refuses unknown
keys with the list of valid ones.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass

import numpy as np

from ..formulations.qubo import masks_to_nodes
from ..formulations.subgraph import Subgraph, SubgraphSolution
from .prune_batch import complete_masks, mask_weights, prune_masks

__all__ = [
    "DEFAULT_SHOTS",
    "COMPLETIONS",
    "TIES",
    "Outcome",
    "finish",
    "expected_best_of",
    "build_options",
    "check_whole",
    "check_solver_call",
    "SamplingSolver",
]

#: samples per subgraph of every sampling solver (the paper's 10,000)
DEFAULT_SHOTS = 10_000
#: what happens to a pruned sample: ``"none"`` (the paper) or ``"greedy"`` (extend to a maximal set)
COMPLETIONS = ("none", "greedy")
#: which of several equally heavy final sets is returned: the one drawn first, or the smallest mask
TIES = ("first-drawn", "smallest-mask")


#: most samples (shots, reads) a sampling solver takes per subgraph: 10^8 masks of 26 nodes are 2.6 GB
MAX_SHOTS = 10**8


def check_whole(name: str, value, lo: int = 1, hi: int | None = None) -> int:
    """``value`` as an int when it is a whole number in ``[lo, hi]``; else ValueError naming ``name``."""
    from ..instances.args import MAX_WHOLE, whole

    return whole(value, name, lo, MAX_WHOLE if hi is None else hi)


def check_solver_call(sub, rng) -> None:
    """The arguments of a subgraph solver call: a Subgraph and a numpy Generator."""
    if not isinstance(sub, Subgraph):
        raise TypeError(f"sub: expected a Subgraph, got {type(sub).__name__}")
    if not isinstance(rng, np.random.Generator):
        raise TypeError(f"rng: expected a numpy Generator, got {type(rng).__name__}")


def build_options(cls, options, overrides: dict, where: str):
    """``options`` (an instance of the dataclass ``cls``, or None for its defaults) with ``overrides`` applied.

    >>> @dataclasses.dataclass(frozen=True)
    ... class O:
    ...     shots: int = 10
    >>> build_options(O, None, {"shots": 5}, "x").shots
    5
    >>> build_options(O, None, {"shot": 5}, "x")
    Traceback (most recent call last):
    ...
    ValueError: x: unknown options ['shot']; valid: shots
    """
    if options is None:
        options = cls()
    elif not isinstance(options, cls):
        raise TypeError(f"{where}: options: expected a {cls.__name__}, got {type(options).__name__}")
    valid = [f.name for f in dataclasses.fields(cls)]
    unknown = sorted(set(overrides) - set(valid))
    if unknown:
        raise ValueError(f"{where}: unknown options {unknown}; valid: {', '.join(valid)}")
    return dataclasses.replace(options, **overrides) if overrides else options


def expected_best_of(values, counts, m: int) -> float:
    """Expected maximum of ``m`` draws (with replacement) from ``values`` weighted by ``counts``.

    >>> expected_best_of([1, 2], [1, 1], 2)   # max of two fair draws: 2 unless both are 1
    1.75
    """
    m = check_whole("m", m)
    v = np.asarray(values, dtype=np.float64)
    c = np.asarray(counts, dtype=np.float64)
    if v.shape != c.shape or not v.size or c.min() < 0 or c.sum() <= 0:
        raise ValueError("values, counts: expected equal non-empty arrays with positive total count")
    order = np.argsort(v, kind="stable")
    F = np.cumsum(c[order]) / c.sum()
    F[-1] = 1.0
    prev = np.concatenate([[0.0], F[:-1]])
    e = float(np.sum(v[order] * (F**m - prev**m)))
    return min(max(e, float(v.min())), float(v.max()))  # a convex combination: clip the rounding


@dataclass(frozen=True, eq=False)
class Outcome:
    """The samples of one solve after pruning (and completion), per distinct raw sample.

    ``masks`` are the distinct raw selection masks, ``counts`` how often each
    was drawn, ``final`` the mask each became, ``weights`` its weight,
    ``independent`` whether it needed no pruning; ``best`` indexes the
    returned set.
    """

    k: int
    masks: np.ndarray
    counts: np.ndarray
    final: np.ndarray
    weights: np.ndarray
    independent: np.ndarray
    best: int
    complete: str

    @property
    def nodes(self) -> np.ndarray:
        return masks_to_nodes(int(self.final[self.best]), self.k)

    @property
    def shots(self) -> int:
        return int(self.counts.sum())

    @property
    def best_weight(self) -> int:
        return int(self.weights[self.best])

    def share_at_least(self, weight: float) -> float:
        """Share of shots whose final set weighs at least ``weight`` (e.g. the optimum)."""
        return float(self.counts[self.weights >= weight].sum() / self.shots)

    def best_of(self, m: int) -> float:
        """Expected best final weight of ``m`` shots (module docstring)."""
        return expected_best_of(self.weights, self.counts, m)

    def info(self) -> dict:
        return {
            "best_weight": self.best_weight,
            "mean_weight": float(self.weights @ self.counts / self.shots),
            "fraction_independent": float(self.counts[self.independent].sum() / self.shots),
            "distinct_samples": int(len(self.masks)),
            "complete": self.complete,
        }


def finish(
    sub: Subgraph,
    masks,
    *,
    complete: str = "none",
    rng: np.random.Generator | None = None,
    ties: str = "smallest-mask",
) -> Outcome:
    """Prune (and complete) sampled selection masks, in draw order, and pick the heaviest.

    Parameters
    ----------
    sub : Subgraph
        At most 63 nodes.
    masks : int array
        Selection masks (bit ``i`` set: node ``i`` selected) in the order
        drawn; basis states become masks by
        :func:`rsbench.formulations.qubo.selection_masks`.
    complete : {"none", "greedy"}
    rng : numpy Generator
        Needed for ``complete="greedy"`` (the tie permutation).
    ties : {"smallest-mask", "first-drawn"}
        Among equally heavy final sets, the smallest final mask, or the one
        whose raw sample was drawn first.
    """
    if complete not in COMPLETIONS:
        raise ValueError(f"complete: expected one of {', '.join(COMPLETIONS)}, got {complete!r}")
    if ties not in TIES:
        raise ValueError(f"ties: expected one of {', '.join(TIES)}, got {ties!r}")
    raw = np.ascontiguousarray(masks, dtype=np.int64).reshape(-1)
    if not raw.size:
        raise ValueError("masks: expected at least one sample")
    uniq, first, counts = np.unique(raw, return_index=True, return_counts=True)
    final, indep = prune_masks(sub, uniq)
    if complete == "greedy":
        if not isinstance(rng, np.random.Generator):
            raise TypeError("rng: complete='greedy' needs a numpy Generator for its ties")
        final = complete_masks(sub, final, rng.permutation(sub.k))
    w = mask_weights(sub, final)
    top = np.flatnonzero(w == w.max())
    best = int(top[np.argmin(first[top])] if ties == "first-drawn" else top[np.argmin(final[top])])
    return Outcome(sub.k, uniq, counts, final, w, indep, best, complete)


class SamplingSolver:
    """Base of the sampling subgraph solvers: ``solver(sub, rng) -> SubgraphSolution``.

    A subclass sets ``name`` and ``ties`` and implements :meth:`sample`,
    returning the selection masks in draw order and its own info; ``options``
    must have a ``complete`` field. :meth:`run` also returns the
    :class:`Outcome` (the comparison table reads it).
    """

    name = "sampler"
    ties = "smallest-mask"

    def __init__(self, options):
        self.options = options

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.options!r})"

    def sample(self, sub: Subgraph, rng: np.random.Generator) -> tuple[np.ndarray, dict]:
        raise NotImplementedError

    def run(self, sub: Subgraph, rng: np.random.Generator) -> tuple[SubgraphSolution, Outcome | None]:
        check_solver_call(sub, rng)
        t0 = time.perf_counter()
        base = {"solver": self.name, "k": sub.k, "complete": self.options.complete}
        if sub.k == 0:
            return SubgraphSolution(np.zeros(0, dtype=np.int64), {**base, "seconds": 0.0}), None
        if sub.k > 63:
            raise ValueError(f"subgraph: {sub.k} nodes; sampling solvers take at most 63")
        masks, info = self.sample(sub, rng)
        t1 = time.perf_counter()
        out = finish(sub, masks, complete=self.options.complete, rng=rng, ties=self.ties)
        t2 = time.perf_counter()
        info = {**base, **info, **out.info(), "shots": out.shots, "seconds_sample": t1 - t0,
                "seconds_prune": t2 - t1, "seconds": t2 - t0}
        return SubgraphSolution(out.nodes.astype(np.int64), info), out

    def __call__(self, sub: Subgraph, rng: np.random.Generator) -> SubgraphSolution:
        return self.run(sub, rng)[0]
