r"""Near-optimal complete plans from the time-space model: an integral flow, decomposed into cycles.

:mod:`rsbench.formulations.timespace` states every complete plan as a flow
in a two-layer time-space network with one copy per home station
(``homes=True``). In that model every path of commodity ``s`` from ``(s, 0,
layer 0)`` to ``(s, P, layer 1)`` is a cycle from ``s`` with its
maintenance stop, except for two rules the network does not see: the
cycle's own km limit (rule ``"once"``: the LP has only the aggregate row
:math:`\sum_i km_i + \sum_a e_a x_a \le l_{max} \sum_s x_{wrap(s)}`; rule
``"interval"``: none) and the turnaround. This module

1. solves the homes model's LP (HiGHS interior point; its Lagrangian
   bound ``L`` is valid at any duals) and then MIPs over parts of it
   (integer arc flows, trip arcs binary; time-limited, seeded with
   ``random_seed``): over the LP's support plus the arcs of a start plan's
   flow (the construction heuristic's, :func:`plan_flow`), and over the
   arcs whose reduced cost is below the gap, whose dual bound is then valid
   for the whole model (:func:`_mip_flow`); the bound holds for the empty
   km of every complete plan (with ``fleet``: of every plan with that many
   trains);
2. decomposes each commodity's integral circulation into paths, one per
   unit of its wrap arc (the network without wrap arcs is acyclic: every
   arc goes forward in time or from layer 0 to layer 1), and re-pairs the
   paths at shared station nodes to meet each cycle's ``l_max``: at a node
   ``v`` that paths ``p`` and ``q`` of one commodity both pass, exchanging
   their tails keeps both time-valid (both are at ``v`` at ``v``'s time and
   layer), so a tail exchange is taken when it lowers the total excess
   :math:`\sum_p \max(0, km_p - l_{max})`;
3. reads each path as a cycle: its start is the home ``s``, its legs the
   trips of its :data:`~rsbench.formulations.timespace.TRIP` arcs and the
   empty legs of its arcs' metadata, its maintenance stops where the arcs'
   ``maint`` bits put them;
4. repairs what the validator still rejects: the trips of such a cycle are
   re-split into cycles by the construction heuristic's exact DP
   (:func:`~rsbench.solvers.construct.split_chain`, least ``(N+1) E + T``),
   and trips still uncovered go to single-trip or priced cycles
   (:func:`~rsbench.solvers.construct.price_cover`), so the plan is complete
   whenever the instance is serviceable.

The homes model has ``K`` copies of the network (1.1 M arcs on 13 hubs,
whose LP HiGHS does not finish in 900 s). ``network="groups"`` (one copy
for each maintenance station's home, one for all other homes) and
``"one"`` (the one-commodity network) relax it, so their LP and MIP bounds
are valid too; ``"auto"`` takes the largest of the three within
``max_arcs``. A path of their integral flow may end at another station
than its start (within its group), and in the one-commodity network a
unit may wrap on through several periods; so

5. the flow is cut into one-period paths (one per unit of each wrap arc),
   re-paired at shared station nodes so that most end at their start
   (:func:`rehome_paths`: per node, the pairing of heads and tails that
   closes most paths, then least excess over ``l_max``), and each path
   still open is closed by an empty leg home (:func:`close_path`) where the
   validator accepts it; rejected cycles are re-split, and trips no split
   covers are planned together by the construction heuristic
   (:func:`_rebuild`);
6. a MIP over the homes model restricted to the arcs of the decoded plan,
   the start plan and the flow's paths (in every copy), plus the empty
   legs home after each path's trips (:func:`home_flow`), started from
   the better of the two plans, re-homes the flow's stretches; the best
   validated plan of the decoded one, the start and this MIP's is returned
   (``info.source``);
7. (every network) the decoded plan, and the plan returned where it is
   another one, are polished by the construction heuristic's re-matching
   (:func:`polish_rows`: tail exchanges at cut times and pieces of the day
   moved between trains, each taken only where it lowers the empty km or
   the trains); trips a repair could not cover are absorbed by the same
   re-matching. ``info.decode_km`` has the empty km after each step.

Every plan returned has passed :func:`rsbench.formulations.validate.validate`.
When nothing was repaired the plan's empty km is the MIP flow's cost; a
repair may add empty km and trains (then a plan asked for ``fleet`` trains
may have more: ``info.fleet_met`` says so).

The network has one path that is no cycle: a train maintained at a
maintenance station at stop 0 that stands there to the end of the period
(no trip). It costs nothing, so the fleet row ``= m`` is met in the model
by plans of at most ``m`` cycles; the bound is still valid for plans of
exactly ``m`` trains (it relaxes them), but above the fleet that the
empty km need, the plan has fewer trains than asked (``fleet_met`` False).
The same path makes the aggregate km row weak (it adds ``l_max`` of
capacity for free).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace

import numpy as np

from ..formulations.pool import CyclePool, encode_empty
from ..formulations.timespace import TRIP, WAIT, WRAP, timespace_lp
from ..instances.args import fraction, one_of, optional_whole, seconds, whole
from ..instances.model import Instance
from .options import Options, make_options

__all__ = ["FlowPlanOptions", "FlowPlanInfo", "flow_plan", "flow_network", "decompose_flow", "decompose_open",
           "rehome_paths", "wrap_stations", "path_cycle", "close_path", "plan_flow", "polish_rows", "rows_empty_km"]

FLEET_ROWS = ("eq", "le")
NETWORKS = ("auto", "homes", "groups", "one")
#: decompositions of a flow at most, while a path stays above l_max (:func:`decompose_flow`)
DECOMPOSE_TRIES = 50
#: seconds of the construction heuristic over the trips a repair could not re-split (:func:`_rebuild`)
REBUILD_SECONDS = 10.0
#: LP flow above which an arc joins the support MIP
SUPPORT = 0.05
#: the reduced-cost window MIP runs only over at most this share of the arcs (or below :data:`WINDOW_SMALL` arcs)
WINDOW_SHARE = 0.5
WINDOW_SMALL = 20_000
#: seconds and sweeps at most of the re-matching of a decoded plan (:func:`polish_rows`)
POLISH_SECONDS = 30.0
POLISH_ROUNDS = 20
#: seconds at most of the re-matching that absorbs the trips a repair could not cover (:func:`_repair`)
REPAIR_SECONDS = 10.0


@dataclass(frozen=True)
class FlowPlanOptions(Options):
    """Options of :func:`flow_plan` (defaults written once; checked on construction).

    Attributes
    ----------
    time_limit : float
        Wall seconds for the LP and the MIPs (building the model and
        decoding come on top; they take seconds).
    threads : int
        HiGHS threads.
    fleet : int or None
        Plans of exactly ``fleet`` trains (``fleet_row="eq"``) or at most
        that many (``"le"``); None: no fleet row.
    fleet_row : {"eq", "le"}
    mip_rel_gap : float
        HiGHS ``mip_rel_gap``: the MIP stops at this relative gap (0: proves
        the flow optimum; the objective is whole km, so an absolute gap
        below 1 is set too).
    lp_share : float
        Share of the time left after the construction that the LP may
        spend; stopped there, its duals still give a valid bound (the
        Lagrangian bound at any duals) and its flow the MIP's support.
    support_share : float
        Share of the time left after the LP that the MIP over the LP's
        support may spend (:func:`_mip_flow`, step 2).
    construct_share : float
        Share of ``time_limit`` for the construction heuristic
        (:func:`~rsbench.solvers.construct.construct_plan`), whose plan,
        as a flow (:func:`plan_flow`), starts both MIPs (0: no start; a
        plan without the fleet asked for is not used).
    network : {"auto", "homes", "groups", "one"}
        The time-space network of the model: one copy per home station
        (:func:`~rsbench.formulations.timespace.by_home`: every path is a
        cycle), one copy for each maintenance station's home and one for
        all other homes (:func:`~rsbench.formulations.timespace.by_groups`),
        or the one-commodity network; the smaller ones relax ``"homes"``
        (their bound is valid) and their paths are re-paired and closed to
        go home (:func:`rehome_paths`, :func:`close_path`). ``"auto"``:
        the first of homes, groups, one with at most ``max_arcs`` arcs.
    max_arcs : int
        The arc budget of ``network="auto"`` (the one-commodity network is
        taken whatever its size).
    home_share : float
        Outside the homes network: the share of ``time_limit`` kept for the
        MIP over the homes model restricted to the arcs of the decoded
        plan, the start plan and the open paths (:func:`home_flow`); seeded
        re-decompositions of the flow (each re-paired) run until then.
    polish_seconds : float
        Seconds at most of the re-matching of the decoded plan and of the
        plan returned (:func:`polish_rows`: tail exchanges and moved pieces
        between cycles, taken only where they lower the empty km or the
        trains; 0: none). It comes on top of ``time_limit`` for the plan
        returned; outside the homes network the decoded plan's comes out of
        the homes MIP's time.
    """

    time_limit: float = 60.0
    threads: int = 1
    fleet: int | None = None
    fleet_row: str = "eq"
    mip_rel_gap: float = 0.0
    support_share: float = 0.5
    lp_share: float = 0.7
    construct_share: float = 0.1
    network: str = "auto"
    max_arcs: int = 250_000
    home_share: float = 0.2
    polish_seconds: float = POLISH_SECONDS

    def __post_init__(self):
        seconds(self.time_limit, "time_limit", hint="the MIP")
        whole(self.threads, "threads", 1)
        optional_whole(self.fleet, "fleet", 1)
        one_of(self.fleet_row, "fleet_row", FLEET_ROWS)
        fraction(self.mip_rel_gap, "mip_rel_gap")
        fraction(self.support_share, "support_share", lo_open=True, hi_open=False)
        fraction(self.lp_share, "lp_share", lo_open=True, hi_open=False)
        fraction(self.construct_share, "construct_share")
        one_of(self.network, "network", NETWORKS)
        whole(self.max_arcs, "max_arcs", 1)
        fraction(self.home_share, "home_share")
        if not (isinstance(self.polish_seconds, (int, float)) and not isinstance(self.polish_seconds, bool)
                and math.isfinite(self.polish_seconds) and self.polish_seconds >= 0):
            raise ValueError(f"polish_seconds: expected finite seconds >= 0 (0: no re-matching), "
                             f"got {self.polish_seconds!r}")


@dataclass(frozen=True)
class FlowPlanInfo:
    """What :func:`flow_plan` did.

    Attributes
    ----------
    status : str
        The MIP's HiGHS model status (``"Optimal"``, ``"Time limit reached"``,
        ``"Infeasible"``, ...).
    bound : int
        A lower bound on the empty km of every complete plan (with
        ``fleet``: of every plan with that fleet): ``ceil`` of the MIP's dual
        bound, 0 when it has none.
    flow_km : int or None
        Empty km of the MIP's integral flow (None without one).
    empty_km, trains : int or None
        The returned plan's, as the validator counts them (None without a plan).
    gap : float or None
        ``(empty_km - bound) / empty_km`` (0 when both are 0).
    fleet_met : bool
        The plan has the fleet asked for (always True without ``fleet``).
    paths, over_limit, exchanges, repaired : int
        Paths of the flow, paths above ``l_max`` before the tail exchanges,
        exchanges made, and cycles the validator rejected (their trips
        re-split); ``added`` trips covered by the completion.
    seconds, mip_seconds : float
        The whole call; the MIP alone.
    arcs, rows : int
        Size of the MIP.
    log : list of dict
        The phases with their seconds.
    cycles : list
        The plan's cycles as ``(start, leg codes, maintenance stops)``
        (pool leg codes, :func:`~rsbench.formulations.pool.encode_empty`).
    network : str
        The network of the model (``"homes"``, ``"groups"`` or ``"one"``).
    open_paths, closed : int
        Paths that end away from their start after the re-pairing
        (:func:`rehome_paths`; 0 in the homes network), and of those the
        ones closed by an empty leg home that the validator accepted
        (:func:`close_path`); the others were re-split.
    source : str
        ``"flow"``, or ``"start"`` where the start plan (the construction
        heuristic's, or ``start``) was kept because the decoded flow of a
        smaller network cost more (never in the homes network), or
        ``"home-mip"`` (:func:`home_flow`'s plan).
    decode_km : dict
        Empty km after each step of the decoding: ``"flow"`` (the MIP's
        flow), ``"closed"`` (its paths as cycles, the open ones closed by
        an empty leg home), ``"repaired"`` (rejected cycles re-split, every
        trip covered), ``"polished"`` (after :func:`polish_rows`), and
        outside the homes network the candidates ``"start"``,
        ``"home-mip"`` and the chosen one's ``"<source>-polished"``.
    """

    status: str
    bound: int
    flow_km: int | None
    empty_km: int | None
    trains: int | None
    gap: float | None
    fleet_met: bool
    paths: int
    over_limit: int
    exchanges: int
    repaired: int
    added: int
    seconds: float
    mip_seconds: float
    arcs: int
    rows: int
    log: list = field(default_factory=list, repr=False)
    cycles: list = field(default_factory=list, repr=False)
    network: str = "homes"
    open_paths: int = 0
    closed: int = 0
    source: str = "flow"
    decode_km: dict = field(default_factory=dict)


def _path_km(g, tkm: np.ndarray, arcs: list[int]) -> int:
    """Full + empty km of the arcs ``arcs``."""
    a = np.asarray(arcs, dtype=np.int64)
    t = g.trip[a]
    return int(g.cost[a].sum() + tkm[t[t >= 0]].sum())


def decompose_flow(g, x: np.ndarray, tkm: np.ndarray, l_max: int | None, *, seed: int | None = None,
                   tries: int = 1) -> tuple[list[list[int]], dict]:
    """Paths (arc lists, each from a wrap arc's head to its tail) of the integral flow ``x`` on ``g``.

    Each unit of a wrap arc's flow becomes one path: from the wrap arc's
    head, follow any out-arc with flow left (the lowest index first) until
    the wrap arc's tail; flow conservation and acyclicity without wrap arcs
    make every walk end there and use every unit exactly once. With
    ``l_max`` (rule ``"once"``), tail exchanges at shared station nodes then
    lower the total excess over ``l_max`` (module docstring, step 2), best
    exchange first, until none lowers it. While some path stays above
    ``l_max``, up to ``tries - 1`` more decompositions follow the out-arcs
    in a seeded random order (``seed``); the one of least excess is kept.
    Returns the paths (wrap arcs not included) and counts
    ``{"over_limit", "exchanges", "excess", "tries"}``.
    """
    best = None
    rng = np.random.default_rng(seed)
    for r in range(max(1, int(tries))):
        paths, counts = _decompose(g, x, tkm, l_max, rng if r > 0 else None)
        counts["tries"] = r + 1
        if best is None or counts["excess"] < best[1]["excess"]:
            best = (paths, counts)
        if l_max is None or best[1]["excess"] == 0:
            break
    return best


def _decompose(g, x, tkm, l_max, rng):
    """One decomposition of :func:`decompose_flow` (out-arcs in index order, or shuffled by ``rng``)."""
    paths, _, _ = _walk(g, x, rng)
    counts = {"over_limit": 0, "exchanges": 0, "excess": 0}
    if l_max is not None:
        counts["over_limit"] = sum(_path_km(g, tkm, p) > l_max for p in paths)
        counts["exchanges"] = _exchange_tails(g, tkm, paths, int(l_max))
        counts["excess"] = sum(max(0, _path_km(g, tkm, p) - int(l_max)) for p in paths)
    return paths, counts


def _walk(g, x, rng):
    """The integral flow ``x`` as paths, one per unit of each wrap arc, each to the first wrap arc's tail it meets.

    Returns ``(paths, wrap arc of each path's start, end node of each path)``.
    In the homes network the only wrap tail a path of a copy reaches is its
    own wrap arc's; in the smaller networks it may be another station's.
    """
    x = np.rint(np.asarray(x, dtype=np.float64)).astype(np.int64)
    use = np.flatnonzero(x > 0)
    left = {int(a): int(x[a]) for a in use}
    order = use[np.argsort(g.tail[use], kind="stable")]
    out: dict[int, list[int]] = {}
    for a in order:
        if g.kind[a] != WRAP:
            out.setdefault(int(g.tail[a]), []).append(int(a))
    if rng is not None:
        for v in sorted(out):
            if len(out[v]) > 1:
                out[v] = [out[v][i] for i in rng.permutation(len(out[v]))]
    ends = {int(v) for v in g.tail[g.kind == WRAP]}
    paths: list[list[int]] = []
    wraps: list[int] = []
    last: list[int] = []
    for w in use[g.kind[use] == WRAP]:
        w = int(w)
        for _ in range(int(x[w])):
            v, arcs = int(g.head[w]), []
            while v not in ends:
                nxt = out.get(v)
                while nxt and left[nxt[0]] == 0:
                    nxt.pop(0)
                if not nxt:
                    raise RuntimeError(f"decompose_flow: the flow is not balanced at node {v}")
                a = nxt[0]
                left[a] -= 1
                arcs.append(a)
                v = int(g.head[a])
            paths.append(arcs)
            wraps.append(w)
            last.append(v)
    return paths, wraps, last


def wrap_stations(g, base) -> np.ndarray:
    """The station of each wrap arc of ``g`` (``base`` or its copies, :func:`flow_network`); -1 on other arcs.

    The wrap arc of station ``s`` ends at ``(s, 0, layer 0)``, the node
    ``offset_s`` of its copy; ``base``'s wrap arcs are added station by station.
    """
    bw = np.flatnonzero(base.kind == WRAP)
    heads = base.head[bw]  # offset_s, increasing in s
    out = np.full(g.n_arcs, -1, dtype=np.int64)
    w = np.flatnonzero(g.kind == WRAP)
    local = g.head[w] % base.n_nodes
    k = np.searchsorted(heads, local)
    if (k >= len(heads)).any() or (heads[np.minimum(k, len(heads) - 1)] != local).any():
        raise ValueError("wrap_stations: g is no copy of base")
    out[w] = k
    return out


def decompose_open(g, x: np.ndarray, tkm: np.ndarray, l_max: int | None, stations: np.ndarray, *,
                   seed: int | None = None, tries: int = 1, deadline: float | None = None):
    """Paths of the integral flow ``x`` of a network whose paths may end away from their start, re-paired to go home.

    The flow is cut into one-period paths (:func:`decompose_flow`'s walk,
    one per unit of each wrap arc, ending at the first period end it
    reaches: in the one-commodity network a unit may wrap on through
    several periods, each period is one path); ``stations`` (from
    :func:`wrap_stations`) names each path's start and end station; then
    :func:`rehome_paths` re-pairs them. While some path stays open or
    above ``l_max``, up to ``tries - 1`` more decompositions follow the
    out-arcs in a seeded random order (none after ``deadline``, a
    ``time.perf_counter()`` value); the least ``(open, excess)`` is kept.
    Returns ``(paths, starts, ends, counts)`` with counts ``{"over_limit",
    "exchanges", "excess", "open_before", "open", "tries", "tried"}``
    (``tries``: the kept decomposition's number, ``tried``: how many ran).
    """
    end_station = {int(g.tail[w]): int(stations[w]) for w in np.flatnonzero(g.kind == WRAP)}
    best = None
    rng = np.random.default_rng(seed)
    for r in range(max(1, int(tries))):
        paths, wraps, last = _walk(g, x, rng if r > 0 else None)
        starts = [int(stations[w]) for w in wraps]
        ends = [end_station[v] for v in last]
        counts = {"over_limit": 0 if l_max is None else sum(_path_km(g, tkm, p) > l_max for p in paths),
                  "open_before": sum(a != b for a, b in zip(starts, ends))}
        counts["exchanges"] = rehome_paths(g, tkm, paths, starts, ends, l_max)
        counts["open"] = sum(a != b for a, b in zip(starts, ends))
        counts["excess"] = 0 if l_max is None else sum(max(0, _path_km(g, tkm, p) - int(l_max)) for p in paths)
        counts["tries"] = r + 1
        key = (counts["open"], counts["excess"])
        if best is None or key < best[0]:
            best = (key, paths, starts, ends, counts)
        if best[0] == (0, 0) or (deadline is not None and time.perf_counter() >= deadline):
            break
    best[4]["tried"] = r + 1
    return best[1:]


def rehome_paths(g, tkm: np.ndarray, paths: list[list[int]], starts: list[int], ends: list[int],
                 l_max: int | None, *, sweeps: int = 20) -> int:
    r"""Re-pair the paths at shared nodes so that most end at their start, then least excess over ``l_max`` (in place).

    At a node ``v`` that the paths ``Z`` pass (at the same time and layer,
    so that any re-pairing of their heads (before ``v``) with their tails
    (from ``v``) keeps every path time-valid), the pairing that closes most
    paths closes :math:`\sum_s \min(H_s, T_s)` of them (``H_s`` heads that
    start at ``s``, ``T_s`` tails that end at ``s``): per station the heads
    of least km before ``v`` meet the tails of least km after ``v``, paired
    in opposite order of km (for a convex excess :math:`\max(0, km - l_{max})`
    the opposite order minimises the sum); the heads and tails left are
    paired the same way. It is taken where it lowers ``(open paths, total
    excess)`` at ``v``; sweeps over the nodes (in index order) repeat until
    none does, at most ``sweeps`` times. ``ends`` is updated; returns the
    number of re-pairings made.
    """
    lim = math.inf if l_max is None else int(l_max)
    excess = lambda km: 0 if km <= lim else km - lim  # noqa: E731
    step_km = lambda p: (g.cost[p] + np.where(g.trip[p] >= 0, tkm[np.maximum(g.trip[p], 0)], 0)) \
        if len(p) else np.zeros(0, dtype=np.int64)  # noqa: E731
    pre = [np.concatenate([[0], np.cumsum(step_km(np.asarray(p, dtype=np.int64)))]).astype(np.int64).tolist()
           for p in paths]
    where: dict[int, dict[int, int]] = {}
    tails_of = [g.tail[np.asarray(p, dtype=np.int64)].tolist() for p in paths]

    def index(z):
        for k, v in enumerate(tails_of[z]):
            if k > 0:  # position 0 is the start node: every path there starts at the same station
                where.setdefault(v, {})[z] = k

    def unindex(z):
        for k, v in enumerate(tails_of[z]):
            if k > 0:
                where[v].pop(z, None)

    for z in range(len(paths)):
        index(z)
    done = 0
    for _ in range(max(1, int(sweeps))):
        changed = False
        for v in sorted(where):
            at = where[v]
            if len(at) < 2:
                continue
            zs = sorted(at)
            head = {z: pre[z][at[z]] for z in zs}
            tail = {z: pre[z][-1] - pre[z][at[z]] for z in zs}
            cur = (sum(starts[z] != ends[z] for z in zs), sum(excess(pre[z][-1]) for z in zs))
            pair = _best_pairing(zs, starts, ends, head, tail)
            new = (sum(starts[z] != ends[pair[z]] for z in zs), sum(excess(head[z] + tail[pair[z]]) for z in zs))
            if new >= cur:
                continue
            pos = dict(at)
            for z in zs:
                unindex(z)
            np_ = {z: paths[z][:pos[z]] + paths[pair[z]][pos[pair[z]]:] for z in zs}
            ne = {z: ends[pair[z]] for z in zs}
            npre = {z: pre[z][:pos[z] + 1] + [head[z] + c - pre[pair[z]][pos[pair[z]]]
                                                for c in pre[pair[z]][pos[pair[z]] + 1:]] for z in zs}
            nt = {z: tails_of[z][:pos[z]] + tails_of[pair[z]][pos[pair[z]]:] for z in zs}
            for z in zs:
                paths[z], ends[z], pre[z], tails_of[z] = np_[z], ne[z], npre[z], nt[z]
                index(z)
            done += 1
            changed = True
        if not changed:
            break
    return done


def _best_pairing(zs, starts, ends, head, tail) -> dict:
    """Head of path ``z`` -> the path whose tail it takes: most closed, then opposite order of km (:func:`rehome_paths`)."""
    by_start: dict[int, list[int]] = {}
    by_end: dict[int, list[int]] = {}
    for z in zs:
        by_start.setdefault(starts[z], []).append(z)
        by_end.setdefault(ends[z], []).append(z)
    pair: dict[int, int] = {}
    rest_h, rest_t = [], []
    for s in sorted(set(by_start) | set(by_end)):
        hs = sorted(by_start.get(s, []), key=lambda z: (head[z], z))
        ts = sorted(by_end.get(s, []), key=lambda z: (tail[z], z))
        m = min(len(hs), len(ts))
        for a, b in zip(reversed(hs[:m]), ts[:m]):  # longest head with the shortest tail
            pair[a] = b
        rest_h += hs[m:]
        rest_t += ts[m:]
    rest_h.sort(key=lambda z: (-head[z], z))
    rest_t.sort(key=lambda z: (tail[z], z))
    for a, b in zip(rest_h, rest_t):
        pair[a] = b
    return pair


def _exchange_tails(g, tkm: np.ndarray, paths: list[list[int]], l_max: int) -> int:
    """Tail exchanges at shared nodes that lower the total excess over ``l_max`` (in place); their number."""
    step = [g.cost[np.asarray(p, dtype=np.int64)] + np.where(g.trip[p] >= 0, tkm[np.maximum(g.trip[p], 0)], 0)
            if p else np.zeros(0, dtype=np.int64) for p in paths]
    pre = [np.concatenate([[0], np.cumsum(s)]).astype(np.int64) for s in step]  # km before position k
    where: dict[int, dict[int, int]] = {}  # node -> {path: position of the arc leaving it}

    def index(z):
        for k, a in enumerate(paths[z]):
            where.setdefault(int(g.tail[a]), {})[z] = k

    def unindex(z):
        for a in paths[z]:
            where[int(g.tail[a])].pop(z, None)

    for z in range(len(paths)):
        index(z)
    excess = lambda km: max(0, km - l_max)  # noqa: E731
    done = 0
    for _ in range(10 * len(paths) + 10):
        over = [z for z in range(len(paths)) if pre[z][-1] > l_max]
        if not over:
            break
        best = None
        for p in over:
            tot_p = int(pre[p][-1])
            for k, a in enumerate(paths[p]):
                if k == 0:
                    continue
                for q, j in where.get(int(g.tail[a]), {}).items():
                    if q == p or j == 0:
                        continue
                    tot_q = int(pre[q][-1])
                    np_, nq = int(pre[p][k]) + tot_q - int(pre[q][j]), int(pre[q][j]) + tot_p - int(pre[p][k])
                    gain = excess(tot_p) + excess(tot_q) - excess(np_) - excess(nq)
                    if gain > 0 and (best is None or gain > best[0]):
                        best = (gain, p, k, q, j)
        if best is None:
            break
        _, p, k, q, j = best
        unindex(p)
        unindex(q)
        paths[p], paths[q] = paths[p][:k] + paths[q][j:], paths[q][:j] + paths[p][k:]
        for z in (p, q):
            s = g.cost[np.asarray(paths[z], dtype=np.int64)] + np.where(
                g.trip[paths[z]] >= 0, tkm[np.maximum(g.trip[paths[z]], 0)], 0)
            pre[z] = np.concatenate([[0], np.cumsum(s)]).astype(np.int64)
            index(z)
        done += 1
    return done


def path_cycle(g, arcs: list[int], n_stations: int, start: int | None = None) -> tuple[int, tuple[int, ...], tuple[int, ...]]:
    """The cycle ``(start, leg codes, maintenance stops)`` of a path of the homes network.

    Legs: the trip of each TRIP arc, the empty legs of each arc's metadata
    (:func:`~rsbench.formulations.pool.encode_empty` codes); stops: bit
    ``k`` of an arc's ``maint`` with ``L`` legs before it is stop ``L + k``.
    ``start``: the path's start station (needed outside the homes network,
    where the arcs' ``home`` is a group or -1).
    """
    legs: list[int] = []
    stops: list[int] = []
    for a in arcs:
        if g.kind[a] == TRIP:
            legs.append(int(g.trip[a]))
            continue
        m = int(g.maint[a])
        if m & 1:
            stops.append(len(legs))
        for q in range(2):
            if g.leg_from[a, q] < 0:
                break
            legs.append(encode_empty(int(g.leg_from[a, q]), int(g.leg_to[a, q]), n_stations))
            if q == 0 and m & 2:
                stops.append(len(legs))
    return int(g.home[arcs[0]]) if start is None else int(start), tuple(legs), tuple(sorted(set(stops)))


def close_path(row, end: int, n_stations: int):
    """The cycle ``row`` of a path that ends at station ``end``, made to end at its start by an empty leg home.

    If the last leg is a trip, an empty leg ``end -> start`` follows it; if
    it is an empty leg ``x -> end`` (after a trip or a maintenance stop,
    the only places one may be), it goes ``x -> start`` instead (or is
    dropped where ``x`` is the start). Whether the train is home in time and
    within ``l_max`` is the validator's to judge; the maintenance stops are
    kept (the repair recomputes them where the validator disagrees).
    """
    from ..formulations.pool import decode_empty, encode_empty

    start, legs, stops = row
    if end == start or not legs:
        return row
    legs = list(legs)
    if legs[-1] >= 0:
        legs.append(encode_empty(end, start, n_stations))
    else:
        x, _ = decode_empty(legs[-1], n_stations)
        if x == start:
            legs.pop()
        else:
            legs[-1] = encode_empty(x, start, n_stations)
    return start, tuple(legs), tuple(sorted({min(int(k), len(legs)) for k in stops}))


def plan_flow(g, rows, n_stations: int, stations: np.ndarray | None = None) -> np.ndarray | None:
    """The flow of the homes network ``g`` that carries the cycles ``rows`` (``(start, leg codes, stops)``).

    ``stations``: the station of each wrap arc (:func:`wrap_stations`), for
    the smaller networks (groups, one commodity; a cycle is a path in the
    copy of its start's wrap arc); without it ``g`` is the homes network.

    The inverse of :func:`path_cycle` up to waiting: each cycle becomes the
    path from ``(s, 0, layer 0)`` that waits to each trip's departure node,
    takes the trip's arc, and leaves its trip-end node by the arc with the
    cycle's empty legs there, the one that changes layer where the
    cycle's first maintenance stop is (later stops, rule ``"interval"``,
    take the arc with the same legs: it arrives no later), and waits home to
    ``(s, P, layer 1)``. Returns None when some cycle has no such path (it
    breaks a rule the network keeps, or ``g`` is no homes network).
    """
    from ..formulations.pool import decode_empty
    from ..formulations.timespace import MOVE

    x = np.zeros(g.n_arcs, dtype=np.int64)
    order = np.argsort(g.tail, kind="stable")
    ptr = np.searchsorted(g.tail[order], np.arange(g.n_nodes + 1))
    trip_arc = {(int(g.home[a]), int(g.layer[a]), int(g.trip[a])): int(a) for a in np.flatnonzero(g.kind == TRIP)}
    wrap = {int(g.home[a] if stations is None else stations[a]): int(a) for a in np.flatnonzero(g.kind == WRAP)}
    wait_next = {int(g.tail[a]): int(a) for a in np.flatnonzero(g.kind == WAIT)}

    def move(v, empties, layer, bit):
        """The arc out of ``v`` with exactly the legs ``empties``; changing layer with ``bit`` (0: staying)."""
        best = None
        for a in order[ptr[v]:ptr[v + 1]]:
            if g.kind[a] not in (MOVE,):
                continue
            have = [(int(g.leg_from[a, q]), int(g.leg_to[a, q])) for q in range(2) if g.leg_from[a, q] >= 0]
            m = int(g.maint[a])
            if have != empties:
                continue
            if layer == 0 and (m & bit == 0 if bit else m != 0):
                continue
            if best is None or m == 0:
                best = int(a)
        return best

    for start, legs, stops in rows:
        start, legs = int(start), [int(c) for c in legs]
        m1 = int(stops[0]) if np.ndim(stops) else int(stops)
        if start not in wrap:
            return None
        arcs: list[int] = []
        v, layer, k = int(g.head[wrap[start]]), 0, 0
        while True:
            empties = []
            while k + len(empties) < len(legs) and legs[k + len(empties)] < 0:
                empties.append(decode_empty(legs[k + len(empties)], n_stations))
            change = layer == 0 and (m1 == k or (m1 == k + 1 and len(empties) > 0))
            if k > 0 or empties or change:  # the start node without a stop or a leg: wait
                a = move(v, empties, layer, (1 if m1 == k else 2) if change else 0)
                if a is None:
                    return None
                arcs.append(a)
                v = int(g.head[a])
                layer = 1 if change else layer
            k += len(empties)
            if k >= len(legs):
                break
            a = trip_arc.get((int(g.home[wrap[start]]), layer, legs[k]))
            if a is None:
                return None
            while v != int(g.tail[a]):  # wait for the departure
                w = wait_next.get(v)
                if w is None:
                    return None
                arcs.append(w)
                v = int(g.head[w])
            arcs.append(a)
            v = int(g.head[a])
            k += 1
        while v != int(g.tail[wrap[start]]):  # wait home to the end of the period
            w = wait_next.get(v)
            if w is None:
                return None
            arcs.append(w)
            v = int(g.head[w])
        if layer != 1:
            return None
        arcs.append(wrap[start])
        np.add.at(x, np.asarray(arcs, dtype=np.int64), 1)
    return x


def _solve_lp(lp, a, opts: FlowPlanOptions, time_limit: float):
    r"""The LP by HiGHS's interior point (no crossover): ``(x, d, L, seconds)`` or ``(None, None, None, s)``.

    ``L`` is the Lagrangian bound at the LP's row duals ``y`` (valid for every
    ``y``, :func:`~rsbench.formulations.timespace.lagrangian`) and ``d = c -
    A^T y`` the reduced costs at the same (clipped) duals, so that every
    feasible integral flow has :math:`c^T x \ge L + \sum_{d_j > 0} d_j x_j`.
    """
    import highspy

    from ..formulations.timespace import lagrangian, solve_lp

    t0 = time.perf_counter()
    status, sol, _ = solve_lp(lp, solver="ipm", threads=opts.threads, time_limit=time_limit, what="flow_plan")
    # stopped by the time limit, the interior point's last duals still give a valid (weaker) bound and a
    # guide: the Lagrangian bound holds at any duals, whether HiGHS calls them valid or not
    ok = status == highspy.HighsModelStatus.kOptimal and sol.dual_valid
    late = status == highspy.HighsModelStatus.kTimeLimit and len(sol.row_dual) == lp.num_row_ \
        and len(sol.col_value) == lp.num_col_
    if not (ok or late):
        return None, None, None, time.perf_counter() - t0
    L, d = lagrangian(a, lp.col_cost_, np.asarray(lp.col_upper_), np.asarray(lp.row_lower_),
                      np.asarray(lp.row_upper_), sol.row_dual)
    if not math.isfinite(L):
        return None, None, None, time.perf_counter() - t0
    return np.asarray(sol.col_value), d, L, time.perf_counter() - t0


def _solve_mip(lp, keep: np.ndarray, opts: FlowPlanOptions, seed: int, time_limit: float, start=None):
    """HiGHS on ``lp`` with every column integer and those outside ``keep`` fixed at 0.

    ``start``: a flow offered as the first incumbent. Returns ``(status,
    x or None, dual bound, seconds)``; the dual bound is the restricted
    MIP's own (valid for the whole model only when ``keep`` holds every
    column that a better flow may use).
    """
    import highspy

    from ._highs import new_highs, run_highs

    t0 = time.perf_counter()
    h = new_highs()
    h.setOptionValue("threads", int(opts.threads))
    h.setOptionValue("random_seed", int(seed))
    h.setOptionValue("time_limit", max(float(time_limit), 0.01))
    h.setOptionValue("mip_rel_gap", float(opts.mip_rel_gap))
    h.setOptionValue("mip_abs_gap", 1.0 - 1e-6)  # whole km: a gap below 1 km is closed
    upper = lp.col_upper_
    lp.col_upper_ = np.where(keep, np.asarray(upper), 0.0)
    try:
        if h.passModel(lp) == highspy.HighsStatus.kError:
            raise RuntimeError(f"flow_plan: HiGHS passModel failed ({lp.num_col_} arcs, {lp.num_row_} rows)")
    finally:
        lp.col_upper_ = upper
    n = lp.num_col_
    h.changeColsIntegrality(n, np.arange(n, dtype=np.int32), np.full(n, highspy.HighsVarType.kInteger))
    if start is not None:
        sol = highspy.HighsSolution()
        sol.col_value = list(map(float, np.rint(start)))
        sol.value_valid = True
        h.setSolution(sol)
    run_highs(h)
    status = h.getModelStatus()
    info = h.getInfo()
    x = np.asarray(h.getSolution().col_value) if info.primal_solution_status == 2 else None
    dual = float(info.mip_dual_bound)
    if status == highspy.HighsModelStatus.kOptimal and x is not None:
        dual = max(dual, float(info.objective_function_value) - (1.0 - 1e-6))  # closed by mip_abs_gap
    if status == highspy.HighsModelStatus.kInfeasible:
        dual = math.inf
    return h.modelStatusToString(status), x, dual, time.perf_counter() - t0


def _mip_flow(lp, a, g, opts: FlowPlanOptions, seed: int, t0: float, log: list, x0=None, grow: bool = True):
    """The integral flow and its bound: LP, a MIP over the LP's support, a MIP over the reduced-cost window.

    1. The LP (:func:`_solve_lp`): the bound ``L`` and reduced costs ``d``.
    2. A MIP over the arcs with LP flow above :data:`SUPPORT`, every
       waiting, wrap and trip arc and the start flow's arcs: a flow of cost
       ``U`` quickly.
    3. A MIP over the arcs with ``d_j < U - L`` from that flow: a flow
       cheaper than ``U`` uses no other arc (``c^T x >= L + d_j`` for each
       arc it uses), so its dual bound ``b`` gives ``min(b, U)`` as a bound
       on every flow. It runs only when the window is small
       (:data:`WINDOW_SHARE`, :data:`WINDOW_SMALL`); otherwise step 2 has
       the whole time, and (``grow``) while a MIP finishes its
       neighbourhood before the time limit, the next one doubles it with
       the arcs of least reduced cost (the bound stays ``L``), until the
       window is small.

    ``x0``: a flow (of the construction heuristic's plan) offered to both
    MIPs as a start, its arcs added to the support; it is the result when
    no MIP finds a flow. Without an LP solution (time), step 2 runs over
    every arc. Returns ``(status, x or None, bound, mip seconds)``.
    """
    n_arcs = lp.num_col_
    left = lambda: opts.time_limit - (time.perf_counter() - t0)  # noqa: E731
    x_lp, d, L, s_lp = _solve_lp(lp, a, opts, opts.lp_share * left())
    log.append({"phase": "lp", "seconds": round(time.perf_counter() - t0, 3), "bound": L})
    if x_lp is None:
        status, x, dual, s = _solve_mip(lp, np.ones(n_arcs, dtype=bool), opts, seed, left(), start=x0)
        log.append({"phase": "mip-all", "seconds": round(time.perf_counter() - t0, 3), "status": status})
        return status, (x0 if x is None else x), dual, s
    keep = (x_lp > SUPPORT) | (g.kind == WAIT) | (g.kind == WRAP) | (g.kind == TRIP)
    if x0 is not None:
        keep |= x0 > 0

    def small(u):  # whether the window MIP of a flow of cost u is worth its time
        w = int((d < u - L + 1e-6 * max(1.0, abs(u))).sum())
        return w <= WINDOW_SMALL or w <= WINDOW_SHARE * n_arcs

    share = opts.support_share if x0 is None or small(float(np.dot(x0, g.cost))) else 1.0
    status, x, dual, s1 = _solve_mip(lp, keep, opts, seed, share * left(), start=x0)
    if x is None and x0 is not None:
        x = x0.astype(np.float64)
    log.append({"phase": "mip-support", "seconds": round(time.perf_counter() - t0, 3), "status": status,
                "arcs": int(keep.sum()), "objective": None if x is None else float(np.dot(np.rint(x), g.cost))})
    bound, s2 = L, 0.0
    while x is None and left() > 0:  # the support has no integral flow: twice the arcs, by reduced cost
        target = min(2 * int(keep.sum()), n_arcs - 1)
        keep = keep | (d <= np.partition(d, target)[target]) if target < n_arcs - 1 else np.ones(n_arcs, dtype=bool)
        status, x, dual, s = _solve_mip(lp, keep, opts, seed, left(), start=x0)
        s2 += s
        log.append({"phase": "mip-grown", "seconds": round(time.perf_counter() - t0, 3), "status": status,
                    "arcs": int(keep.sum())})
        if keep.all():
            return status, x, max(L, dual), s1 + s2
        if x is None and not status.startswith("Infeasible"):
            return status, x, L, s1 + s2  # stopped by the time limit inside a neighbourhood
    cost = lambda y: float(np.dot(np.rint(y), g.cost))  # noqa: E731
    while x is not None and left() > 0:
        u = cost(x)
        if u - L < 1.0 - 1e-6:  # the flow is within a km of the LP bound
            bound = u
            break
        window = d < u - L + 1e-6 * max(1.0, abs(u))
        if small(u):
            status2, x2, dual2, s = _solve_mip(lp, window | (x > 0.5), opts, seed, left(), start=x)
            s2 += s
            log.append({"phase": "mip-window", "seconds": round(time.perf_counter() - t0, 3), "status": status2,
                        "arcs": int(window.sum()), "dual": dual2})
            if x2 is not None and cost(x2) <= u:
                x, status = x2, status2
            bound = max(L, min(dual2, cost(x)))
            break
        if not grow:  # (outside the homes network the time left goes to home_flow)
            break
        # the window is too large to prove: a neighbourhood twice as large, the arcs of least reduced cost
        target = min(2 * int(keep.sum()), n_arcs - 1)
        grown = keep | (d <= np.partition(d, target)[target]) | (x > 0.5)
        if grown.sum() <= keep.sum() or not status.startswith("Optimal"):
            break  # nothing to add, or the last MIP did not finish its neighbourhood
        keep = grown
        status, x2, _, s = _solve_mip(lp, keep, opts, seed, left(), start=x)
        s2 += s
        log.append({"phase": "mip-grown", "seconds": round(time.perf_counter() - t0, 3), "status": status,
                    "arcs": int(keep.sum()), "objective": None if x2 is None else cost(x2)})
        if x2 is not None and cost(x2) <= u:
            x = x2
    return status, x, bound, s1 + s2


def flow_plan(instance: Instance, *, seed: int = 0, options: FlowPlanOptions | None = None, start=None,
              **overrides):
    """A complete plan from an integral flow of the homes time-space model (see the module docstring).

    Parameters
    ----------
    instance : Instance
        Either maintenance rule, any number of maintenance stations.
    seed : int
        HiGHS ``random_seed`` of the MIP; the same seed gives the same plan
        whenever the time limit does not bind.
    options : FlowPlanOptions, optional
    start : list, optional
        A complete plan's cycles as ``(start, leg codes, maintenance
        stops)`` to start the MIPs from, instead of the construction
        heuristic's.
    **overrides
        Fields of :class:`FlowPlanOptions` (``time_limit``, ``threads``,
        ``fleet``, ...; an unknown name raises ValueError listing the valid ones).

    Returns
    -------
    (Plan or None, FlowPlanInfo)
        The plan (validated: complete, every cycle feasible), or None when
        the MIP found no flow (infeasible, or stopped without one) or the
        repair could not cover every trip; and what was done.

    Examples
    --------
    >>> from rsbench.instances.generator import generate_sized
    >>> from rsbench.formulations.validate import validate
    >>> inst = generate_sized(16, 4, seed=3, days=1)
    >>> plan, info = flow_plan(inst, time_limit=20)
    >>> rep = validate(plan, inst.timetable, inst.params)
    >>> rep.complete, rep.empty_km == info.empty_km >= info.bound
    (True, True)
    """
    from ..formulations.validate import validate

    opts = make_options(FlowPlanOptions, options, overrides)
    if not isinstance(instance, Instance):
        raise TypeError(f"instance: expected an Instance, got {type(instance).__name__}")
    t0 = time.perf_counter()
    tt, params = instance.timetable, instance.params
    name, g, stations, src = flow_network(instance, opts.network, opts.max_arcs)
    lp, a, g = timespace_lp(instance, fleet=opts.fleet, fleet_row=opts.fleet_row, network=g)
    log = [{"phase": "build", "seconds": round(time.perf_counter() - t0, 3), "arcs": int(lp.num_col_),
            "network": name}]
    K = tt.network.n_stations
    x0 = None
    start_rows = None if start is None else list(start)
    if start is not None:
        x0 = plan_flow(g, list(start), K, stations)
        log.append({"phase": "start", "seconds": round(time.perf_counter() - t0, 3), "start": x0 is not None})
    elif opts.construct_share > 0:
        from .construct import construct_plan

        res = construct_plan(instance, seed=seed, time_limit=opts.construct_share * opts.time_limit)
        met = _fleet_met(opts, res.trains)
        x0 = plan_flow(g, res.rows, K, stations) if res.complete and met else None
        start_rows = list(res.rows) if res.complete and met else None
        log.append({"phase": "construct", "seconds": round(time.perf_counter() - t0, 3), "empty_km": res.empty_km,
                    "trains": res.trains, "start": x0 is not None})
    main = opts if name == "homes" else replace(opts, time_limit=(1.0 - opts.home_share) * opts.time_limit)
    status, x, dual, mip_s = _mip_flow(lp, a, g, main, seed, t0, log, x0, grow=name == "homes")
    bound = max(0, math.ceil(dual - 1e-6 * max(1.0, abs(dual)))) if math.isfinite(dual) else 0
    log.append({"phase": "mip", "seconds": round(time.perf_counter() - t0, 3), "status": status, "dual": dual})
    base = dict(status=status, bound=bound, arcs=int(lp.num_col_), rows=int(lp.num_row_), mip_seconds=mip_s,
                log=log, network=name)
    if x is None:
        return None, FlowPlanInfo(flow_km=None, empty_km=None, trains=None, gap=None, fleet_met=False, paths=0,
                                  over_limit=0, exchanges=0, repaired=0, added=0,
                                  seconds=time.perf_counter() - t0, **base)
    tkm = np.asarray(tt.km, dtype=np.int64)
    flow_km = int(round(float(np.dot(np.rint(x), g.cost))))
    once = params.maintenance_rule == "once"
    l_max = int(params.l_max_km) if once else None
    if name == "homes":
        paths, counts = decompose_flow(g, x, tkm, l_max, seed=seed, tries=DECOMPOSE_TRIES)
        cand = [path_cycle(g, p, K) for p in paths]
        opened: set = set()
    else:  # paths may end away from home: re-paired, and the open ones closed by an empty leg home
        paths, starts, ends, counts = decompose_open(g, x, tkm, l_max, stations, seed=seed, tries=DECOMPOSE_TRIES,
                                                     deadline=t0 + (1.0 - opts.home_share) * opts.time_limit)
        cand = [close_path(path_cycle(g, p, K, start=s0), e0, K) for p, s0, e0 in zip(paths, starts, ends)]
        opened = {cand[z][:2] for z in range(len(paths)) if starts[z] != ends[z]}
    # a path without a trip (a train maintained at home and standing; only a fleet row makes one) is no cycle
    rows = [r for r in cand if any(c >= 0 for c in r[1])]
    km_closed = rows_empty_km(instance, rows)
    log.append({"phase": "decompose", "seconds": round(time.perf_counter() - t0, 3), "paths": len(paths), **counts,
                "empty_km": km_closed, "closing_km": km_closed - flow_km})
    rows, repaired, added = _repair(instance, rows, 0.0 if name == "homes" else REBUILD_SECONDS)
    n_open = int(counts.get("open", 0))
    closed = sum(r[:2] in opened for r in rows)
    base.update(open_paths=n_open, closed=closed)
    km_repaired = rows_empty_km(instance, rows)
    log.append({"phase": "repair", "seconds": round(time.perf_counter() - t0, 3), "repaired": repaired,
                "added": added, "cycles": len(rows), "closed": closed, "empty_km": km_repaired,
                "repair_km": km_repaired - km_closed})
    if opts.fleet is not None and opts.fleet_row == "eq" and len(rows) < opts.fleet:
        rows, split = _split_at_home(instance, rows, opts.fleet)
        log.append({"phase": "split", "seconds": round(time.perf_counter() - t0, 3), "split": split,
                    "cycles": len(rows)})
    plan, rep = _judge(instance, rows)
    decode_km = {"flow": flow_km, "closed": km_closed, "repaired": km_repaired}
    settled = False  # the flow's plan is polished to a local optimum
    if rep is not None and opts.polish_seconds > 0:
        rows, plan, rep = _polished(instance, rows, plan, rep, opts, seed, log, t0)
        decode_km["polished"] = int(rep.empty_km)
        settled = bool(log[-1]["converged"])
    base["decode_km"] = decode_km
    if name != "homes":  # decoding a smaller network's flow may cost more than the start plan: both to a homes MIP
        cands = [("flow", rows, plan, rep)]
        if start_rows:
            cands.append(("start", start_rows) + _judge(instance, start_rows))
        good = sorted((c for c in cands if c[3] is not None and _fleet_met(opts, c[3].trains)),
                      key=lambda c: (c[3].empty_km, c[3].trains))
        left = opts.time_limit - (time.perf_counter() - t0)
        if left > 0:
            open_paths = [(src[np.asarray(p, dtype=np.int64)], s0, e0) for p, s0, e0 in zip(paths, starts, ends)]
            h_rows, _ = home_flow(instance, [c[1] for c in good], open_paths, opts=opts, seed=seed,
                                  time_limit=left, log=log, t0=t0)
            if h_rows is not None:
                hp, hr = _judge(instance, h_rows)
                if hr is not None and _fleet_met(opts, hr.trains):
                    good.append(("home-mip", h_rows, hp, hr))
                    good.sort(key=lambda c: (c[3].empty_km, c[3].trains))
        for c in good:
            decode_km.setdefault(c[0], int(c[3].empty_km))
        if good and not (good[0][0] == "flow" and settled) and opts.polish_seconds > 0:
            src0, rows0, plan0, rep0 = good[0]
            good[0] = (src0,) + _polished(instance, rows0, plan0, rep0, opts, seed, log, t0)
            decode_km[src0 + "-polished"] = int(good[0][3].empty_km)
        if good:
            base["source"], rows, plan, rep = good[0]
            log.append({"phase": "chosen", "seconds": round(time.perf_counter() - t0, 3), "source": good[0][0],
                        "empty_km": int(rep.empty_km), "trains": int(rep.trains),
                        "candidates": {c[0]: [int(c[3].empty_km), int(c[3].trains)] for c in good}})
    if rep is None or not rep.complete:
        return None, FlowPlanInfo(flow_km=flow_km, empty_km=None, trains=None, gap=None, fleet_met=False,
                                  paths=len(paths), repaired=repaired, added=added,
                                  seconds=time.perf_counter() - t0, over_limit=counts["over_limit"],
                                  exchanges=counts["exchanges"], **base)
    e, t = int(rep.empty_km), int(rep.trains)
    met = _fleet_met(opts, t)
    gap = 0.0 if e <= bound else (e - bound) / e
    return plan, FlowPlanInfo(flow_km=flow_km, empty_km=e, trains=t, gap=gap, fleet_met=met, paths=len(paths),
                              repaired=repaired, added=added, seconds=time.perf_counter() - t0, cycles=rows,
                              over_limit=counts["over_limit"], exchanges=counts["exchanges"], **base)


def _polished(instance: Instance, rows, plan, rep, opts: FlowPlanOptions, seed: int, log: list, t0: float):
    """``(rows, plan, report)`` of the complete plan ``rows`` after :func:`polish_rows`, where it is better.

    A polished plan that loses the fleet asked for (``opts``) is not taken,
    unless ``rows`` did not have it either.
    """
    new, c = polish_rows(instance, rows, seed=seed, time_limit=opts.polish_seconds)
    log.append({**c, "phase": "polish", "took": c["seconds"], "seconds": round(time.perf_counter() - t0, 3)})
    if new is not rows and (_fleet_met(opts, len(new)) or not _fleet_met(opts, int(rep.trains))):
        p2, r2 = _judge(instance, new)
        if r2 is not None:
            return new, p2, r2
    return rows, plan, rep


def _improve(instance: Instance, rows, lost=(), *, seed: int = 0, time_limit: float = POLISH_SECONDS,
             rounds: int = POLISH_ROUNDS, cut_minutes: int = 60) -> tuple[list, bool, dict]:
    """The cycles ``rows`` and the trips ``lost`` (in no cycle) as a plan improved by the construction's re-matching.

    The work of :func:`polish_rows`, for any ``rows`` (each becomes the
    cheapest cycle over its trips, or where none is one, is re-split by
    :func:`~rsbench.solvers.construct.split_chain`, trips no split covers
    join ``lost``; under rule ``"interval"``, where that cycle is a
    heuristic's, a row cheaper as it is stays as it is). Lost trips are pseudo-cycles that the re-matching absorbs
    first; those still lost join the cycle where they cost least
    (:func:`~rsbench.solvers.construct._insert_lost`), and whatever the
    validator still rejects is covered by
    :func:`~rsbench.solvers.construct._checked`. Returns ``(rows, complete,
    counts)`` with counts ``{"sweeps", "kept", "lost", "seconds"}``.
    """
    from .construct import MAX_ENTRIES, WINDOWS, _checked, _Cycles, _Data, _insert_lost, _rematch

    t0 = time.perf_counter()
    D = _Data(instance)
    sol = _Cycles(D, 60)
    for start, legs, stops in rows:
        seq = [int(c) for c in legs if c >= 0]
        if not seq:
            continue
        own = rows_empty_km(instance, [(start, legs, stops)])
        c, cycles = sol.repaired(seq)
        if D.interval and (len(cycles) != 1 or cycles[0][0] > own):
            # segment_cycle is a heuristic under "interval": the row's own legs may be cheaper (the validator
            # judges it at the end, as every cycle)
            sol.seqs.append(seq)
            sol.cyc.append((own, int(start), tuple(int(v) for v in legs), tuple(int(v) for v in stops)))
            sol.cost.append(D.scale * own + 1)
        elif not sol.add_chain(seq):
            for t in seq:
                if not sol.add_chain([t]):
                    sol.add_lost(t)
    for t in sorted(set(int(t) for t in lost)):
        if not sol.add_chain([t]):
            sol.add_lost(t)
    n_lost = len(sol.lost())
    rng = np.random.default_rng(seed)
    cuts = sorted({(t1, min(t1 + w, D.period + 1)) for w in WINDOWS + (D.period + 1,)
                   for t1 in range(int(cut_minutes), D.period, int(cut_minutes))})
    sweeps = kept_all = 0
    converged = False
    over = lambda: time.perf_counter() - t0 >= time_limit  # noqa: E731
    for _ in range(int(rounds)):
        if over() or not cuts:
            break
        kept = 0
        for z in rng.permutation(len(cuts)):
            if over():
                break
            g = max(1, math.ceil(len(sol.seqs) * math.sqrt(2.0 / MAX_ENTRIES)))
            salt = int(rng.integers(1 << 30))
            for gi in range(g):
                kept += _rematch(sol, *cuts[z], group=(g, gi, salt))
        sweeps += 1
        kept_all += kept
        if kept == 0 and not over():
            converged = True
            break
    _insert_lost(sol)
    new = [(cyc[1], cyc[2], cyc[3]) for cyc in sol.cyc if cyc is not None]
    new, complete = _checked(instance, new, sol.lost())
    return new, complete, {"sweeps": sweeps, "kept": kept_all, "lost": n_lost, "converged": converged,
                           "seconds": round(time.perf_counter() - t0, 3)}


def polish_rows(instance: Instance, rows, *, seed: int = 0, time_limit: float = POLISH_SECONDS,
                rounds: int = POLISH_ROUNDS, cut_minutes: int = 60) -> tuple[list, dict]:
    """The complete plan ``rows`` improved by the construction heuristic's re-matching; never worse.

    Each cycle's trips, in their order, become the cheapest cycle over
    exactly those trips (:func:`~rsbench.solvers.construct.segment_cycle`:
    its start, direct empty legs, the maintenance stop of least extra km;
    exact under rule ``"once"``, so this alone never adds km there), then
    the re-matching windows of :func:`~rsbench.solvers.construct.construct_plan`
    (step 3: tail exchanges at a cut time, pieces of the day moved or
    swapped between trains; a component of cycles is changed only when its
    repaired sequences cost less ``(N+1) E + T``) run in a seeded order,
    sweep after sweep, until a sweep improves nothing, ``rounds`` sweeps
    are done or ``time_limit`` seconds are spent (:func:`_improve`). The
    result is judged by the validator; it is returned only when it is a
    complete plan of less ``(empty km, trains)`` than ``rows``, else
    ``rows`` as given. Returns ``(rows, counts)`` with counts ``{"before",
    "after", "trains_before", "trains", "sweeps", "kept", "converged",
    "seconds"}`` (empty km by :func:`rows_empty_km`; ``converged``: the
    last sweep found nothing to improve).
    """
    rows = list(rows)
    new, complete, c = _improve(instance, rows, seed=seed, time_limit=time_limit, rounds=rounds,
                                cut_minutes=cut_minutes)
    before, after = rows_empty_km(instance, rows), rows_empty_km(instance, new)
    better = complete and (after, len(new)) < (before, len(rows)) and _judge(instance, new)[1] is not None
    counts = {"before": before, "after": after if better else before, "trains_before": len(rows),
              "trains": len(new) if better else len(rows), "sweeps": c["sweeps"], "kept": c["kept"],
              "converged": c["converged"], "seconds": c["seconds"]}
    return (new if better else rows), counts


def rows_empty_km(instance: Instance, rows) -> int:
    """Empty km of the cycles ``rows`` (``(start, leg codes, stops)``): the km of their empty legs."""
    km = instance.timetable.network.km
    k = instance.timetable.network.n_stations
    codes = np.asarray([c for r in rows for c in r[1] if c < 0], dtype=np.int64)
    if not len(codes):
        return 0
    ab = -1 - codes
    return int(km[ab // k, ab % k].sum())


def _judge(instance: Instance, rows) -> tuple:
    """``(plan, validation report)`` of the cycles ``rows``; ``(None, None)`` unless they are a complete plan."""
    from ..formulations.validate import validate

    if not rows:
        return None, None
    tt = instance.timetable
    plan = CyclePool.from_cycles(tt, 2, list(rows)).to_plan(range(len(rows)))
    rep = validate(plan, tt, instance.params)
    return (plan, rep) if rep.complete else (None, None)


def _fleet_met(opts: FlowPlanOptions, trains: int) -> bool:
    """Whether a plan of ``trains`` trains has the fleet of ``opts`` (always without one)."""
    return opts.fleet is None or (trains == opts.fleet if opts.fleet_row == "eq" else trains <= opts.fleet)


def flow_network(instance: Instance, network: str = "auto", max_arcs: int = 250_000):
    """The time-space network of :func:`flow_plan`: ``(name, network, station of each wrap arc, base arc)``.

    ``"homes"``: one copy per home station (as
    :func:`~rsbench.formulations.timespace.by_home`); ``"groups"``: one copy
    per maintenance station (its home) and one for every other home (as
    :func:`~rsbench.formulations.timespace.by_groups`); ``"one"``: the
    one-commodity network (:func:`~rsbench.formulations.timespace.timespace_network`,
    the *base*); ``"auto"``: the first of these with at most ``max_arcs``
    arcs (the homes network is not built where ``K`` times the base's arcs
    exceed ``4 max_arcs``; the copies drop dead arcs, so they have fewer
    than ``K`` times as many). ``base arc``: each arc's index in the base.
    """
    from ..formulations.timespace import copies, timespace_network

    one_of(network, "network", NETWORKS)
    whole(max_arcs, "max_arcs", 1)
    single = timespace_network(instance.timetable, instance.params)
    K = instance.timetable.network.n_stations
    st = wrap_stations(single, single)
    auto = network == "auto"

    def grouped(groups):
        return copies(single, [(single.kind != WRAP) | np.isin(st, grp) for grp in groups])

    if network == "homes" or (auto and K * single.n_arcs <= 4 * max_arcs):
        g, src = grouped([[s] for s in range(K)])
        if not auto or g.n_arcs <= max_arcs:
            return "homes", g, wrap_stations(g, single), src
    if network in ("groups", "auto"):
        depots = list(instance.maintenance_indices)
        rest = [s for s in range(K) if s not in depots]
        g, src = grouped([[d] for d in depots] + ([rest] if rest else []))
        if not auto or g.n_arcs <= max_arcs:
            return "groups", g, wrap_stations(g, single), src
    return "one", single, st, np.arange(single.n_arcs)


def _rows_arcs(single, rows, K: int, stations: np.ndarray) -> list[np.ndarray]:
    """Per home station, the base arcs that the cycles ``rows`` from it use (:func:`plan_flow` in the base).

    A cycle :func:`plan_flow` cannot lay (it breaks a rule the network keeps) adds nothing.
    """
    out = [np.zeros(0, dtype=np.int64) for _ in range(K)]
    for h in range(K):
        rs = [r for r in rows if int(r[0]) == h]
        if not rs:
            continue
        x = plan_flow(single, rs, K, stations)
        if x is None:  # lay them one by one
            xs = [plan_flow(single, [r], K, stations) for r in rs]
            x = sum((y for y in xs if y is not None), np.zeros(single.n_arcs, dtype=np.int64))
        out[h] = np.flatnonzero(x > 0)
    return out


def home_flow(instance: Instance, plans, paths=(), *, opts: FlowPlanOptions, seed: int, time_limit: float,
              log: list, t0: float):
    """A MIP over the homes model restricted to the arcs that complete plans and open paths use from each home.

    Copy ``h`` of the base network (:func:`flow_network`) keeps the waiting
    arcs, ``h``'s wrap arc, the arcs of the cycles from ``h`` of each plan
    in ``plans`` (lists of ``(start, leg codes, stops)``; the first is the
    MIP's start) and, for each path ``(base arcs, start h, end)`` of
    ``paths`` (a decomposed flow of a smaller network), the arcs that bring
    the train home to ``h`` after each of its trips (stay,
    or an empty leg, maintenance on the way included, that ends at ``h``).
    The paths' arcs are in every copy (a stretch of the flow may belong to
    a train of any home). A flow of this restriction of the homes model is
    a set of cycles that come home; the MIP can combine cycles of the plans
    with re-homed stretches of the paths. Returns ``(rows, status)``: the decoded, repaired
    cycles (None without a flow) and the MIP's status.
    """
    from ..formulations.timespace import MOVE, copies, timespace_lp, timespace_network

    tt = instance.timetable
    K, n = tt.network.n_stations, tt.n_trips
    single = timespace_network(tt, instance.params)
    st = wrap_stations(single, single)
    keep = np.zeros((K, single.n_arcs), dtype=bool)
    keep[:, single.kind == WAIT] = True
    for w in np.flatnonzero(single.kind == WRAP):
        keep[st[w], w] = True
    for rows in plans:
        for h, arcs in enumerate(_rows_arcs(single, rows, K, st)):
            keep[h, arcs] = True
    if len(paths):
        last = np.where(single.leg_to[:, 1] >= 0, single.leg_to[:, 1], single.leg_to[:, 0])
        ns = (single.n_nodes - 2 * n) // 2
        te_trip = np.where(single.tail >= 2 * ns, (single.tail - 2 * ns) % max(n, 1), -1)  # trip of a trip-end tail
        move = (single.kind == MOVE) & (te_trip >= 0)
        by_trip = [[] for _ in range(n)]
        for a in np.flatnonzero(move):
            by_trip[int(te_trip[a])].append(int(a))
        for arcs, h0, h1 in paths:
            arcs = np.asarray(arcs, dtype=np.int64)
            keep[:, arcs] = True  # any home's train may run a stretch of the flow
            for h in {int(h0), int(h1)}:
                for t in single.trip[arcs][single.trip[arcs] >= 0]:
                    cand = np.asarray(by_trip[int(t)], dtype=np.int64)
                    keep[h, cand[(last[cand] == h) | (last[cand] < 0)]] = True
    sub, _ = copies(single, list(keep))
    lp, a, sub = timespace_lp(instance, fleet=opts.fleet, fleet_row=opts.fleet_row, network=sub)
    x0 = plan_flow(sub, plans[0], K) if plans else None
    status, x, _, secs = _solve_mip(lp, np.ones(sub.n_arcs, dtype=bool), opts, seed, time_limit, start=x0)
    log.append({"phase": "home-mip", "seconds": round(time.perf_counter() - t0, 3), "status": status,
                "arcs": int(sub.n_arcs), "start": x0 is not None,
                "objective": None if x is None else float(np.dot(np.rint(x), sub.cost))})
    if x is None:
        return None, status
    once = instance.params.maintenance_rule == "once"
    p2, _ = decompose_flow(sub, x, np.asarray(tt.km, dtype=np.int64), int(instance.params.l_max_km) if once else None,
                           seed=seed, tries=DECOMPOSE_TRIES)
    rows = [r for r in (path_cycle(sub, p, K) for p in p2) if any(c >= 0 for c in r[1])]
    return _repair(instance, rows, REBUILD_SECONDS)[0], status


def _repair(instance: Instance, rows: list, rebuild: float = 0.0) -> tuple[list, int, int]:
    """The validator's verdict on ``rows``; a rejected cycle's trips re-split, then every trip covered.

    Returns ``(rows, repaired, added)``: the cycles (each passed the
    validator, or left for :func:`~rsbench.solvers.construct._checked`,
    which validates them all again and covers what is left), the number of
    rejected cycles, and trips covered by the completion. ``rebuild``
    seconds (0: none): the trips of rejected cycles that no split covers
    are planned together by the construction heuristic first
    (:func:`_rebuild`), instead of one cheapest cycle each.
    """
    from ..formulations.validate import validate
    from .construct import _checked, _Data, split_chain

    tt = instance.timetable
    if not rows:
        return _checked(instance, [], [])[0], 0, tt.n_trips
    rep = validate(CyclePool.from_cycles(tt, 2, rows).to_plan(range(len(rows))), tt, instance.params)
    bad = sorted(rep.cycle_errors)
    if not bad:
        return rows, 0, 0
    n_bad = len(bad)
    good = [r for z, r in enumerate(rows) if z not in set(bad)]
    bad = _restop(instance, [rows[z] for z in bad], good)
    D = _Data(instance)
    lost: list[int] = []
    for z in bad:
        seq = [c for c in z[1] if c >= 0]  # the path's trips, in time order
        cost, cycles = split_chain(D, seq)
        good += [(cyc[1], tuple(cyc[2]), tuple(cyc[3])) for cyc in cycles]
        if not cycles:
            lost += seq
    if rebuild > 0 and lost:
        good += _rebuild(instance, lost, rebuild)
    covered = np.zeros(tt.n_trips, dtype=bool)
    for r in good:
        covered[[c for c in r[1] if c >= 0]] = True
    missing = int((~covered).sum())
    if missing:  # the re-matching absorbs them (_checked alone may release every cycle near one to single trips)
        out, _, _ = _improve(instance, good, np.flatnonzero(~covered), time_limit=REPAIR_SECONDS, rounds=1)
    else:
        out, _ = _checked(instance, good, [])
    return out, n_bad, missing


def _rebuild(instance: Instance, trips: list[int], seconds: float) -> list:
    """Cycles over ``trips`` alone by the construction heuristic, in the trips' numbering; those the validator passes.

    (:func:`~rsbench.solvers.construct.construct_plan` on the timetable of
    those trips, ``seconds`` at most.)
    """
    from .construct import construct_plan

    idx = np.asarray(sorted(set(int(t) for t in trips)), dtype=np.int64)
    sub = instance.replace(timetable=instance.timetable.subset(idx))
    res = construct_plan(sub, time_limit=max(float(seconds), 0.01))
    return [(int(st), tuple(int(idx[c]) if c >= 0 else int(c) for c in legs), tuple(stops))
            for st, legs, stops in res.rows]


def _split_at_home(instance: Instance, rows: list, want: int) -> tuple[list, int]:
    """Cycles split where a train stands at its home, until there are ``want`` (no empty km added).

    A cycle from ``s`` that arrives at ``s`` by its ``k``-th leg, a trip,
    and leaves ``s`` by its next one is two cycles from ``s``: the legs
    before (the train then stands at home to the end of the period) and the
    legs after (it stands at home from minute 0). Both keep every leg, so
    the empty km stay; a split is taken only when both halves have
    maintenance stops (:func:`~rsbench.solvers.pricing.maintenance_stops`)
    and the validator passes them. Returns the cycles and the splits made
    (none without a pricing network).
    """
    from ..formulations.pool import decode_empty
    from ..formulations.validate import validate
    from .pricing import PricingNetwork, check_maintenance_rule, maintenance_stops

    try:
        check_maintenance_rule(instance.params)
    except ValueError:
        return rows, 0
    tt = instance.timetable
    net = PricingNetwork.from_instance(instance)
    k_st = tt.network.n_stations
    org, dst = np.asarray(tt.origin), np.asarray(tt.destination)
    end = lambda c: int(dst[c]) if c >= 0 else decode_empty(c, k_st)[1]  # noqa: E731
    begin = lambda c: int(org[c]) if c >= 0 else decode_empty(c, k_st)[0]  # noqa: E731
    rows = list(rows)
    done = 0
    z = 0
    while len(rows) < want and z < len(rows):
        start, legs, _ = rows[z]
        found = False
        for k in range(1, len(legs)):
            if legs[k - 1] < 0 or legs[k] < 0 or end(legs[k - 1]) != start or begin(legs[k]) != start:
                continue
            a, b = tuple(legs[:k]), tuple(legs[k:])
            sa, sb = maintenance_stops(net, start, a), maintenance_stops(net, start, b)
            if sa is None or sb is None:
                continue
            halves = [(start, a, tuple(sa)), (start, b, tuple(sb))]
            rep = validate(CyclePool.from_cycles(tt, 2, halves).to_plan(range(2)), tt, instance.params)
            if rep.cycle_errors:
                continue
            rows[z:z + 1] = halves
            done += 1
            found = True
            break
        if not found:
            z += 1
    return rows, done


def _restop(instance: Instance, rows: list, good: list) -> list:
    """Rows whose legs are a cycle with other maintenance stops join ``good``; the others are returned.

    The stops are the pricing's canonical ones
    (:func:`~rsbench.solvers.pricing.maintenance_stops`: under
    ``"interval"`` they may add a free stop the path's arcs did not mark),
    judged again by the validator; without a pricing network (rule
    ``"once"`` with several maintenance stations) every row is returned.
    """
    from ..formulations.validate import validate
    from .pricing import PricingNetwork, check_maintenance_rule, maintenance_stops

    try:
        check_maintenance_rule(instance.params)
    except ValueError:
        return rows
    net = PricingNetwork.from_instance(instance)
    cand, rest = [], []
    for start, legs, _ in rows:
        stops = maintenance_stops(net, start, legs)
        (rest if stops is None else cand).append((start, legs, tuple(int(v) for v in stops or ())))
    if cand:
        tt = instance.timetable
        rep = validate(CyclePool.from_cycles(tt, 2, cand).to_plan(range(len(cand))), tt, instance.params)
        good += [r for z, r in enumerate(cand) if z not in rep.cycle_errors]
        rest += [r for z, r in enumerate(cand) if z in rep.cycle_errors]
    return rest
