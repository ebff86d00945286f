r"""A construction heuristic for complete plans that needs no LP: chain, repair, re-match.

Column generation at scale has a good bound and, before its LP converges,
poor plans. This module builds a good complete plan directly, in the way of
vehicle scheduling heuristics, under the README "Problem semantics" (mode 2:
empty legs allowed) and either maintenance rule.

1. **Chaining.** Every trip ``i`` gets one successor ``sigma(i)`` by a
   min-cost perfect matching (:func:`scipy.sparse.csgraph.min_weight_full_bipartite_matching`)
   over a sparse candidate set: for every station ``y`` the first
   ``successors`` (at ``y = d_i``) or ``empty_successors`` (elsewhere)
   departures ``j`` from ``y`` with

   .. math:: dep_j \ge arr_i + [d_i \ne y]\, min(d_i, y) + \tau ,

   counted cyclically over the period (a *wrap* arc: ``j`` starts the next
   chain of the same train in the repeating plan). An arc costs the empty
   km ``km(d_i, y)``; the arc ``i -> i`` (a trip alone) is always a
   candidate, so a perfect matching exists. Cutting the permutation at its
   wrap arcs gives chains of time-feasible connections.
2. **Repair.** A chain ``t_1 .. t_L`` is split into cycles by a DP over the
   split points, ``F(b) = min_a F(a-1) + c(a, b)``, with ``c(a, b)`` the
   combined cost ``(N+1) E + 1`` of the cheapest cycle over exactly the
   trips ``t_a .. t_b`` in that order (:func:`segment_cycle`; ``inf`` when
   there is none): its start is ``o_{t_a}`` or a maintenance station
   (maintenance at stop 0 and an empty leg out), its legs are the direct
   connections, and maintenance goes where the rule needs it: under
   ``"once"`` the one stop of least extra km (a stop of at least ``M``
   minutes at a maintenance station, or a detour ``d_k -> h -> o_{k+1}``
   through a maintenance station ``h`` where the time allows) with ``full +
   empty <= l_max``; under ``"interval"`` every free stop, plus detours of
   least extra km chosen by a DP so that every stretch between stops,
   cyclically, is at most ``l_max``.
3. **Improvement.** Large-neighbourhood re-matching over time windows
   ``[t1, t2)`` (``t1`` every ``cut_minutes``, widths :data:`WINDOWS` and
   to the period's end): every cycle is cut into a head (trips departing
   before ``t1``), a middle and a tail (from ``t2``); the frames (head and
   tail, kept together) and the middles are re-paired by one rectangular
   assignment (:func:`scipy.optimize.linear_sum_assignment`) whose entries
   approximate the cost of the frame with the middle (the empty km of the
   parts, of the joins and of the way home, the least extra km of one
   maintenance stop, a small cost per train) minus that of the frame alone;
   a middle may also become a cycle of its own. Windows to the period's end
   are tail exchanges (2-opt*), shorter ones move or swap pieces of the day
   between trains, and a whole cycle inside a window can join another
   train's idle time. The new pairs form exchange components over the old
   cycles; a component is kept only when its sequences, repaired exactly as
   in step 2, cost less than the old cycles. Windows are visited in a seeded
   order, sweep after sweep, until a sweep improves nothing, ``rounds``
   sweeps are done, or the time budget is spent (past :data:`MAX_ENTRIES`
   entries the cycles are matched in seeded groups).

A trip that no split covers is *lost*: a pseudo-cycle of cost :data:`_LOST`
that the re-matching absorbs first, or that joins the cycle where it costs
least afterwards. Every cycle of the result is judged by the one validator
(:func:`rsbench.formulations.validate.validate`); the trips of a cycle it
rejects, and trips still lost, are covered by :func:`price_cover` (the
pricing's cheapest single-trip cycles, and priced cycles for trips without
one). The result is the same for the same seed whenever the time budget
does not bind.

Notes
-----
Under ``"once"`` :func:`segment_cycle` is exact: the cheapest cycle over
those trips in that order (checked against the full mode-2 enumeration in
the tests). Under ``"interval"`` it is a heuristic (every free stop is
taken, at most one stop per connection), never cheaper than the true
minimum. In steps 2 and 3 a sequence that is one cycle as a whole is taken whole
(the DP runs only when it is not). The work of one window is dominated by
the ``O(C^2)`` assignment entries over ``C`` cycles.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from ..formulations.pool import CyclePool, encode_empty
from ..instances.args import seconds, whole
from ..instances.model import Instance
from .options import Options, make_options

__all__ = ["ConstructOptions", "ConstructResult", "construct_plan", "segment_cycle", "split_chain", "chain_trips",
           "price_cover"]

#: cost of an infeasible entry of the re-matching assignment (above any plan's empty km)
_BIG = 1e12
#: widths (minutes) of the re-matching windows, besides the one from each cut time to the period's end
WINDOWS = (120, 360, 720, 1440)
#: entries of one re-matching assignment at most (larger sets of cycles are split into seeded groups)
MAX_ENTRIES = 2_000_000
#: cost of a trip in no cycle (above every assignment entry, so that the re-matching absorbs it first)
_LOST = 1e15


@dataclass(frozen=True)
class ConstructOptions(Options):
    """Options of :func:`construct_plan` (defaults written once; checked on construction).

    Attributes
    ----------
    time_limit : float
        Wall seconds for the whole construction; the improvement stops at
        it (chaining and repair always finish, so a plan always exists).
    successors : int
        Candidate successors of a trip at its own arrival station.
    empty_successors : int
        Candidate successors at every other station (after an empty leg).
    cut_minutes : int
        Spacing of the re-matching windows' start times over the period.
    rounds : int
        Sweeps of the re-matching over every window (0: none).
    max_segment : int
        Trips in one cycle at most when a chain is split (bounds the DP's
        work, ``O(L * max_segment)`` segments per chain of ``L`` trips).
    """

    time_limit: float = 10.0
    successors: int = 8
    empty_successors: int = 2
    cut_minutes: int = 60
    rounds: int = 20
    max_segment: int = 60

    def __post_init__(self):
        seconds(self.time_limit, "time_limit", hint="whole construction")
        whole(self.successors, "successors", 1)
        whole(self.empty_successors, "empty_successors", 0)
        whole(self.cut_minutes, "cut_minutes", 1)
        whole(self.rounds, "rounds", 0)
        whole(self.max_segment, "max_segment", 1)


@dataclass(frozen=True)
class ConstructResult:
    """What :func:`construct_plan` built.

    ``rows``: the cycles as ``(start, leg codes, maintenance stops)`` (pool
    leg codes: a trip index, or :func:`~rsbench.formulations.pool.encode_empty`),
    every one passed by the validator; ``complete``: every trip in exactly
    one of them; ``empty_km``, ``trains``: the plan's metrics (recomputed by
    the validator); ``log``: the phases with their seconds and costs.
    """

    rows: list
    complete: bool
    empty_km: int
    trains: int
    seconds: float
    log: list

    def plan(self, timetable):
        """The cycles as a :class:`~rsbench.formulations.plan.Plan`."""
        return CyclePool.from_cycles(timetable, 2, self.rows).to_plan(range(len(self.rows)))


class _Data:
    """The instance's arrays, as plain numpy and Python values."""

    def __init__(self, instance: Instance):
        tt = instance.timetable
        p = instance.params
        self.n, self.k = tt.n_trips, tt.network.n_stations
        self.orig = np.asarray(tt.origin, dtype=np.int64)
        self.dest = np.asarray(tt.destination, dtype=np.int64)
        self.dep = np.asarray(tt.departure, dtype=np.int64)
        self.arr = np.asarray(tt.arrival, dtype=np.int64)
        self.tkm = np.asarray(tt.km, dtype=np.int64)
        self.km = np.asarray(tt.network.km, dtype=np.int64)
        self.mins = np.asarray(tt.network.minutes, dtype=np.int64)
        self.period = int(tt.period)
        self.mm = int(p.maintenance_minutes)
        self.turn = int(p.min_turnaround)
        self.lmax = int(p.l_max_km)
        self.interval = p.maintenance_rule == "interval"
        self.depots = tuple(instance.maintenance_indices)
        # python lists: the segment code is scalar
        self.o, self.d = self.orig.tolist(), self.dest.tolist()
        self.t_dep, self.t_arr, self.t_km = self.dep.tolist(), self.arr.tolist(), self.tkm.tolist()
        self.K, self.MIN = self.km.tolist(), self.mins.tolist()
        self.scale = self.n + 1  # combined cost (N+1) E + T

    def conn_ok(self, i: int, j: int) -> bool:
        """Whether trip ``j`` can follow trip ``i`` directly or after one empty leg."""
        x, y = self.d[i], self.o[j]
        t = self.t_arr[i] + (self.MIN[x][y] if x != y else 0)
        return self.t_dep[j] - t >= self.turn


