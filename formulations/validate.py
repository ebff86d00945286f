"""The plan validator: the one judge of every solver's answer.

:func:`validate` re-derives every cycle's feasibility from the README
"Problem semantics" alone; it shares no code with the enumerator (or with
:mod:`rsbench.instances.checks`). It never stops at the first problem: the
report lists every violation found, each naming the cycle index, the leg or
stop index, the trip id where there is one, and what was expected.

Rules checked, for a cycle with start ``s``, legs ``l_0 .. l_{L-1}`` and
maintenance stop ``m`` (``P = days * 1440``, ``M`` maintenance minutes,
``H`` maintenance station, ``tau`` minimum turnaround):

- ``s`` and every empty leg's stations are stations of the network, every
  trip id is a trip of the timetable; ``L >= 1`` and at least one leg is a
  scheduled trip; ``0 <= m <= L``;
- chaining: ``l_0`` departs from ``s``, ``l_k`` from where ``l_{k-1}``
  arrived, the last leg arrives at ``s``;
- times: a scheduled leg departs and arrives at its timetable times; an
  empty leg ``a -> b`` (``a != b``) departs at the release of its stop,
  ``r_k`` = the previous arrival (``r_0 = 0``), plus ``M`` when ``m = k``,
  and takes ``minutes[a, b]``. It is allowed only right after a scheduled
  leg (``k >= 1``) or at the maintenance stop (``m = k``; for ``k = 0``
  that means ``s = H``);
- stop durations: ``dep(l_k) - r_k >= 0`` for every stop, ``P - arr(l_{L-1})
  >= 0`` (the last arrival is inside the period); a stop ``1 <= k <= L-1``
  followed by a scheduled leg lasts at least ``tau``;
- maintenance: stop ``m`` is at ``H`` and lasts at least ``M``;
- distance: ``full_km + empty_km <= l_max_km``;
- coverage over the plan: each trip in at most one cycle (``valid``) and,
  for ``complete``, every trip of the timetable in exactly one.

Metrics: ``full_km`` and ``empty_km`` summed over the plan's cycles (legs
with unknown trips or stations count 0), ``trains`` = number of cycles,
``weight = 2 * full_km - empty_km``.

Examples
--------
>>> from rsbench.instances.model import Network, Params, Timetable, Trip
>>> from rsbench.formulations.plan import Cycle, EmptyLeg, Plan
>>> net = Network(("A", "B"), [[0, 100], [100, 0]], [[0, 60], [60, 0]])
>>> tt = Timetable.from_trips(net, [Trip("t1", "A", "B", 200, 260, 100),
...                                 Trip("t2", "B", "A", 300, 360, 100)], days=1)
>>> params = Params(maintenance_station="A")
>>> r = validate(Plan((Cycle("A", ("t1", "t2"), 0),)), tt, params)
>>> r.valid, r.complete, r.full_km, r.empty_km, r.weight
(True, True, 200, 0, 400)
>>> r = validate(Plan((Cycle("A", ("t1", EmptyLeg("B", "A")), 0),)), tt, params)
>>> r.valid, r.complete, r.missing_trips, r.weight
(True, False, ('t2',), 100)
>>> r = validate(Plan((Cycle("B", ("t1",), 0), Cycle("A", ("t1", "t2"), 0))), tt, params)
>>> r.valid, r.duplicate_trips
(False, ('t1',))
>>> for v in r.violations: print(v)
cycle 0: stop 0 (start): maintenance at 'B', expected the maintenance station 'A'
cycle 0: leg 0 (trip 't1'): departs from 'A', expected 'B' (the start station)
trip 't1': in 2 places (cycles 0, 1); expected at most one
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ..instances.errors import InstanceError
from ..instances.model import Params, Timetable
from .plan import EmptyLeg, Plan

__all__ = ["ValidationReport", "validate"]


@dataclass(frozen=True)
class ValidationReport:
    """What :func:`validate` found.

    Attributes
    ----------
    valid : bool
        Every cycle feasible, every id known, and no trip in two cycles.
    complete : bool
        ``valid`` and every trip of the timetable in exactly one cycle.
    violations : list of str
        Every violation found, cycle rules first (in cycle order), then
        coverage.
    cycle_errors : dict of int to list of str
        The cycle-rule violations by cycle index (cycles without one absent).
    empty_km, full_km, trains, weight : int
        Plan metrics (see the module docstring).
    unknown_trips : tuple of str
        Ids in the plan that are not trips of the timetable (once each).
    duplicate_trips : tuple of str
        Ids that occur more than once in the plan.
    missing_trips : tuple of str
        Trips of the timetable in no cycle, in timetable order.
    """

    valid: bool
    complete: bool
    violations: list[str]
    cycle_errors: dict[int, list[str]]
    empty_km: int
    full_km: int
    trains: int
    weight: int
    unknown_trips: tuple[str, ...] = ()
    duplicate_trips: tuple[str, ...] = ()
    missing_trips: tuple[str, ...] = ()

    def to_json(self) -> dict:
        """A JSON-ready dict of every field."""
        return {
            "valid": self.valid,
            "complete": self.complete,
            "trains": self.trains,
            "full_km": self.full_km,
            "empty_km": self.empty_km,
            "weight": self.weight,
            "violations": list(self.violations),
            "cycle_errors": {str(k): list(v) for k, v in self.cycle_errors.items()},
            "unknown_trips": list(self.unknown_trips),
            "duplicate_trips": list(self.duplicate_trips),
            "missing_trips": list(self.missing_trips),
        }


def _check_cycle(ci, cyc, tt: Timetable, params: Params, h: str, stations: dict, trip_index: dict, seen: dict, unknown: list):
    """Violations of cycle ``ci``; returns (errors, full_km, empty_km)."""
    errs: list[str] = []
    pre = f"cycle {ci}"
    net = tt.network
    period = tt.period
    mm, tau = params.maintenance_minutes, params.min_turnaround
    legs = tuple(cyc.legs)
    n_legs = len(legs)
    m = cyc.maintenance_stop
    full_km = empty_km = 0

    if cyc.start not in stations:
        errs.append(f"{pre}: start: unknown station {cyc.start!r}; expected one of {', '.join(net.codes)}")
    if n_legs == 0:
        errs.append(f"{pre}: no legs; expected at least one scheduled trip")
        return errs, 0, 0
    if not any(isinstance(leg, str) for leg in legs):
        errs.append(f"{pre}: only empty legs; expected at least one scheduled trip")
    if not isinstance(m, int) or isinstance(m, bool) or not 0 <= m <= n_legs:
        errs.append(f"{pre}: maintenance_stop {m!r} out of range; expected a stop index 0..{n_legs}")
        m = None

    def stop_name(k):
        if k == 0:
            return "stop 0 (start)"
        if k == n_legs:
            return f"stop {k} (end)"
        return f"stop {k}"

    cur = cyc.start if cyc.start in stations else None  # station of the current stop
    release = 0  # start of the current stop (previous arrival); None if unknown
    prev_kind = None  # "T", "E" or None before the first leg
    for k, leg in enumerate(legs):
        is_m = m == k
        if is_m and cur is not None and cur != h:
            errs.append(f"{pre}: {stop_name(k)}: maintenance at {cur!r}, expected the maintenance station {h!r}")
        if isinstance(leg, str):
            where = f"{pre}: leg {k} (trip {leg!r})"
            seen.setdefault(leg, []).append(ci)
            if leg not in trip_index:
                errs.append(f"{where}: unknown trip id; expected a trip of the timetable")
                if leg not in unknown:
                    unknown.append(leg)
                cur, release, prev_kind = None, None, "T"
                continue
            i = trip_index[leg]
            org = net.codes[int(tt.origin[i])]
            dep, arr = int(tt.departure[i]), int(tt.arrival[i])
            if cur is not None and org != cur:
                at = "the start station" if k == 0 else f"where leg {k - 1} arrives"
                errs.append(f"{where}: departs from {org!r}, expected {cur!r} ({at})")
            if release is not None:
                stay = dep - release
                if stay < 0:
                    errs.append(
                        f"{where}: {stop_name(k)} lasts {stay} min (released at {release}, trip departs at {dep}); "
                        f"expected >= 0"
                    )
                elif k >= 1 and stay < tau:
                    errs.append(
                        f"{where}: turnaround at {stop_name(k)} is {stay} min; expected >= min_turnaround {tau}"
                    )
                if is_m and stay < mm:
                    errs.append(
                        f"{where}: maintenance at {stop_name(k)} lasts {stay} min; expected >= {mm}"
                    )
            full_km += int(tt.km[i])
            cur, release, prev_kind = net.codes[int(tt.destination[i])], arr, "T"
        elif isinstance(leg, EmptyLeg):
            a, b = leg.origin, leg.destination
            where = f"{pre}: leg {k} (empty {a}->{b})"
            bad = [x for x in (a, b) if x not in stations]
            for x in bad:
                errs.append(f"{where}: unknown station {x!r}; expected one of {', '.join(net.codes)}")
            if not bad and a == b:
                errs.append(f"{where}: origin equals destination; expected two different stations")
            if cur is not None and a in stations and a != cur:
                at = "the start station" if k == 0 else f"where leg {k - 1} arrives"
                errs.append(f"{where}: departs from {a!r}, expected {cur!r} ({at})")
            if is_m:
                dep = None if release is None else release + mm
            elif k >= 1 and prev_kind == "T":
                dep = release
            else:
                if k == 0:
                    why = "at stop 0 an empty leg needs the maintenance there (maintenance_stop 0, start at the maintenance station)"
                else:
                    why = "an empty leg may only follow a scheduled trip or the maintenance stop, not another empty leg"
                errs.append(f"{where}: not allowed here; {why}")
                dep = release
            if bad or a == b:
                cur, release, prev_kind = (b if b in stations else None), None, "E"
                continue
            ia, ib = stations[a], stations[b]
            empty_km += int(net.km[ia, ib])
            release = None if dep is None else dep + int(net.minutes[ia, ib])
            cur, prev_kind = b, "E"
        else:
            errs.append(f"{pre}: leg {k}: expected a trip id or an empty leg, got {leg!r}")
            cur, release, prev_kind = None, None, None
    # end of the cycle (stop L)
    if cur is not None and cyc.start in stations and cur != cyc.start:
        errs.append(f"{pre}: {stop_name(n_legs)}: the last leg arrives at {cur!r}, expected the start station {cyc.start!r}")
    if release is not None and release > period:
        errs.append(
            f"{pre}: {stop_name(n_legs)}: the last leg arrives at {release}, after the end of the period; expected <= {period}"
        )
    if m == n_legs:
        if cur is not None and cur != h:
            errs.append(
                f"{pre}: {stop_name(n_legs)}: maintenance at {cur!r}, expected the maintenance station {h!r}"
            )
        if release is not None and period - release < mm:
            errs.append(
                f"{pre}: maintenance at {stop_name(n_legs)} lasts {period - release} min (from {release} to {period}); "
                f"expected >= {mm}"
            )
    if full_km + empty_km > params.l_max_km:
        errs.append(
            f"{pre}: distance {full_km + empty_km} km (full {full_km} + empty {empty_km}); expected <= l_max_km {params.l_max_km}"
        )
    return errs, full_km, empty_km


def validate(plan: Plan, timetable: Timetable, params: Params) -> ValidationReport:
    """Judge ``plan`` against ``timetable`` and ``params``.

    Parameters
    ----------
    plan : Plan
        Cycles in terms of trip ids and station codes.
    timetable : Timetable
    params : Params
        Its ``maintenance_station`` must be a station of the network (else
        :class:`~rsbench.instances.errors.InstanceError`: bad input, not a bad
        plan).

    Returns
    -------
    ValidationReport
        Every violation (see the module docstring for the rules) and the
        plan's metrics.
    """
    net = timetable.network
    h = params.maintenance_station
    if h not in net:
        raise InstanceError(
            f"params.maintenance_station: unknown station {h!r}; expected one of {', '.join(net.codes)}"
        )
    stations = {c: i for i, c in enumerate(net.codes)}
    trip_index = {t: i for i, t in enumerate(timetable.ids)}
    seen: dict[str, list[int]] = {}
    unknown: list[str] = []
    cycle_errors: dict[int, list[str]] = {}
    violations: list[str] = []
    full_total = empty_total = 0
    for ci, cyc in enumerate(plan.cycles):
        errs, fk, ek = _check_cycle(ci, cyc, timetable, params, h, stations, trip_index, seen, unknown)
        full_total += fk
        empty_total += ek
        if errs:
            cycle_errors[ci] = errs
            violations.extend(errs)
    duplicates = []
    for tid, where in seen.items():
        if len(where) > 1:
            duplicates.append(tid)
            cycles = ", ".join(str(c) for c in where)
            violations.append(f"trip {tid!r}: in {len(where)} places (cycles {cycles}); expected at most one")
    missing = tuple(t for t in timetable.ids if t not in seen)
    valid = not violations
    return ValidationReport(
        valid=valid,
        complete=valid and not missing,
        violations=violations,
        cycle_errors=cycle_errors,
        empty_km=empty_total,
        full_km=full_total,
        trains=len(plan.cycles),
        weight=2 * full_total - empty_total,
        unknown_trips=tuple(unknown),
        duplicate_trips=tuple(duplicates),
        missing_trips=missing,
    )
