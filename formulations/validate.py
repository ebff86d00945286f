"""The plan validator: the one judge of every solver's answer.

:func:`validate` re-derives every cycle's feasibility from the README
"Problem semantics" alone; it shares no code with the enumerator (or with
:mod:`rsbench.instances.checks`). It never stops at the first problem: the
report lists every violation found, each naming the cycle index, the leg or
stop index, the trip id where there is one, and what was expected.

Rules checked, for a cycle with start ``s``, legs ``l_0 .. l_{L-1}`` and
maintenance stops ``m_1 < .. < m_r`` (``P = days * 1440``, ``M`` maintenance
minutes, ``H`` the set of maintenance stations, ``tau`` minimum
turnaround):

- ``s`` and every empty leg's stations are stations of the network, every
  trip id is a trip of the timetable; ``L >= 1`` and at least one leg is a
  scheduled trip; every ``0 <= m_i <= L``, ascending; ``r = 1`` under the
  rule ``"once"``, ``r >= 1`` under ``"interval"``;
- chaining: ``l_0`` departs from ``s``, ``l_k`` from where ``l_{k-1}``
  arrived, the last leg arrives at ``s``;
- times: a scheduled leg departs and arrives at its timetable times; an
  empty leg ``a -> b`` (``a != b``) departs at the release of its stop,
  ``r_k`` = the previous arrival (``r_0 = 0``), plus ``M`` when ``k`` is a maintenance stop,
  and takes ``minutes[a, b]``. It is allowed only right after a scheduled
  leg (``k >= 1``) or at a maintenance stop (``k = m_i``; for ``k = 0``
  that means ``s`` in ``H``), and never as the third empty leg in a row;
- stop durations: ``dep(l_k) - r_k >= 0`` for every stop, ``P - arr(l_{L-1})
  >= 0`` (the last arrival is inside the period); a stop ``1 <= k <= L-1``
  followed by a scheduled leg lasts at least ``tau``;
- maintenance: every stop ``m_i`` is at a station of ``H`` and lasts at
  least ``M``;
- distance: under ``"once"`` ``full_km + empty_km <= l_max_km``; under
  ``"interval"`` the km of legs ``m_i .. m_{i+1} - 1`` and the km of legs
  ``m_r .. L-1`` plus ``0 .. m_1 - 1`` (around the period's end; the plan
  repeats) are each ``<= l_max_km``;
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


def _depot_text(depots: tuple[str, ...]) -> str:
    if len(depots) == 1:
        return f"the maintenance station {depots[0]!r}"
    return f"a maintenance station ({', '.join(depots)})"


def _stops_errors(pre: str, stops, n_legs: int, rule: str) -> tuple[list[str], frozenset]:
    """Errors of the maintenance stop list itself, and the set of valid stop indices."""
    errs = []
    good = [x for x in stops if isinstance(x, int) and not isinstance(x, bool) and 0 <= x <= n_legs]
    if len(stops) == 1 and not good:
        errs.append(f"{pre}: maintenance_stop {stops[0]!r} out of range; expected a stop index 0..{n_legs}")
    elif len(good) < len(stops):
        bad = next(x for x in stops if x not in good)
        errs.append(f"{pre}: maintenance_stops {list(stops)}: {bad!r} out of range; expected stop indices 0..{n_legs}")
    elif list(stops) != sorted(set(stops)):
        errs.append(f"{pre}: maintenance_stops {list(stops)}: expected ascending stop indices without repeats")
    if rule == "once" and len(stops) > 1:
        errs.append(f"{pre}: {len(stops)} maintenance stops {list(stops)}; expected one under the rule 'once'")
    return errs, frozenset(good)


def _check_cycle(ci, cyc, tt: Timetable, params: Params, depots: tuple[str, ...], stations: dict, trip_index: dict,
                 seen: dict, unknown: list):
    """Violations of cycle ``ci``; returns (errors, full_km, empty_km)."""
    errs: list[str] = []
    pre = f"cycle {ci}"
    net = tt.network
    period = tt.period
    mm, tau = params.maintenance_minutes, params.min_turnaround
    legs = tuple(cyc.legs)
    n_legs = len(legs)
    full_km = empty_km = 0
    leg_km: list[int] = []  # km of each leg (0 where a trip or station is unknown)

    if cyc.start not in stations:
        errs.append(f"{pre}: start: unknown station {cyc.start!r}; expected one of {', '.join(net.codes)}")
    if n_legs == 0:
        errs.append(f"{pre}: no legs; expected at least one scheduled trip")
        return errs, 0, 0
    if not any(isinstance(leg, str) for leg in legs):
        errs.append(f"{pre}: only empty legs; expected at least one scheduled trip")
    stops = tuple(cyc.maintenance_stops)
    stop_errs, chosen = _stops_errors(pre, stops, n_legs, params.maintenance_rule)
    errs.extend(stop_errs)
    depot_text = _depot_text(depots)

    def stop_name(k):
        if k == 0:
            return "stop 0 (start)"
        if k == n_legs:
            return f"stop {k} (end)"
        return f"stop {k}"

    cur = cyc.start if cyc.start in stations else None  # station of the current stop
    release = 0  # start of the current stop (previous arrival); None if unknown
    prev_kind = None  # "T", "E" or None before the first leg
    empties_in_row = 0
    for k, leg in enumerate(legs):
        is_m = k in chosen
        if is_m and cur is not None and cur not in depots:
            errs.append(f"{pre}: {stop_name(k)}: maintenance at {cur!r}, expected {depot_text}")
        empties_in_row = empties_in_row + 1 if isinstance(leg, EmptyLeg) else 0
        if isinstance(leg, str):
            where = f"{pre}: leg {k} (trip {leg!r})"
            seen.setdefault(leg, []).append(ci)
            if leg not in trip_index:
                errs.append(f"{where}: unknown trip id; expected a trip of the timetable")
                if leg not in unknown:
                    unknown.append(leg)
                cur, release, prev_kind = None, None, "T"
                leg_km.append(0)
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
            leg_km.append(int(tt.km[i]))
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
                if empties_in_row == 3:
                    errs.append(f"{where}: not allowed here; at most two empty legs in a row, this is the third")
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
                leg_km.append(0)
                continue
            ia, ib = stations[a], stations[b]
            empty_km += int(net.km[ia, ib])
            leg_km.append(int(net.km[ia, ib]))
            release = None if dep is None else dep + int(net.minutes[ia, ib])
            cur, prev_kind = b, "E"
        else:
            errs.append(f"{pre}: leg {k}: expected a trip id or an empty leg, got {leg!r}")
            cur, release, prev_kind = None, None, None
            leg_km.append(0)
    # end of the cycle (stop L)
    if cur is not None and cyc.start in stations and cur != cyc.start:
        errs.append(f"{pre}: {stop_name(n_legs)}: the last leg arrives at {cur!r}, expected the start station {cyc.start!r}")
    if release is not None and release > period:
        errs.append(
            f"{pre}: {stop_name(n_legs)}: the last leg arrives at {release}, after the end of the period; expected <= {period}"
        )
    if n_legs in chosen:
        if cur is not None and cur not in depots:
            errs.append(f"{pre}: {stop_name(n_legs)}: maintenance at {cur!r}, expected {depot_text}")
        if release is not None and period - release < mm:
            errs.append(
                f"{pre}: maintenance at {stop_name(n_legs)} lasts {period - release} min (from {release} to {period}); "
                f"expected >= {mm}"
            )
    lmax = params.l_max_km
    if params.maintenance_rule == "once" or len(chosen) < 2:
        if full_km + empty_km > lmax:
            one = "" if params.maintenance_rule == "once" else ", with one maintenance stop"
            errs.append(
                f"{pre}: distance {full_km + empty_km} km (full {full_km} + empty {empty_km}{one}); expected <= l_max_km {lmax}"
            )
    else:
        order = sorted(chosen)
        for x, y in zip(order, order[1:]):
            km = sum(leg_km[x:y])
            if km > lmax:
                errs.append(
                    f"{pre}: {km} km from the maintenance at stop {x} to the one at stop {y}; expected <= l_max_km {lmax}"
                )
        km = sum(leg_km[order[-1]:]) + sum(leg_km[: order[0]])
        if km > lmax:
            errs.append(
                f"{pre}: {km} km from the maintenance at stop {order[-1]} to the end of the period and from its "
                f"start to the maintenance at stop {order[0]} (the plan repeats); expected <= l_max_km {lmax}"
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
        Its ``maintenance_stations`` must be stations of the network (else
        :class:`~rsbench.instances.errors.InstanceError`: bad input, not a bad
        plan); ``maintenance_rule`` says how the stops and km are judged.

    Returns
    -------
    ValidationReport
        Every violation (see the module docstring for the rules) and the
        plan's metrics.
    """
    net = timetable.network
    depots = tuple(params.maintenance_stations)
    for h in depots:
        if h not in net:
            name = "maintenance_stations" if len(depots) > 1 else "maintenance_station"
            raise InstanceError(f"params.{name}: unknown station {h!r}; expected one of {', '.join(net.codes)}")
    stations = {c: i for i, c in enumerate(net.codes)}
    trip_index = {t: i for i, t in enumerate(timetable.ids)}
    seen: dict[str, list[int]] = {}
    unknown: list[str] = []
    cycle_errors: dict[int, list[str]] = {}
    violations: list[str] = []
    full_total = empty_total = 0
    for ci, cyc in enumerate(plan.cycles):
        errs, fk, ek = _check_cycle(ci, cyc, timetable, params, depots, stations, trip_index, seen, unknown)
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