# ---------------------------------------------------------------------- one segment
def _slots(D: _Data, seq, s: int):
    """Base legs and maintenance options of every stop slot of the cycle from ``s`` over ``seq``.

    Slot 0 is the start, slot ``q`` (1 <= q < m) the connection after the
    ``q``-th trip, slot ``m`` the way home. Returns ``(slots, full_km)`` or
    None when the base cycle is infeasible in time; a slot is ``(base legs,
    base km, options, forced)`` and an option ``(extra km, pre km, post km,
    legs, stop offset)`` (the stop comes after ``legs[:offset]``).
    """
    K, MIN, mm, turn, P = D.K, D.MIN, D.mm, D.turn, D.period
    k = D.k
    depots = D.depots
    m = len(seq)
    first = seq[0]
    slots = []
    o1 = D.o[first]
    # slot 0: the start
    if s == o1:
        opts = []
        if s in depots and D.t_dep[first] >= mm:
            opts.append((0, 0, 0, (), 0))
        slots.append(((), 0, opts, False))
    else:  # s a maintenance station: maintenance at stop 0, then the empty leg s -> o1 leaving at M
        if s not in depots or mm + MIN[s][o1] + turn > D.t_dep[first]:
            return None
        legs = (encode_empty(s, o1, k),)
        slots.append((legs, K[s][o1], [(0, 0, K[s][o1], legs, 0)], True))
    for q in range(1, m + 1):
        i = seq[q - 1]
        x, a = D.d[i], D.t_arr[i]
        if q < m:
            j = seq[q]
            y, dep = D.o[j], D.t_dep[j]
            base_t = a + (MIN[x][y] if x != y else 0)
            if dep - base_t < turn:
                return None
            base = (encode_empty(x, y, k),) if x != y else ()
            opts = []
            for h in depots:
                t = a + (MIN[x][h] if x != h else 0)
                if h == y:
                    ok = dep - t >= max(mm, turn)
                else:
                    ok = dep - (t + mm + MIN[h][y]) >= turn
                if not ok:
                    continue
                legs = ((encode_empty(x, h, k),) if x != h else ()) + ((encode_empty(h, y, k),) if h != y else ())
                pre, post = (K[x][h] if x != h else 0), (K[h][y] if h != y else 0)
                opts.append((pre + post - (K[x][y] if x != y else 0), pre, post, legs, 1 if x != h else 0))
            slots.append((base, K[x][y] if x != y else 0, opts, False))
        else:  # the way home to s, arriving by the end of the period
            t_home = a + (MIN[x][s] if x != s else 0)
            if t_home > P:
                return None
            base = (encode_empty(x, s, k),) if x != s else ()
            base_km = K[x][s] if x != s else 0
            opts = []
            for h in depots:
                if h == s:
                    if P - t_home >= mm:  # maintenance as the final stop at home
                        opts.append((0, base_km, 0, base, len(base)))
                    continue
                t = a + (MIN[x][h] if x != h else 0) + mm + MIN[h][s]
                if t > P:
                    continue
                legs = ((encode_empty(x, h, k),) if x != h else ()) + (encode_empty(h, s, k),)
                pre, post = (K[x][h] if x != h else 0), K[h][s]
                opts.append((pre + post - base_km, pre, post, legs, 1 if x != h else 0))
            slots.append((base, base_km, opts, False))
    full = sum(D.t_km[i] for i in seq)
    return slots, full


