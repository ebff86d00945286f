r"""What a complete plan minimises: empty km, trains, or a weighted cost.

For a plan with :math:`T` trains (cycles) and :math:`E` empty km:

- ``empty-km`` (the default, the paper's): minimise :math:`E`, ties broken by
  fewer trains;
- ``trains`` (minimum fleet): minimise :math:`T`, ties broken by fewer empty km;
- ``cost``: minimise :math:`c_T\,T + c_E\,E` (``train_cost``, ``km_cost``:
  finite, :math:`\ge 0`, not both 0); with whole-number weights ties are
  broken by fewer trains, with fractional weights they are not broken.

Over a pool with :math:`N` trips every exact cover has
:math:`1 \le T \le N` (each cycle has a trip) and :math:`E \le E_N`, the sum
of the :math:`N` largest cycle empty km. So one linear cost per cycle orders
covers lexicographically (:meth:`Objective.costs`):

.. math::

   \text{empty-km:}\; c_j = (N+1)\,e_j + 1, \qquad
   \text{trains:}\; c_j = (E_N+1) + e_j, \qquad
   \text{cost:}\; c_j = (N+1)(c_T + c_E\,e_j) + 1,

and the combined value :math:`C = s\,v + t` (scale :math:`s`, the
objective's value :math:`v`, the tie-break total :math:`0 \le t \le
t_{\max}`) gives :math:`v = \lfloor C / s \rfloor`; a proven bound
:math:`B \le C^*` gives :math:`v^* \ge \lceil (B - t_{\max}) / s \rceil`.
Every :math:`C` must be a whole number that float64 holds exactly (below
:math:`2^{53}`); :meth:`Objective.costs` refuses weights that would pass it.

The packing rounds of the outer loop (:meth:`Objective.packing_weights`)
keep the paper's weight :math:`w_j = 2\,\mathrm{full}_j - e_j` for
``empty-km``; for the other objectives they serve the most trips first, then
the least cost: :math:`w_j = R\,n_j - c_j` with :math:`n_j` the cycle's
scheduled trips and :math:`R = C_N + 1` (:math:`C_N` the sum of the
:math:`N` largest :math:`c_j`), so one more trip outweighs any cost.

Examples
--------
>>> Objective("trains").value(trains=12, empty_km=3400)
12
>>> Objective("cost", train_cost=1000, km_cost=2).value(trains=12, empty_km=3400)
18800
>>> Objective("cost", train_cost=0, km_cost=0)
Traceback (most recent call last):
...
ValueError: train_cost, km_cost: expected weights not both 0 for objective 'cost'
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

import numpy as np

from ..instances.args import one_of

__all__ = ["OBJECTIVES", "EXACT_LIMIT", "Objective", "ObjectiveCosts", "CombinedForm"]

OBJECTIVES = ("empty-km", "trains", "cost")

#: float64 holds every whole number below this exactly
EXACT_LIMIT = 2**53


def _weight(v, name: str) -> float:
    if isinstance(v, bool) or not isinstance(v, numbers.Real) or not math.isfinite(v) or v < 0:
        raise ValueError(f"{name}: expected a finite number >= 0, got {v!r}")
    return float(v)


def _top_sum(values: np.ndarray, n: int) -> float:
    """Sum of the ``n`` largest of ``values`` (a bound on any exact cover's total: it has <= n cycles)."""
    if len(values) == 0 or n == 0:
        return 0.0
    return float(np.sort(values)[-n:].sum()) if n < len(values) else float(values.sum())


def _check_exact(total: float, what: str) -> None:
    if not total < EXACT_LIMIT:
        raise ValueError(
            f"{what}: combined costs reach {total:.3g}, above 2**53 where float64 no longer holds every "
            f"whole number; expected smaller train_cost / km_cost (or a smaller pool)"
        )


@dataclass(frozen=True)
class ObjectiveCosts:
    """Per-cycle costs of one objective over one pool, and how to read a combined value back.

    ``cost[j]`` is cycle ``j``'s coefficient (float64, whole numbers when
    ``exact``); a cover's combined value is ``C = scale * value + tie`` with
    ``0 <= tie <= tie_max`` (``tie_max = 0``: no tie-break).
    """

    cost: np.ndarray
    scale: float
    tie_max: float
    tie: str | None
    exact: bool

    def value_bound(self, combined_bound: float | None) -> float | None:
        """A proven lower bound on the objective's value from one on ``C`` (None stays None)."""
        return _value_bound(combined_bound, self.scale, self.tie_max, self.exact)


def _value_bound(combined_bound, scale: float, tie_max: float, exact: bool) -> float | None:
    """``ceil((B - t_max) / s)`` for a whole-number ``C`` (module docstring), ``B`` itself otherwise."""
    if combined_bound is None or not math.isfinite(combined_bound):
        return None
    if not exact:
        return max(0.0, float(combined_bound))
    b = math.ceil(combined_bound - 1e-6)  # C is whole: a bound within tolerance rounds up
    num = b - int(tie_max)
    return float(max(0, -((-num) // int(scale))))


@dataclass(frozen=True)
class CombinedForm:
    r"""The combined value as a linear form of a plan's totals: :math:`C = k\,E + b\,T`.

    ``km`` (:math:`k`) and ``train`` (:math:`b`) are whole numbers when
    ``exact``; ``C = scale * value + tie`` with ``0 <= tie <= tie_max``, as
    in :class:`ObjectiveCosts` (whose per-cycle cost is ``km * e_j +
    train``). Column generation, which never holds a pool, prices with it.
    """

    km: float
    train: float
    scale: float
    tie_max: float
    tie: str | None
    exact: bool

    def combined(self, empty_km: float, trains: float) -> float:
        """``C`` of a plan with ``trains`` cycles and ``empty_km`` empty km."""
        return self.km * empty_km + self.train * trains

    def value_bound(self, combined_bound: float | None) -> float | None:
        """A proven lower bound on the objective's value from one on ``C`` (None stays None)."""
        return _value_bound(combined_bound, self.scale, self.tie_max, self.exact)


@dataclass(frozen=True)
class Objective:
    """What a complete plan minimises (module docstring).

    Attributes
    ----------
    name : {"empty-km", "trains", "cost"}
    train_cost, km_cost : float or None
        The weights of ``cost`` (both required there, refused otherwise).
    """

    name: str = "empty-km"
    train_cost: float | None = None
    km_cost: float | None = None

    def __post_init__(self):
        one_of(self.name, "objective", OBJECTIVES)
        if self.name != "cost":
            for f in ("train_cost", "km_cost"):
                if getattr(self, f) is not None:
                    raise ValueError(f"{f}: only for objective 'cost', got {getattr(self, f)!r} "
                                     f"with objective {self.name!r}")
            return
        for f in ("train_cost", "km_cost"):
            if getattr(self, f) is None:
                raise ValueError(f"{f}: objective 'cost' needs train_cost and km_cost")
            object.__setattr__(self, f, _weight(getattr(self, f), f))
        if self.train_cost == 0 and self.km_cost == 0:
            raise ValueError("train_cost, km_cost: expected weights not both 0 for objective 'cost'")

    @property
    def integral(self) -> bool:
        """Whether every value is a whole number (always, except ``cost`` with fractional weights)."""
        return self.name != "cost" or (self.train_cost.is_integer() and self.km_cost.is_integer())

    @property
    def tie_break(self) -> str | None:
        """What breaks ties: ``"trains"``, ``"empty-km"`` or None (fractional cost weights)."""
        if self.name == "trains":
            return "empty-km"
        return "trains" if self.integral else None

    def value(self, trains: int, empty_km: float):
        """The objective's value of a plan with ``trains`` cycles and ``empty_km`` empty km."""
        if self.name == "empty-km":
            return empty_km
        if self.name == "trains":
            return trains
        v = self.train_cost * trains + self.km_cost * empty_km
        return int(v) if self.integral and float(v).is_integer() else v

    def to_dict(self) -> dict:
        """``{"objective", "train_cost", "km_cost", "tie_break"}`` for records."""
        return {"objective": self.name, "train_cost": self.train_cost, "km_cost": self.km_cost,
                "tie_break": self.tie_break}

    @classmethod
    def from_dict(cls, d: dict | None) -> "Objective":
        """The objective :meth:`to_dict` wrote (None: the default, empty km)."""
        if d is None:
            return cls()
        return cls(d.get("objective", "empty-km"), d.get("train_cost"), d.get("km_cost"))

    def form(self, n_trips: int, empty_cap: float) -> CombinedForm:
        """The combined value's linear form for ``n_trips`` trips when no plan has more than ``empty_cap`` empty km.

        ``empty_cap`` (a whole number) matters for ``trains`` only, whose
        tie-break scale is ``empty_cap + 1``. Raises ValueError when a
        plan's combined value could pass 2**53.
        """
        n, cap = int(n_trips), int(empty_cap)
        if self.name == "empty-km":
            out = CombinedForm(float(n + 1), 1.0, float(n + 1), float(n), "trains", True)
        elif self.name == "trains":
            out = CombinedForm(1.0, float(cap + 1), float(cap + 1), float(cap), "empty-km", True)
        elif self.integral:
            tc, kc = int(self.train_cost), int(self.km_cost)
            _check_exact((n + 1) * (tc * n + kc * cap) + n, "objective 'cost'")
            out = CombinedForm(float((n + 1) * kc), float((n + 1) * tc + 1), float(n + 1), float(n), "trains", True)
        else:
            return CombinedForm(self.km_cost, self.train_cost, 1.0, 0.0, None, False)
        _check_exact(out.combined(cap, n), f"objective {self.name!r}")
        return out

    def costs(self, empty_km: np.ndarray, n_trips: int) -> ObjectiveCosts:
        """The per-cycle costs of the partitioning model (module docstring) for cycles with ``empty_km``.

        ``cost[j] = km * e_j + train`` of :meth:`form` with the cap
        :math:`E_N`. Raises ValueError when a cover's combined value could
        pass 2**53.
        """
        e = np.asarray(empty_km, dtype=np.int64)
        n = int(n_trips)
        f = self.form(n, _top_sum(e, n) if self.name != "empty-km" else 0)
        if f.exact:
            cost = (int(f.km) * e + int(f.train)).astype(np.float64)  # whole numbers, computed in int64
        else:
            cost = f.train + f.km * e.astype(np.float64)
        out = ObjectiveCosts(cost, f.scale, f.tie_max, f.tie, f.exact)
        if f.exact:
            _check_exact(_top_sum(out.cost, n), f"objective {self.name!r}")
        return out

    def packing_weights(self, pool) -> np.ndarray:
        """The packing (MWIS) weight per cycle of an outer-loop round (module docstring)."""
        if self.name == "empty-km":
            return pool.weight.astype(np.float64)
        c = self.costs(pool.empty_km, pool.n_trips)
        r = math.floor(_top_sum(c.cost, pool.n_trips)) + 1
        if c.exact:
            _check_exact(float(r) * pool.n_trips, f"objective {self.name!r} (packing)")
        return r * pool.n_full.astype(np.float64) - c.cost
