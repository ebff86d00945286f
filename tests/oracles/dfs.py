"""Plain pure-Python depth-first cycle enumeration (the reference for tests and benchmarks).

Independent of :mod:`rsbench.formulations.enumerate`: instead of carrying
non-dominated configurations it *branches* on the maintenance decision. At
every stop at the maintenance station of a path that has not yet been
maintained, the search tries both "maintain here" and "not here", so one leg
sequence may be reached several times with different maintenance stops; a
dictionary keeps each ``(start, legs)`` once with the smallest stop.

Rules (README, "Problem semantics"): stop ``k`` begins at the arrival ``a``
of leg ``k-1`` (stop 0 at minute 0, at the start ``s``).

- not maintained here: a scheduled leg departs at or after ``a + turn``
  (``a`` at stop 0: no turnaround), an empty leg (mode 2) departs at ``a``
  and only right after a scheduled leg (never at stop 0);
- maintained here (station ``H``, once): a scheduled leg departs at or after
  ``a + max(M, turn)`` (stop 0: ``M``), an empty leg departs at ``a + M``;
- the path may end at stop ``k >= 1`` when it is back at ``s`` and has at
  least one scheduled leg: maintained earlier, or maintained in this final
  stop (``s == H`` and ``P - a >= M``);
- every leg arrives at or before ``P``; full + empty km <= ``l_max_km``.

Leg sequences are tuples of pool leg codes: a trip index ``t >= 0`` or
``encode_empty(a, b, K) < 0``.
"""

from __future__ import annotations

import bisect

from rsbench.formulations.pool import encode_empty

__all__ = ["dfs_enumerate"]


def dfs_enumerate(timetable, params, mode: int = 1) -> dict[tuple[int, tuple[int, ...]], int]:
    """All cycles as ``{(start, legs): smallest maintenance stop}``.

    Parameters
    ----------
    timetable : rsbench.instances.model.Timetable
    params : rsbench.instances.model.Params
    mode : {1, 2}
        1 without empty legs, 2 with them.
    """
    if mode not in (1, 2):
        raise ValueError(f"mode: expected 1 or 2, got {mode!r}")
    net = timetable.network
    K = net.n_stations
    H = net.index(params.maintenance_station)
    M = params.maintenance_minutes
    turn = params.min_turnaround
    lmax = params.l_max_km
    P = timetable.period
    origin = [int(x) for x in timetable.origin]
    dest = [int(x) for x in timetable.destination]
    dep = [int(x) for x in timetable.departure]
    arr = [int(x) for x in timetable.arrival]
    tkm = [int(x) for x in timetable.km]
    ekm = [[int(x) for x in row] for row in net.km]
    emin = [[int(x) for x in row] for row in net.minutes]

    # trips leaving each station, sorted by departure
    out: list[list[int]] = [[] for _ in range(K)]
    for t in sorted(range(timetable.n_trips), key=lambda t: (dep[t], t)):
        out[origin[t]].append(t)
    out_dep = [[dep[t] for t in lst] for lst in out]

    found: dict[tuple[int, tuple[int, ...]], int] = {}

    def record(s, legs, m):
        key = (s, tuple(legs))
        old = found.get(key)
        if old is None or m < old:
            found[key] = m

    def stop(s, c, a, k, prev_scheduled, m, km, nfull, legs):
        # one stop: station c, began at a, index k; m = maintenance stop or None
        choices = [False]
        if m is None and c == H:
            choices.append(True)
        for here in choices:
            if here:
                mm = k
                t_sched = a + (max(M, turn) if k >= 1 else M)
                t_empty = a + M
            else:
                mm = m
                t_sched = a + (turn if k >= 1 else 0)
                t_empty = a if (k >= 1 and prev_scheduled) else None
            # end the cycle here
            if k >= 1 and c == s and nfull >= 1:
                if here and P - a >= M:
                    record(s, legs, k)
                elif not here and m is not None:
                    record(s, legs, m)
            # next scheduled leg
            lst = out[c]
            for i in range(bisect.bisect_left(out_dep[c], t_sched), len(lst)):
                t = lst[i]
                if km + tkm[t] > lmax:
                    continue
                legs.append(t)
                stop(s, dest[t], arr[t], k + 1, True, mm, km + tkm[t], nfull + 1, legs)
                legs.pop()
            # next empty leg
            if mode == 2 and t_empty is not None:
                for b in range(K):
                    if b == c or km + ekm[c][b] > lmax:
                        continue
                    a2 = t_empty + emin[c][b]
                    if a2 > P:
                        continue
                    legs.append(encode_empty(c, b, K))
                    stop(s, b, a2, k + 1, False, mm, km + ekm[c][b], nfull, legs)
                    legs.pop()

    for s in range(K):
        stop(s, s, 0, 0, False, None, 0, 0, [])
    return found