def _choose_once(D: _Data, slots, full: int):
    """Rule "once": the one stop of least extra km within ``l_max`` (``{slot: option}``, extra) or None."""
    base = sum(sl[1] for sl in slots)
    if slots[0][3]:
        opt = slots[0][2][0]
        return ({0: opt}, 0) if full + base <= D.lmax else None
    best = None
    for q, sl in enumerate(slots):
        for opt in sl[2]:
            if full + base + opt[0] <= D.lmax and (best is None or opt[0] < best[1]):
                best = ({q: opt}, opt[0])
    return best


def _choose_interval(D: _Data, slots, seq):
    """Rule "interval": stops so that every stretch between stops, cyclically, is at most ``l_max``.

    Coordinates: ``A_q`` the base km at the start of slot ``q``, an option
    of slot ``q`` enters its stop at ``in = A_q + pre`` and leaves it with
    ``out = A_q + base_q - post`` still to go in base terms, so the stretch
    from stop ``a`` to a later stop ``b`` is ``in_b - out_a`` (plus the
    period's base km ``T`` across the end). Every free stop (no extra km)
    is taken; each stretch still too long is filled by a DP of least extra
    km over the options between its ends; with no free stop, the first
    stop is tried among the options within ``l_max`` of the start.
    """
    lmax = D.lmax
    A = []
    pos = 0
    for q, sl in enumerate(slots):
        A.append(pos)
        pos += sl[1] + (D.t_km[seq[q]] if q < len(seq) else 0)
    total = pos
    cand = []  # (slot, in, out, extra, option)
    for q, sl in enumerate(slots):
        for opt in sl[2]:
            cand.append((q, A[q] + opt[1], A[q] + sl[1] - opt[2], opt[0], opt))

    def fill(a, b, shift_b):
        """Least extra km and options strictly between stops ``a`` and ``b`` (cand indices; b shifted)."""
        qa, qb = cand[a][0], cand[b][0] + (len(slots) if shift_b else 0)
        mid = []
        for c_i, c in enumerate(cand):
            for sh in ((0, len(slots)) if shift_b else (0,)):
                if qa < c[0] + sh < qb:
                    mid.append((c[0] + sh, c_i, sh))
        mid.sort()
        t_sh = total if shift_b else 0
        nodes = [(cand[a][1], cand[a][2], 0.0)] + [(cand[ci][1] + (total if sh else 0), cand[ci][2] + (total if sh else 0),
                                                     cand[ci][3]) for _, ci, sh in mid]
        nodes.append((cand[b][1] + t_sh, cand[b][2] + t_sh, 0.0))
        best = [math.inf] * len(nodes)
        prev = [-1] * len(nodes)
        best[0] = 0.0
        slot_of = [qa] + [q for q, _, _ in mid] + [qb]
        for v in range(1, len(nodes)):
            for u in range(v):
                if best[u] < math.inf and slot_of[u] < slot_of[v] and nodes[v][0] - nodes[u][1] <= lmax:
                    c = best[u] + nodes[v][2]
                    if c < best[v]:
                        best[v], prev[v] = c, u
        if best[-1] == math.inf:
            return None
        out, v = [], prev[-1]
        while v > 0:
            out.append(mid[v - 1][1])
            v = prev[v]
        return best[-1], out

    chosen: dict[int, int] = {}  # slot -> cand index
    for c_i, c in enumerate(cand):
        q = c[0]
        if (slots[q][3] or c[3] == 0) and q not in chosen:
            chosen[q] = c_i
    anchors = [sorted(chosen.values(), key=lambda ci: cand[ci][0])] if chosen else [
        [ci] for ci, c in enumerate(cand) if c[1] <= lmax]
    best = None
    for stops in anchors:
        extra, picked, ok = sum(cand[ci][3] for ci in stops), list(stops), True
        for z, a in enumerate(stops):
            b = stops[(z + 1) % len(stops)]
            wrap = z + 1 == len(stops)
            gap = cand[b][1] + (total if wrap else 0) - cand[a][2]
            if gap <= lmax:
                continue
            got = fill(a, b, wrap)
            if got is None:
                ok = False
                break
            extra += got[0]
            picked += got[1]
        if ok and (best is None or extra < best[1]):
            best = (picked, extra)
    if best is None:
        return None
    out = {}
    for ci in best[0]:
        q = cand[ci][0]
        if q in out:  # two stops in one slot (never chosen by the DP, which orders by slot)
            return None
        out[q] = cand[ci][4]
    return out, best[1]


