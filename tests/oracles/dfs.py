"""Plain pure-Python depth-first cycle enumeration (the reference for tests and benchmarks).

Independent of :mod:`rsbench.formulations.enumerate`: instead of carrying
non-dominated configurations it *branches* on the maintenance decision. At
every stop at a maintenance station where maintenance is allowed, the search
tries both "maintain here" and "not here", so one leg sequence may be
reached several times with different maintenance stops; a dictionary keeps
each ``(start, legs)`` once with the canonical stops (the smallest stop
under ``"once"``; fewest stops, then lexicographically smallest, under
``"interval"``).

Rules (README, "Problem semantics"): stop ``k`` begins at the arrival ``a``
of leg ``k-1`` (stop 0 at minute 0, at the start ``s``).

- not maintained here: a scheduled leg departs at or after ``a + turn``
  (``a`` at stop 0: no turnaround), an empty leg (mode 2) departs at ``a``
  and only right after a scheduled leg (never at stop 0);
- maintained here (a maintenance station; under ``"once"`` only while no
  stop was chosen before): a scheduled leg departs at or after
  ``a + max(M, turn)`` (stop 0: ``M``), an empty leg departs at ``a + M``;
- never three empty legs in a row;
- the path may end at stop ``k >= 1`` when it is back at ``s`` and has at
  least one scheduled leg and a maintenance stop (possibly this final one,
  if ``P - a >= M``);
- every leg arrives at or before ``P``; under ``"once"`` full + empty km <=
  ``l_max_km``; under ``"interval"`` the km between consecutive chosen stops
  and the km after the last plus the km before the first are each <=
  ``l_max_km``.

Leg sequences are tuples of pool leg codes: a trip index ``t >= 0`` or
``encode_empty(a, b, K) < 0``.
"""

from __future__ import annotations

import bisect

from rsbench.formulations.pool import encode_empty

__all__ = ["dfs_enumerate"]


def dfs_enumerate(timetable, params, mode: int = 1) -> dict[tuple[int, tuple[int, ...]], object]:
    """All cycles as ``{(start, legs): canonical maintenance stops}``.

    Parameters
    ----------
    timetable : rsbench.instances.model.Timetable
    params : rsbench.instances.model.Params
    mode : {1, 2}
        1 without empty legs, 2 with them.

    Returns
    -------
    dict
        The value is the smallest feasible stop (an int) under ``"once"``
        and the canonical tuple of stops under ``"interval"``.
    """
    if mode not in (1, 2):
        raise ValueError(f"mode: expected 1 or 2, got {mode!r}")
    net = timetable.network
    K = net.n_stations
    maint_at = [code in params.maintenance_stations for code in net.codes]
    interval = params.maintenance_rule == "interval"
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

    found: dict = {}
    # km at each stop of the current path (interval only): cum[k] = km of legs 0..k-1
    cum: list[int] = [0]

    def record(s, legs, stops):
        key = (s, tuple(legs))
        if not interval:
            old = found.get(key)
            if old is None or stops[0] < old:
                found[key] = stops[0]
            return
        if (km_since(stops[-1]) + cum[stops[0]]) > lmax:
            return  # the km after the last stop plus those before the first
        rank = (len(stops), tuple(stops))
        old = found.get(key)
        if old is None or rank < old:
            found[key] = rank

    def km_since(k):
        return cum[-1] - cum[k]

    def stop(s, c, a, k, prev_scheduled, n_empty_row, stops, km, nfull, legs):
        # one stop: station c, began at a, index k; stops = maintenance stops chosen so far
        choices = [False]
        if maint_at[c] and (not stops or (interval and km_since(stops[-1]) <= lmax)):
            choices.append(True)
        for here in choices:
            ss = stops + [k] if here else stops
            if here:
                t_sched = a + (max(M, turn) if k >= 1 else M)
                t_empty = a + M
            else:
                t_sched = a + (turn if k >= 1 else 0)
                t_empty = a if (k >= 1 and prev_scheduled) else None
            if n_empty_row == 2:
                t_empty = None  # never three empty legs in a row
            # end the cycle here
            if k >= 1 and c == s and nfull >= 1 and ss and (not here or P - a >= M):
                record(s, legs, ss)
            # the km so far may reach `cap`: under "once" the total; under "interval"
            # the km before the first stop, or since the last one
            cap = lmax + cum[ss[-1]] if interval and ss else lmax
            # next scheduled leg
            lst = out[c]
            for i in range(bisect.bisect_left(out_dep[c], t_sched), len(lst)):
                t = lst[i]
                if km + tkm[t] > cap:
                    continue
                legs.append(t)
                if interval:
                    cum.append(km + tkm[t])
                stop(s, dest[t], arr[t], k + 1, True, 0, ss, km + tkm[t], nfull + 1, legs)
                if interval:
                    cum.pop()
                legs.pop()
            # next empty leg
            if mode == 2 and t_empty is not None:
                for b in range(K):
                    if b == c or km + ekm[c][b] > cap:
                        continue
                    a2 = t_empty + emin[c][b]
                    if a2 > P:
                        continue
                    legs.append(encode_empty(c, b, K))
                    if interval:
                        cum.append(km + ekm[c][b])
                    stop(s, b, a2, k + 1, False, n_empty_row + 1, ss, km + ekm[c][b], nfull, legs)
                    if interval:
                        cum.pop()
                    legs.pop()

    for s in range(K):
        stop(s, s, 0, 0, False, 0, [], 0, 0, [])
    if interval:
        return {key: rank[1] for key, rank in found.items()}
    return found
