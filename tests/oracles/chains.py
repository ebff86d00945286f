"""Slow, obvious reference of the least chain cover of the trips (``rsbench.solvers.pareto.fleet_lower_bound``)."""

from __future__ import annotations


def least_chain_cover(timetable) -> int:
    """``N`` minus a maximum matching (Kuhn's augmenting paths) over the arcs "a train from i can take j".

    Travel minutes by a plain Floyd-Warshall triple loop (0 at the same
    station); the arc ``i -> j`` when ``arrival_i + minutes(d_i, o_j) <=
    departure_j``.
    """
    k = timetable.network.n_stations
    t = [[0 if a == b else int(timetable.network.minutes[a][b]) for b in range(k)] for a in range(k)]
    for m in range(k):
        for a in range(k):
            for b in range(k):
                t[a][b] = min(t[a][b], t[a][m] + t[m][b])
    n = timetable.n_trips
    out = [[j for j in range(n) if j != i and int(timetable.arrival[i]) + t[int(timetable.destination[i])][
        int(timetable.origin[j])] <= int(timetable.departure[j])] for i in range(n)]
    match_in = [-1] * n

    def augment(i, seen) -> bool:
        for j in out[i]:
            if j in seen:
                continue
            seen.add(j)
            if match_in[j] < 0 or augment(match_in[j], seen):
                match_in[j] = i
                return True
        return False

    return n - sum(augment(i, set()) for i in range(n))