def segment_cycle(D: _Data, seq):
    """The cheapest cycle over exactly the trips ``seq`` in that order, or None.

    Returns ``(empty km, start, leg codes, maintenance stops)``; tries every
    start (``o`` of the first trip, and each maintenance station) and
    places maintenance as the module docstring says.
    """
    if not D.interval and sum(D.t_km[i] for i in seq) > D.lmax:
        return None
    first = seq[0]
    starts = [D.o[first]] + [h for h in D.depots if h != D.o[first]]
    best = None
    for s in starts:
        got = _slots(D, seq, s)
        if got is None:
            continue
        slots, full = got
        pick = _choose_interval(D, slots, seq) if D.interval else _choose_once(D, slots, full)
        if pick is None:
            continue
        chosen, extra = pick
        cost = sum(sl[1] for sl in slots) + extra
        if best is not None and cost >= best[0]:
            continue
        legs: list[int] = []
        stops: list[int] = []
        for q, sl in enumerate(slots):
            opt = chosen.get(q)
            if opt is None:
                legs.extend(sl[0])
            else:
                legs.extend(opt[3][: opt[4]])
                stops.append(len(legs))
                legs.extend(opt[3][opt[4]:])
            if q < len(seq):
                legs.append(int(seq[q]))
        best = (int(cost), int(s), tuple(legs), tuple(stops))
    return best


def split_chain(D: _Data, chain, max_segment: int = 60):
    """Split ``chain`` (trips in time order) into cycles of least combined cost ``(N+1) E + T``.

    DP over the split points, ``F(b) = min_a F(a-1) + c(t_a .. t_b)``,
    ``c`` from :func:`segment_cycle` (``inf`` when None) over segments of at
    most ``max_segment`` trips. Returns ``(cost, cycles)``; the cost is
    ``inf`` (and ``cycles`` the segments that exist, possibly none) when no
    split covers every trip.
    """
    L = len(chain)
    F = [0.0] + [math.inf] * L
    arg = [None] * (L + 1)
    once = not D.interval
    for b in range(1, L + 1):
        full = 0
        for a in range(b, max(0, b - max_segment), -1):
            full += D.t_km[chain[a - 1]]
            if once and full > D.lmax:
                break
            if F[a - 1] == math.inf:
                continue
            if a < b and not D.conn_ok(chain[a - 1], chain[a]):
                break  # no segment reaches further back through an infeasible connection
            cyc = segment_cycle(D, chain[a - 1 : b])
            if cyc is None:
                continue
            c = F[a - 1] + D.scale * cyc[0] + 1
            if c < F[b]:
                F[b], arg[b] = c, (a - 1, cyc)
    if F[L] == math.inf:
        return math.inf, []
    out, b = [], L
    while b > 0:
        a, cyc = arg[b]
        out.append(cyc)
        b = a
    return F[L], out[::-1]


# ---------------------------------------------------------------------- chaining
def chain_trips(D: _Data, successors: int, empty_successors: int) -> list[list[int]]:
    """Chains of trips by the min-cost successor matching of the module docstring (time order within each)."""
    n, k = D.n, D.k
    if n == 0:
        return []
    rows, cols, cost, wraps = [np.arange(n)], [np.arange(n)], [D.km[D.dest, D.orig].astype(np.float64) + 0.5], [
        np.ones(n, dtype=bool)]
    for y in range(k):
        line = np.flatnonzero(D.orig == y)
        if len(line) == 0:
            continue
        line = line[np.argsort(D.dep[line], kind="stable")]
        deps = D.dep[line]
        ready = D.arr + np.where(D.dest != y, D.mins[D.dest, y], 0) + D.turn
        p = np.searchsorted(deps, ready, side="left")
        for c in range(successors):
            src = np.flatnonzero(D.dest == y)
            if c >= len(line):
                break
            q = p[src] + c
            rows.append(src)
            cols.append(line[q % len(line)])
            cost.append(np.zeros(len(src)))
            wraps.append(q >= len(line))
        for c in range(empty_successors):
            if c >= len(line):
                break
            src = np.flatnonzero(D.dest != y)
            q = p[src] + c
            rows.append(src)
            cols.append(line[q % len(line)])
            cost.append(D.km[D.dest[src], y].astype(np.float64))
            wraps.append(q >= len(line))
    r, c, w, wr = (np.concatenate(a) for a in (rows, cols, cost, wraps))
    # a wrap arc closes a chain; the identity arc (i alone) is a wrap too; forward arcs need j after i
    w = w + 1.0 + 1e-3 * wr  # no zero weights (scipy drops them); a tie-break against more trains
    order = np.lexsort((w, c, r))
    r, c, w, wr = r[order], c[order], w[order], wr[order]
    keep = np.ones(len(r), dtype=bool)
    keep[1:] = (r[1:] != r[:-1]) | (c[1:] != c[:-1])
    r, c, w, wr = r[keep], c[keep], w[keep], wr[keep]
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import min_weight_full_bipartite_matching

    g = csr_matrix((w, (r, c)), shape=(n, n))
    row_ind, col_ind = min_weight_full_bipartite_matching(g)
    succ = np.empty(n, dtype=np.int64)
    succ[row_ind] = col_ind
    wrap_of = {(int(a), int(b)): bool(x) for a, b, x in zip(r, c, wr)}
    is_wrap = np.array([wrap_of[(i, int(succ[i]))] or D.t_dep[int(succ[i])] <= D.t_dep[i] for i in range(n)])
    head = np.zeros(n, dtype=bool)
    head[succ[is_wrap]] = True
    chains = []
    for h in np.flatnonzero(head):
        ch = [int(h)]
        while not is_wrap[ch[-1]]:
            ch.append(int(succ[ch[-1]]))
        chains.append(ch)
    return chains


