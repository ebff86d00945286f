r"""The paper's appendix on the number of cycles, evaluated and checked against enumeration.

The appendix makes three claims.

1. **Upper bound.** With a time window of :math:`T` hours and a shortest trip
   of :math:`t` hours a cycle holds at most :math:`T/t` trips, so there are at
   most :math:`n^{T/t}` cycles: :math:`190^{48/1.1} \approx 10^{99.4}`.
2. **Estimate.** With :math:`n/m` departures per station spread evenly over
   the :math:`T'` active hours (one every :math:`\Delta = T'/(n/m)` hours) and
   trips of :math:`t'` hours, a cycle is an increasing sequence of slot
   numbers :math:`1..n/m` whose consecutive members differ by at least
   :math:`d = \lceil t'/\Delta \rceil`. There are

   .. math:: N_k = \binom{n/m - (k-1)(d-1)}{k}

   such sequences of length :math:`k` (the classic count of :math:`k`-subsets
   of :math:`\{1..N\}` with gaps :math:`\ge d`), and the appendix sums
   :math:`N_k` up to :math:`k_{max} = \lfloor (n/m + d - 1)/d \rfloor`.
3. **Scaling.** Holding :math:`m, T', t'` fixed, :math:`N_k = O(n^k)` and
   :math:`k_{max} \approx T'/t' + 1`, so the count is polynomial,
   :math:`O(n^{T'/t'})`.

**Which reading gives 299,915.** For :math:`n = 190, m = 5, T' = 30, t' = 3`:
:math:`n/m = 38` exactly, :math:`\Delta = 30/38 = 0.789` h (the paper rounds
to 0.8; both give :math:`d = \lceil 3.8 \rceil = \lceil 3.75 \rceil = 4`),
:math:`k_{max} = \lfloor 41/4 \rfloor = 10`. Then
:math:`\sum_{k=1}^{10} N_k = 299{,}914` and :math:`\sum_{k=0}^{10} N_k =
299{,}915`: the paper's number includes the :math:`k = 0` term
:math:`\binom{41}{0} = 1`, the empty sequence, although its sum is written
from :math:`k = 1`. That is the off-by-one; no other reading hits it
(:math:`d = 3` gives 2,670,963, :math:`d = 5` gives 67,984).

Examples
--------
>>> est = estimate(190, 5, 30, 3)
>>> est.d, est.k_max, est.total_from_1, est.total_from_0
(4, 10, 299914, 299915)
>>> round(upper_bound(190, 48, 1.1).log10, 2)
99.44
>>> estimate(190, 0)
Traceback (most recent call last):
...
ValueError: stations: expected a whole number >= 1, got 0
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, field

import numpy as np

__all__ = [
    "PAPER",
    "Estimate",
    "UpperBound",
    "GrowthPoint",
    "GrowthFit",
    "estimate",
    "upper_bound",
    "enumerate_growth",
    "fit_growth",
    "appendix_report",
]

#: the paper's values: trips, stations, active hours T', mean trip hours t',
#: horizon hours T, shortest trip hours t, its estimate and its enumerated count
PAPER = {
    "trips": 190,
    "stations": 5,
    "active_hours": 30.0,
    "trip_hours": 3.0,
    "horizon_hours": 48.0,
    "min_trip_hours": 1.1,
    "estimate": 299_915,
    "enumerated": 98_557,
}


def _whole(v, name: str, lo: int) -> int:
    if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < lo:
        raise ValueError(f"{name}: expected a whole number >= {lo}, got {v!r}")
    return int(v)


def _positive(v, name: str) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float, np.number)) or not v > 0 or not math.isfinite(v):
        raise ValueError(f"{name}: expected a positive number of hours, got {v!r}")
    return float(v)


@dataclass(frozen=True)
class Estimate:
    """The appendix estimate for one (n, m, T', t').

    Attributes
    ----------
    per_station : float
        :math:`n/m`; the binomials use ``slots = floor(n/m)``.
    delta, d, k_max : float, int, int
    terms : tuple of int
        :math:`N_0, N_1, ..., N_{k_max}`.
    total_from_1, total_from_0 : int
        The sum from k = 1 (as printed) and from k = 0 (the paper's number).
    """

    trips: int
    stations: int
    active_hours: float
    trip_hours: float
    per_station: float
    slots: int
    delta: float
    d: int
    k_max: int
    terms: tuple[int, ...]
    total_from_1: int
    total_from_0: int


def estimate(trips: int, stations: int, active_hours: float = 30.0, trip_hours: float = 3.0) -> Estimate:
    r"""Evaluate :math:`\sum_k \binom{n/m - (k-1)(d-1)}{k}`, :math:`d = \lceil t'/\Delta \rceil`.

    ``n/m`` is rounded down to whole slots when it is not whole (the
    binomial needs an integer); ``d`` is computed from the unrounded
    :math:`\Delta = T'/(n/m)` with a 1e-9 tolerance so that an exact ratio
    is not pushed up by floating-point noise.
    """
    n = _whole(trips, "trips", 1)
    m = _whole(stations, "stations", 1)
    tp = _positive(active_hours, "active_hours")
    ts = _positive(trip_hours, "trip_hours")
    per = n / m
    slots = int(math.floor(per + 1e-9))
    delta = tp / per
    d = max(1, math.ceil(ts / delta - 1e-9))
    k_max = (slots + d - 1) // d
    terms = tuple(math.comb(slots - (k - 1) * (d - 1), k) if slots - (k - 1) * (d - 1) >= k else 0
                  for k in range(0, k_max + 1))
    return Estimate(n, m, tp, ts, per, slots, delta, d, k_max, terms, sum(terms[1:]), sum(terms))


@dataclass(frozen=True)
class UpperBound:
    r""":math:`n^{T/t}` (``log10`` and the value, ``inf`` past float range), and :math:`n^{\lfloor T/t \rfloor}`."""

    trips: int
    horizon_hours: float
    min_trip_hours: float
    exponent: float
    log10: float
    value: float
    whole_exponent: int
    log10_whole: float


def upper_bound(trips: int, horizon_hours: float = 48.0, min_trip_hours: float = 1.1) -> UpperBound:
    """The appendix's loose bound: at most ``T/t`` trips per cycle, each one of ``n``."""
    n = _whole(trips, "trips", 1)
    T = _positive(horizon_hours, "horizon_hours")
    t = _positive(min_trip_hours, "min_trip_hours")
    e = T / t
    lg = e * math.log10(n)
    value = 10.0**lg if lg < 308 else math.inf
    w = int(math.floor(e + 1e-9))
    return UpperBound(n, T, t, e, lg, value, w, w * math.log10(n))


@dataclass(frozen=True)
class GrowthPoint:
    """One enumerated size: the count (found so far, if the budget stopped it) and the seconds."""

    trips: int
    stations: int
    cycles: int
    seconds: float
    complete: bool
    estimate: int
    reason: str = ""
    seed: int = 0


@dataclass(frozen=True)
class GrowthFit:
    r"""Fits of the cycle count :math:`C(n)` over the sizes enumerated completely.

    ``exponent`` is the slope of :math:`\log C` on :math:`\log n` (the
    polynomial degree if :math:`C \propto n^a`), ``rate`` the slope of
    :math:`\ln C` on :math:`n` (if :math:`C \propto e^{bn}`); the larger R^2
    says which law describes the measured range better. ``local_exponents``
    are the log-log slopes between consecutive sizes: a polynomial settles
    to a constant, an exponential keeps rising (like :math:`bn`).
    """

    n_points: int
    exponent: float
    exponent_stderr: float
    r2_loglog: float
    rate: float
    r2_semilog: float
    local_exponents: tuple[float, ...]
    verdict: str
    appendix_exponent: float
    estimate_exponent: float | None


def enumerate_growth(
    sizes,
    stations: int = 5,
    *,
    seed: int = 0,
    n_seeds: int = 1,
    mode: int = 1,
    days: int = 2,
    max_seconds: float | None = 30.0,
    max_cycles: int | None = 5_000_000,
    active_hours: float = 30.0,
    trip_hours: float = 3.0,
) -> list[GrowthPoint]:
    """Enumerate the cycle pools of ``generate_sized(n, stations, s)`` for growing ``n``.

    ``s`` runs over ``seed .. seed + n_seeds - 1`` (several timetables per
    size even out the noise of a single draw). Stops after the first size at
    which an enumeration exceeds ``max_seconds`` or ``max_cycles`` (that
    point is kept with ``complete=False`` and the count found so far):
    larger sizes would only blow up further.
    """
    from .formulations.enumerate import EnumerationBudgetError, enumerate_cycles
    from .instances.generator import generate_sized

    m = _whole(stations, "stations", 2)
    k = _whole(n_seeds, "n_seeds", 1)
    out: list[GrowthPoint] = []
    warm = generate_sized(2 * m, m, seed=seed, days=days)  # compile any JIT kernels outside the timings
    enumerate_cycles(warm.timetable, warm.params, mode, max_seconds=max_seconds)
    for n in sorted({_whole(s, "sizes", 2) for s in sizes}):
        est = estimate(n, m, active_hours, trip_hours).total_from_0
        stop = False
        for s in range(seed, seed + k):
            inst = generate_sized(n, m, seed=s, days=days)
            t0 = time.perf_counter()
            try:
                pool = enumerate_cycles(inst.timetable, inst.params, mode, max_cycles=max_cycles,
                                        max_seconds=max_seconds)
            except EnumerationBudgetError as exc:
                found = getattr(exc, "found", None)
                count = int(found if isinstance(found, (int, np.integer)) else len(found)) if found is not None else 0
                out.append(GrowthPoint(n, m, count, time.perf_counter() - t0, False, est,
                                       f"budget exceeded: {exc}", s))
                stop = True
                break
            out.append(GrowthPoint(n, m, int(len(pool)), time.perf_counter() - t0, True, est, "", s))
        if stop:
            break
    return out


def _linfit(x, y) -> tuple[float, float, float]:
    from scipy.stats import linregress

    r = linregress(x, y)
    return float(r.slope), float(r.stderr), float(r.rvalue**2)


def fit_growth(
    trips, cycles, *, stations: int = 5, active_hours: float = 30.0, trip_hours: float = 3.0
) -> GrowthFit:
    """Fit ``cycles`` against ``trips`` (points with a zero count are left out)."""
    n = np.asarray(trips, dtype=float)
    c = np.asarray(cycles, dtype=float)
    keep = c > 0
    n, c = n[keep], c[keep]
    if len(np.unique(n)) < 3:
        raise ValueError(f"fit_growth: need at least 3 distinct sizes with cycles, got {len(np.unique(n))}")
    a, a_se, r2ll = _linfit(np.log(n), np.log(c))
    b, _, r2sl = _linfit(n, np.log(c))
    # local exponents between consecutive distinct sizes (geometric mean of repeats at one size)
    un = np.unique(n)
    gm = np.array([np.exp(np.log(c[n == v]).mean()) for v in un])
    local = tuple(float(v) for v in np.diff(np.log(gm)) / np.diff(np.log(un))) if un.size > 1 else ()
    ests = [estimate(int(x), stations, active_hours, trip_hours).total_from_0 for x in un]
    est_exp = _linfit(np.log(un), np.log(ests))[0] if min(ests) > 0 else None
    appendix = active_hours / trip_hours
    if r2ll >= r2sl:
        verdict = (f"polynomial fits better (R^2 {r2ll:.3f} vs {r2sl:.3f} for exponential): "
                   f"cycles ~ n^{a:.2f}, against the appendix's O(n^(T'/t')) = O(n^{appendix:g})")
    else:
        verdict = (f"faster than polynomial over the measured range: exponential fits better "
                   f"(R^2 {r2sl:.3f} vs {r2ll:.3f}); the log-log slope is {a:.2f} and the local exponent "
                   f"goes from {local[0]:.2f} to {local[-1]:.2f}, against the appendix's O(n^{appendix:g}), "
                   f"which is only reached asymptotically")
    return GrowthFit(len(n), a, a_se, r2ll, b, r2sl, local, verdict, appendix, est_exp)


@dataclass
class AppendixReport:
    """Everything ``rsbench appendix`` prints."""

    estimate: Estimate
    upper_bound: UpperBound
    growth: list[GrowthPoint] = field(default_factory=list)
    fit: GrowthFit | None = None
    stopped_at: int | None = None
    note: str = ""

    def to_dict(self) -> dict:
        return {
            "estimate": asdict(self.estimate),
            "upper_bound": {**asdict(self.upper_bound), "value": None if math.isinf(self.upper_bound.value)
                            else self.upper_bound.value},
            "growth": [asdict(p) for p in self.growth],
            "fit": asdict(self.fit) if self.fit else None,
            "stopped_at": self.stopped_at,
            "note": self.note,
        }

    def to_text(self) -> str:
        e, u = self.estimate, self.upper_bound
        lines = [
            f"Appendix estimate for n={e.trips} trips, m={e.stations} stations, T'={e.active_hours:g} h, "
            f"t'={e.trip_hours:g} h:",
            f"  n/m = {e.per_station:g} (slots {e.slots}), Delta = T'/(n/m) = {e.delta:.4f} h, "
            f"d = ceil(t'/Delta) = {e.d}, k_max = floor((n/m+d-1)/d) = {e.k_max}",
            "  N_k = " + ", ".join(f"{k}:{v}" for k, v in enumerate(e.terms)),
            f"  sum k=1..k_max = {e.total_from_1:,}   sum k=0..k_max = {e.total_from_0:,}"
            + ("   (the paper's 299,915 is the sum from k=0: it counts the empty sequence)"
               if e.total_from_0 == PAPER["estimate"] else ""),
            f"Upper bound n^(T/t) with T={u.horizon_hours:g} h, t={u.min_trip_hours:g} h: "
            f"{e.trips}^{u.exponent:.4f} = 10^{u.log10:.2f}  (with whole exponent {u.whole_exponent}: "
            f"10^{u.log10_whole:.2f})",
        ]
        if self.growth:
            lines.append("Enumerated cycle counts on generated timetables (generate_sized):")
            lines.append(f"  {'trips':>6} {'seed':>4} {'cycles':>12} {'estimate':>14} {'seconds':>9}")
            for p in self.growth:
                flag = "" if p.complete else f"  stopped: {p.reason}"
                lines.append(f"  {p.trips:>6} {p.seed:>4} {p.cycles:>12,} {p.estimate:>14,} {p.seconds:>9.2f}{flag}")
        if self.stopped_at is not None:
            lines.append(f"  enumeration stopped at n = {self.stopped_at} (budget exceeded)")
        if self.fit:
            f = self.fit
            lines.append(f"Fit over {f.n_points} complete counts: exponent {f.exponent:.2f} +- {f.exponent_stderr:.2f} "
                         f"(R^2 {f.r2_loglog:.3f}); estimate's own exponent over the same sizes "
                         + (f"{f.estimate_exponent:.2f}" if f.estimate_exponent is not None else "n/a"))
            lines.append(f"  local exponents: " + ", ".join(f"{v:.2f}" for v in f.local_exponents))
            lines.append(f"  {f.verdict}")
        if self.note:
            lines.append(self.note)
        return "\n".join(lines)


def appendix_report(
    trips: int = 190,
    stations: int = 5,
    active_hours: float = 30.0,
    trip_hours: float = 3.0,
    horizon_hours: float = 48.0,
    min_trip_hours: float = 1.1,
    *,
    sizes=None,
    seed: int = 0,
    n_seeds: int = 1,
    mode: int = 1,
    max_seconds: float | None = 30.0,
    max_cycles: int | None = 5_000_000,
) -> AppendixReport:
    """The estimate, the bound and (if ``sizes``) the enumerated growth with its fit."""
    rep = AppendixReport(estimate(trips, stations, active_hours, trip_hours),
                         upper_bound(trips, horizon_hours, min_trip_hours))
    if sizes:
        rep.growth = enumerate_growth(sizes, stations, seed=seed, n_seeds=n_seeds, mode=mode,
                                      max_seconds=max_seconds,
                                      max_cycles=max_cycles, active_hours=active_hours, trip_hours=trip_hours)
        if rep.growth and not rep.growth[-1].complete:
            rep.stopped_at = rep.growth[-1].trips
        done = [p for p in rep.growth if p.complete and p.cycles > 0]
        if len({p.trips for p in done}) >= 3:
            rep.fit = fit_growth([p.trips for p in done], [p.cycles for p in done], stations=stations,
                                 active_hours=active_hours, trip_hours=trip_hours)
        else:
            rep.note = f"only {len({p.trips for p in done})} complete sizes with cycles: too few to fit a growth law"
    return rep
