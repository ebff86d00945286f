"""Simulated annealing on the subgraph's QUBO: the classical peer of the QAOA samplers (``sa``).

The Hamiltonian is the one QAOA samples, :func:`rsbench.formulations.qubo.ising`
(the paper's H with ``lambda = 4 max |w|`` unless ``lam`` is given), handed to
``dwave-samplers``' :class:`~dwave.samplers.SimulatedAnnealingSampler` as a
SPIN binary quadratic model with the same offset, so a read's energy is
exactly ``H`` of its basis state. Spins are the Pauli-Z eigenvalues: ``z_i =
+1`` is bit 0 of the basis state, i.e. node ``i`` selected
(:mod:`rsbench.formulations.qubo`); the tests check the energies against
:func:`~rsbench.formulations.qubo.diagonal`.

Each subgraph gets ``num_reads`` independent anneals (10,000, QAOA's shots),
each of ``num_sweeps`` Metropolis sweeps over a geometric inverse-temperature
schedule (the library's default range, from the model's biases). The reads
are then pruned, optionally completed and the heaviest kept, exactly as for
QAOA and ``random`` (:mod:`rsbench.solvers.sampling`). The sampler's seed is
drawn from the solver's generator, so the same seed gives the same answer.

``dwave-samplers`` is optional (``pip install 'rsbench[anneal]'``); without
it the registry reports ``sa`` unavailable with that command.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..formulations.qubo import Ising, ising, selection_masks
from ..formulations.subgraph import Subgraph
from .registry import Availability
from .sampling import COMPLETIONS, DEFAULT_SHOTS, MAX_SHOTS, SamplingSolver, build_options, check_whole

__all__ = ["SaOptions", "SaSolver", "make_sa", "sa_availability", "INSTALL_HINT", "to_bqm"]

INSTALL_HINT = "pip install 'rsbench[anneal]'  (or: pip install dwave-samplers)"


def sa_availability() -> Availability:
    """Whether ``dwave-samplers`` can be imported; if not, the pip command that fixes it."""
    try:
        import dwave.samplers  # noqa: F401
    except ImportError as exc:
        return Availability(False, f"dwave-samplers is not installed ({exc}); {INSTALL_HINT}")
    return Availability(True)


@dataclass(frozen=True)
class SaOptions:
    """Options of the ``sa`` solver.

    Parameters
    ----------
    num_reads : int
        Anneals per subgraph (QAOA's default shots, 10,000).
    num_sweeps : int
        Metropolis sweeps per anneal (README "Simulated annealing": chosen
        by a sweep-count scan on paper-190 subgraphs).
    beta_range : (float, float), optional
        Inverse temperatures at the start and end; default the library's,
        from the biases.
    lam : float, optional
        Edge penalty; default ``4 max |w|`` as for QAOA.
    complete : {"none", "greedy"}
        Greedy completion of each pruned read (:mod:`rsbench.solvers.sampling`).
    """

    num_reads: int = DEFAULT_SHOTS
    num_sweeps: int = 30
    beta_range: tuple[float, float] | None = None
    lam: float | None = None
    complete: str = "none"

    def __post_init__(self):
        check_whole("sa: num_reads", self.num_reads, hi=MAX_SHOTS)
        check_whole("sa: num_sweeps", self.num_sweeps)
        if self.beta_range is not None:
            b = tuple(float(x) for x in self.beta_range)
            if len(b) != 2 or not 0 < b[0] <= b[1] or not np.isfinite(b).all():
                raise ValueError(f"sa: beta_range: expected (beta_start, beta_end) with 0 < start <= end, got {self.beta_range!r}")
            object.__setattr__(self, "beta_range", b)
        if self.lam is not None and not (np.isfinite(self.lam) and self.lam > 0):
            raise ValueError(f"sa: lam: expected a positive number, got {self.lam!r}")
        if self.complete not in COMPLETIONS:
            raise ValueError(f"sa: complete: expected one of {', '.join(COMPLETIONS)}, got {self.complete!r}")


def to_bqm(model: Ising):
    """An :class:`~rsbench.formulations.qubo.Ising` as a dimod SPIN model over ``0 .. n-1``, offset included."""
    import dimod

    m = model
    e = m.edges
    return dimod.BinaryQuadraticModel.from_numpy_vectors(
        m.h, (e[:, 0], e[:, 1], m.couplings), m.offset, dimod.SPIN, variable_order=list(range(m.n))
    )


class SaSolver(SamplingSolver):
    """Simulated annealing reads of the subgraph's QUBO, pruned, the heaviest kept."""

    name = "sa"
    ties = "smallest-mask"

    def sample(self, sub: Subgraph, rng: np.random.Generator) -> tuple[np.ndarray, dict]:
        from dwave.samplers import SimulatedAnnealingSampler

        o = self.options
        model = ising(sub, o.lam)
        bqm = to_bqm(model)
        seed = int(rng.integers(0, 2**31 - 1))
        ss = SimulatedAnnealingSampler().sample(
            bqm, num_reads=int(o.num_reads), num_sweeps=int(o.num_sweeps), beta_range=o.beta_range, seed=seed
        )
        col = [ss.variables.index(i) for i in range(sub.k)]
        spins = np.repeat(ss.record.sample[:, col], ss.record.num_occurrences, axis=0)
        # z = +1 is bit 0 of the basis state (selected)
        states = ((spins < 0).astype(np.int64) << np.arange(sub.k, dtype=np.int64)).sum(axis=1)
        info = {
            "num_sweeps": int(o.num_sweeps),
            "lam": float(model.lam),
            "sa_seed": seed,
            "beta_start": float(ss.info["beta_range"][0]),
            "beta_end": float(ss.info["beta_range"][1]),
            "best_energy": float(ss.record.energy.min()),
        }
        return selection_masks(states, sub.k), info


def make_sa(options: SaOptions | None = None, **overrides) -> SaSolver:
    """Factory of the ``sa`` solver; ``options`` (:class:`SaOptions`) with keyword overrides.

    >>> g = Subgraph(np.array([3, 4, 3]), np.array([[0, 1], [1, 2]]))
    >>> make_sa(num_reads=20, num_sweeps=20)(g, np.random.default_rng(0)).nodes.tolist()
    [0, 2]
    """
    return SaSolver(build_options(SaOptions, options, overrides, "sa"))