# ---------------------------------------------------------------------- re-matching
class _Cycles:
    """The current solution: trip sequences with their cycles and combined costs."""

    def __init__(self, D: _Data, max_segment: int):
        self.D = D
        self.max_segment = max_segment
        self.seqs: list[list[int]] = []
        self.cost: list[float] = []
        self.cyc: list[tuple] = []
        self.cache: dict[tuple, tuple] = {}
        self.part_cache: dict[tuple, tuple] = {}

    def repaired(self, seq) -> tuple[float, list]:
        """``seq`` as one cycle when it is one, else :func:`split_chain` of it (cached)."""
        key = tuple(seq)
        got = self.cache.get(key)
        if got is None:
            whole = segment_cycle(self.D, list(seq)) if len(seq) <= self.max_segment else None
            if whole is not None:
                got = (self.D.scale * whole[0] + 1, [whole])
            else:
                got = split_chain(self.D, list(seq), self.max_segment)
            self.cache[key] = got
        return got

    def parts(self, seq) -> tuple:
        """:func:`_parts` of ``seq``, cached (the empty sequence: a neutral row)."""
        if not seq:
            return (0, 0, 0, 0, 0, 0, _BIG)
        key = tuple(seq)
        got = self.part_cache.get(key)
        if got is None:
            got = self.part_cache[key] = _parts(self.D, seq)
        return got

    def add_chain(self, chain) -> bool:
        """Split ``chain`` into cycles and add them; False when some trip found no cycle."""
        c, cycles = self.repaired(chain)
        if c == math.inf:
            return False
        for cyc in cycles:
            self.seqs.append([t for t in cyc[2] if t >= 0])
            self.cyc.append(cyc)
            self.cost.append(self.D.scale * cyc[0] + 1)
        return True

    def add_lost(self, trip: int) -> None:
        """A trip in no cycle yet: a pseudo-cycle of cost :data:`_LOST` that the re-matching may absorb."""
        self.seqs.append([int(trip)])
        self.cyc.append(None)
        self.cost.append(_LOST)

    def lost(self) -> list[int]:
        return [s[0] for s, c in zip(self.seqs, self.cyc) if c is None]

    def total(self) -> float:
        return float(sum(self.cost))


def _parts(D: _Data, seq):
    """``(first station, last station, first dep, last arr, full km, inner empty km, inner maintenance extra)``.

    The last entry is the least extra km of a maintenance stop at one of
    the sequence's own connections (0: a free stop; :data:`_BIG`: none).
    """
    inner = sum(D.K[D.d[a]][D.o[b]] if D.d[a] != D.o[b] else 0 for a, b in zip(seq, seq[1:]))
    if len(seq) > 1:
        a, b = np.array(seq[:-1]), np.array(seq[1:])
        extra = float(_conn_maint(D, D.arr[a], D.dest[a], D.dep[b], D.orig[b]).min())
    else:
        extra = _BIG
    return (D.o[seq[0]], D.d[seq[-1]], D.t_dep[seq[0]], D.t_arr[seq[-1]], sum(D.t_km[i] for i in seq), inner,
            min(extra, _BIG))


def _conn_maint(D: _Data, arr, x, dep, y):
    """Least extra km of a maintenance stop between an arrival at ``x`` and a departure from ``y`` (arrays)."""
    km, mins = D.km, D.mins
    base = np.where(x != y, km[x, y], 0)
    best = np.full(np.broadcast(arr, x, dep, y).shape, _BIG)
    for h in D.depots:
        t = arr + np.where(x != h, mins[x, h], 0)
        ok = np.where(y == h, dep - t >= max(D.mm, D.turn), dep - (t + D.mm + mins[h, y]) >= D.turn)
        extra = np.where(x != h, km[x, h], 0) + np.where(y != h, km[h, y], 0) - base
        best = np.where(ok, np.minimum(best, extra), best)
    return best


def _end_maint(D: _Data, arr, x, s, dep_first, o_first):
    """Least extra km of a maintenance stop at the start (from ``s = o_first``) or on the way home ``x -> s``."""
    km, mins = D.km, D.mins
    base = np.where(x != s, km[x, s], 0)
    best = np.full(np.broadcast(arr, x, s, dep_first).shape, _BIG)
    t_home = arr + np.where(x != s, mins[x, s], 0)
    for h in D.depots:
        free = (s == h) & ((dep_first >= D.mm) | (D.period - t_home >= D.mm))
        best = np.where(free, 0.0, best)
        t = arr + np.where(x != h, mins[x, h], 0) + D.mm + mins[h, s]
        extra = np.where(x != h, km[x, h], 0) + km[h, s] - base
        best = np.where((s != h) & (t <= D.period), np.minimum(best, extra), best)
    return best


class _Parts:
    """Vectorised summaries of trip sequences (:func:`_parts` columns), ``present`` False for an empty one."""

    def __init__(self, sol: "_Cycles", seqs):
        rows = [sol.parts(q) for q in seqs]
        a = np.array(rows, dtype=np.float64).reshape(len(rows), 7)
        self.first, self.last, self.dep, self.arr = (a[:, i].astype(np.int64) for i in range(4))
        self.full, self.inner, self.maint = a[:, 4], a[:, 5], a[:, 6]
        self.present = np.array([bool(q) for q in seqs])
        self.ok = np.ones(len(seqs), dtype=bool)

    def view(self, axis: int):
        """The same summaries as a row (``axis=0``: shape (1, n)) or a column (``axis=1``: shape (n, 1))."""
        out = object.__new__(_Parts)
        for name in ("first", "last", "dep", "arr", "full", "inner", "maint", "present", "ok"):
            v = getattr(self, name)
            setattr(out, name, v[None, :] if axis == 0 else v[:, None])
        return out


def _join(D: _Data, p: _Parts, q: _Parts) -> _Parts:
    """Summaries of ``p`` followed by ``q`` (broadcast), with the connection's feasibility in ``ok``."""
    km, mins = D.km, D.mins
    both = p.present & q.present
    x, y = p.last, q.first
    conn = np.where(x != y, km[x, y], 0)
    t_ok = q.dep - (p.arr + np.where(x != y, mins[x, y], 0)) >= D.turn
    cm = _conn_maint(D, p.arr, x, q.dep, y)
    out = object.__new__(_Parts)
    out.present = p.present | q.present
    out.first = np.where(p.present, p.first, q.first)
    out.dep = np.where(p.present, p.dep, q.dep)
    out.last = np.where(q.present, q.last, p.last)
    out.arr = np.where(q.present, q.arr, p.arr)
    out.full = p.full + q.full
    out.inner = p.inner + q.inner + np.where(both, conn, 0)
    out.maint = np.minimum(np.minimum(p.maint, q.maint), np.where(both, cm, _BIG))
    out.ok = p.ok & q.ok & (t_ok | ~both)
    return out


def _closed(D: _Data, p: _Parts) -> np.ndarray:
    """Approximate combined-km cost of ``p`` as one cycle from its first origin (:data:`_BIG`: none; 0 if empty)."""
    km, mins = D.km, D.mins
    x, s = p.last, p.first
    leg = np.where(x != s, km[x, s], 0)
    home_ok = p.arr + np.where(x != s, mins[x, s], 0) <= D.period
    maint = np.minimum(p.maint, _end_maint(D, p.arr, x, s, p.dep, s))
    cost = p.inner + leg + maint
    ok = p.ok & home_ok & (maint < _BIG)
    if not D.interval:
        ok &= p.full + cost <= D.lmax
    return np.where(p.present, np.where(ok, cost + 0.5, _BIG), 0.0)


def _rematch(sol: _Cycles, t1: int, t2: int, group: tuple[int, int, int] = (1, 0, 0)) -> int:
    """One re-matching of the window ``[t1, t2)``; returns the number of exchange components kept.

    Every cycle is cut into a head (trips departing before ``t1``), a
    middle and a tail (departing at ``t2`` or later); the frames (head and
    tail, kept together) and the non-empty middles are re-paired by one
    rectangular assignment whose entries are the approximate cost
    (:func:`_closed`: the empty km of the parts, of the joins and of the way
    home, one maintenance stop's least extra km, a small cost per train) of
    the frame with the middle minus that of the frame alone; a middle may
    also stay alone (a new cycle). With ``t2`` past the period this is a
    tail exchange at one cut time. ``group = (g, i, salt)``: only the
    cycles whose first trip ``f`` has ``(f * 2654435761 + salt) mod g = i``
    take part (bounds the assignment's size).
    """
    from scipy.optimize import linear_sum_assignment

    D = sol.D
    frames, mids, f_of, m_of = [], [], [], []
    g, gi, salt = group
    for z, seq in enumerate(sol.seqs):
        if g > 1 and (seq[0] * 2654435761 + salt) % g != gi:
            continue
        p = next((q for q, t in enumerate(seq) if D.t_dep[t] >= t1), len(seq))
        r = next((q for q, t in enumerate(seq) if D.t_dep[t] >= t2), len(seq))
        if r > p:
            mids.append(seq[p:r])
            m_of.append(z)
        if p > 0 or r < len(seq):
            frames.append((seq[:p], seq[r:]))
            f_of.append(z)
    nm, nf = len(mids), len(frames)
    if nm == 0 or nf == 0:
        return 0
    lost = np.array([c is None for c in sol.cyc])
    heads, tails, mid = _Parts(sol, [f[0] for f in frames]), _Parts(sol, [f[1] for f in frames]), _Parts(sol, mids)
    f_lost, m_lost = lost[f_of], lost[m_of]
    frame_alone = _closed(D, _join(D, heads, tails))
    frame_alone = np.where(f_lost, _BIG, frame_alone)
    mid_alone = np.where(m_lost, _BIG, _closed(D, mid))
    with_mid = _closed(D, _join(D, _join(D, heads.view(0), mid.view(1)), tails.view(0)))
    mat = np.full((nm, nf + nm), _BIG)
    mat[:, :nf] = np.where(with_mid < _BIG, with_mid - frame_alone[None, :], _BIG)
    mat[np.arange(nm), nf + np.arange(nm)] = mid_alone
    rows, cols = linear_sum_assignment(mat)
    parent = list(range(len(sol.seqs)))

    def find(u):
        while parent[u] != u:
            parent[u] = parent[parent[u]]
            u = parent[u]
        return u

    new = []  # (old cycles, seq)
    used_f = set()
    for r, c in zip(rows, cols):
        if c < nf:
            used_f.add(int(c))
            a, b = f_of[c], m_of[r]
            new.append(((a, b), frames[c][0] + mids[r] + frames[c][1]))
            parent[find(a)] = find(b)
        else:
            new.append(((m_of[r],), mids[r]))
    for c in range(nf):
        if c not in used_f:
            new.append(((f_of[c],), frames[c][0] + frames[c][1]))
    groups: dict[int, list] = {}
    for olds, seq in new:
        groups.setdefault(find(olds[0]), []).append(seq)
    members: dict[int, set] = {}
    for z in range(len(sol.seqs)):
        members.setdefault(find(z), set()).add(z)
    kept = 0
    drop: set[int] = set()
    add: list = []
    for root, seqs in groups.items():
        olds = members[root]
        if sorted(map(tuple, seqs)) == sorted(tuple(sol.seqs[z]) for z in olds):
            continue
        old_cost = sum(sol.cost[z] for z in olds)
        new_cost, cycles = 0.0, []
        for seq in seqs:
            c, cyc = sol.repaired(seq)
            new_cost += c
            cycles += cyc
            if new_cost >= old_cost:
                break
        if new_cost < old_cost:
            kept += 1
            drop |= olds
            add += cycles
    if kept:
        keep = [z for z in range(len(sol.seqs)) if z not in drop]
        sol.seqs = [sol.seqs[z] for z in keep] + [[t for t in cyc[2] if t >= 0] for cyc in add]
        sol.cyc = [sol.cyc[z] for z in keep] + list(add)
        sol.cost = [sol.cost[z] for z in keep] + [D.scale * cyc[0] + 1 for cyc in add]
    return kept


# ---------------------------------------------------------------------- the heuristic
def construct_plan(instance: Instance, *, seed: int = 0, options: ConstructOptions | None = None,
                   **overrides) -> ConstructResult:
    """A complete plan by chaining, repair and re-matching (see the module docstring).

    Parameters
    ----------
    instance : Instance
        Either maintenance rule, any number of maintenance stations.
    seed : int
        Orders the re-matching's cut times; the same seed gives the same
        plan whenever the time budget does not bind.
    options : ConstructOptions, optional
    **overrides
        Fields of :class:`ConstructOptions` (an unknown name raises
        ValueError listing the valid ones).

    Returns
    -------
    ConstructResult
        Cycles that the validator passed; ``complete`` False only when some
        trip is in no cycle that the heuristic or the single-trip fallback
        could build.

    Examples
    --------
    >>> from rsbench.instances.generator import generate_sized
    >>> from rsbench.formulations.validate import validate
    >>> inst = generate_sized(40, 5, seed=3)
    >>> res = construct_plan(inst, time_limit=5)
    >>> rep = validate(res.plan(inst.timetable), inst.timetable, inst.params)
    >>> rep.complete, rep.empty_km == res.empty_km
    (True, True)
    >>> construct_plan(inst, successor=3)
    Traceback (most recent call last):
    ...
    ValueError: unknown option(s) successor; valid: time_limit, successors, empty_successors, cut_minutes, rounds, max_segment
    """
    opts = make_options(ConstructOptions, options, overrides)
    if not isinstance(instance, Instance):
        raise TypeError(f"instance: expected an Instance, got {type(instance).__name__}")
    t0 = time.perf_counter()
    D = _Data(instance)
    log: list[dict] = []
    chains = chain_trips(D, opts.successors, opts.empty_successors)
    sol = _Cycles(D, opts.max_segment)
    for ch in chains:
        if not sol.add_chain(ch):
            for t in ch:  # each trip alone, or lost until the re-matching or the fallback takes it
                if not sol.add_chain([t]):
                    sol.add_lost(t)
    log.append({"phase": "chain", "seconds": round(time.perf_counter() - t0, 3), "chains": len(chains),
                "cycles": len(sol.seqs), "cost": sol.total()})
    rng = np.random.default_rng(seed)
    cuts = [(t1, min(t1 + w, D.period + 1)) for w in WINDOWS + (D.period + 1,)
            for t1 in range(opts.cut_minutes, D.period, opts.cut_minutes)]
    cuts = sorted(set(cuts))
    for sweep in range(opts.rounds):
        if time.perf_counter() - t0 >= opts.time_limit or len(cuts) == 0:
            break
        kept = 0
        for z in rng.permutation(len(cuts)):
            if time.perf_counter() - t0 >= opts.time_limit:
                break
            g = max(1, math.ceil(len(sol.seqs) * math.sqrt(2.0 / MAX_ENTRIES)))
            salt = int(rng.integers(1 << 30))
            for gi in range(g):
                if time.perf_counter() - t0 >= opts.time_limit:
                    break
                kept += _rematch(sol, *cuts[z], group=(g, gi, salt))
        log.append({"phase": f"rematch-{sweep}", "seconds": round(time.perf_counter() - t0, 3), "kept": kept,
                    "cycles": len(sol.seqs), "cost": sol.total()})
        if kept == 0:
            break
    _insert_lost(sol)
    rows = [(cyc[1], cyc[2], cyc[3]) for cyc in sol.cyc if cyc is not None]
    rows, complete = _checked(instance, rows, sol.lost())
    plan_rows = CyclePool.from_cycles(instance.timetable, 2, rows) if rows else None
    empty = int(plan_rows.empty_km.sum()) if plan_rows is not None else 0
    log.append({"phase": "validate", "seconds": round(time.perf_counter() - t0, 3), "cycles": len(rows)})
    return ConstructResult(rows, complete, empty, len(rows), time.perf_counter() - t0, log)


def _insert_lost(sol: _Cycles) -> None:
    """Each trip still in no cycle joins the cycle where it costs least (by time order; :meth:`_Cycles.repaired`)."""
    D = sol.D
    for z in [z for z, c in enumerate(sol.cyc) if c is None]:
        t = sol.seqs[z][0]
        best = None
        for y, (seq, cyc) in enumerate(zip(sol.seqs, sol.cyc)):
            if cyc is None:
                continue
            merged = sorted(seq + [t], key=lambda u: (D.t_dep[u], u))
            c, cycles = sol.repaired(merged)
            if c < math.inf and (best is None or c - sol.cost[y] < best[0]):
                best = (c - sol.cost[y], y, merged, c, cycles)
        if best is None:
            continue
        _, y, merged, c, cycles = best
        # the cycle y becomes the repaired merged sequence (one or more cycles); the pseudo-cycle z is emptied
        sol.seqs[y], sol.cyc[y], sol.cost[y] = [u for u in cycles[0][2] if u >= 0], cycles[0], D.scale * cycles[0][0] + 1
        for cyc in cycles[1:]:
            sol.seqs.append([u for u in cyc[2] if u >= 0])
            sol.cyc.append(cyc)
            sol.cost.append(D.scale * cyc[0] + 1)
        sol.seqs[z], sol.cost[z] = [], 0.0
    keep = [z for z, q in enumerate(sol.seqs) if q]
    sol.seqs, sol.cyc, sol.cost = [sol.seqs[z] for z in keep], [sol.cyc[z] for z in keep], [sol.cost[z] for z in keep]


def price_cover(net, single, used, threads: int = 1, more=None):
    """Columns that cover every trip not in ``used`` (bool mask), or None when that fails.

    Each such trip goes alone in its cheapest single-trip cycle ``single[t]``
    (:func:`~rsbench.solvers.pricing.single_trip_columns`). A trip without
    one (for example one arriving too late to return empty before the end
    of the period) gets the cycle of least empty km that covers the most
    such trips among the uncovered ones: pricing with duals ``2 l_max + 1``
    on them and -1 on the other uncovered trips, repeated while it finds
    one (and while ``more()`` is true).
    """
    from .pricing import price

    used = np.array(used, dtype=bool)
    need = np.array([c is None for c in single]) & ~used
    multi: list = []
    big = 2.0 * net.l_max + 1
    while need.any() and (more is None or more()):
        pi = np.where(need, big, -1.0)
        res = price(net, pi, allowed=~used, max_columns=max(50, int(need.sum())), threads=threads)
        took = 0
        for c in res.columns:
            tr = list(c.trips)
            if used[tr].any() or not need[tr].any():
                continue
            multi.append(c)
            used[tr] = True
            need[tr] = False
            took += 1
        if took == 0:
            break
    if need.any():
        return None
    return multi + [c for t, c in enumerate(single) if c is not None and not used[t]]


def _checked(instance: Instance, rows, lost):
    """Keep the cycles the validator passes; cover their trips otherwise, and ``lost``, by :func:`price_cover`.

    When that fails, the cycles with a trip that could precede or follow a
    trip still uncovered are released too, and covered again the same way.
    Without a pricing network (rule "once" with several maintenance
    stations) those trips stay uncovered.
    """
    from ..formulations.validate import validate
    from .pricing import PricingNetwork, check_maintenance_rule, single_trip_columns

    tt = instance.timetable
    bad: set = set()
    if rows:
        rep = validate(CyclePool.from_cycles(tt, 2, rows).to_plan(range(len(rows))), tt, instance.params)
        bad = set(rep.cycle_errors)
    good = [r for z, r in enumerate(rows) if z not in bad]
    covered = np.zeros(tt.n_trips, dtype=bool)
    for r in good:
        covered[[t for t in r[1] if t >= 0]] = True
    if not covered.all():
        try:
            check_maintenance_rule(instance.params)
        except ValueError:
            return good, False
        net = PricingNetwork.from_instance(instance)
        single = single_trip_columns(net)
        cols = price_cover(net, single, covered)
        if cols is None:  # release the cycles next to the uncovered trips
            D = _Data(instance)
            rest = np.flatnonzero(~covered)
            near = [any(D.conn_ok(i, t) or D.conn_ok(t, i) for t in rest for i in r[1] if i >= 0) for r in good]
            kept = [r for r, x in zip(good, near) if not x]
            mask = np.zeros(tt.n_trips, dtype=bool)
            for r in kept:
                mask[[t for t in r[1] if t >= 0]] = True
            cols = price_cover(net, single, mask)
            if cols is not None:
                good, covered = kept, mask
        good += [(c.start, c.legs, c.stops) for c in cols or ()]
        covered[[t for c in cols or () for t in c.trips]] = True
    return good, bool(covered.all())
