r"""Near-optimal complete plans from the time-space model: an integral flow, decomposed into cycles.

:mod:`rsbench.formulations.timespace` states every complete plan as a flow
in a two-layer time-space network with one copy per home station
(``homes=True``). In that model every path of commodity ``s`` from ``(s, 0,
layer 0)`` to ``(s, P, layer 1)`` is a cycle from ``s`` with its
maintenance stop, except for two rules the network does not see: the
cycle's own km limit (rule ``"once"``: the LP has only the aggregate row
:math:`\sum_i km_i + \sum_a e_a x_a \le l_{max} \sum_s x_{wrap(s)}`; rule
``"interval"``: none) and the turnaround. This module

1. solves the homes model as a MIP with HiGHS (integer arc flows, trip arcs
   binary), time-limited and seeded (``random_seed``); its dual bound is a
   valid lower bound on the empty km of every complete plan (with
   ``fleet``: of every plan with that many trains);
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

Every plan returned has passed :func:`rsbench.formulations.validate.validate`.
When nothing was repaired the plan's empty km is the MIP flow's cost; a
repair may add empty km and trains (then a plan asked for ``fleet`` trains
may have more: ``info.fleet_met`` says so).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from ..formulations.pool import CyclePool, encode_empty
from ..formulations.timespace import TRIP, WRAP, timespace_lp
from ..instances.args import fraction, one_of, optional_whole, seconds, whole
from ..instances.model import Instance
from .options import Options, make_options

__all__ = ["FlowPlanOptions", "FlowPlanInfo", "flow_plan", "decompose_flow"]

FLEET_ROWS = ("eq", "le")


@dataclass(frozen=True)
class FlowPlanOptions(Options):
    """Options of :func:`flow_plan` (defaults written once; checked on construction).

    Attributes
    ----------
    time_limit : float
        Wall seconds for the MIP (building the model and decoding come on
        top; they take seconds).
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
    """

    time_limit: float = 60.0
    threads: int = 1
    fleet: int | None = None
    fleet_row: str = "eq"
    mip_rel_gap: float = 0.0

    def __post_init__(self):
        seconds(self.time_limit, "time_limit", hint="the MIP")
        whole(self.threads, "threads", 1)
        optional_whole(self.fleet, "fleet", 1)
        one_of(self.fleet_row, "fleet_row", FLEET_ROWS)
        fraction(self.mip_rel_gap, "mip_rel_gap")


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


def _path_km(g, tkm: np.ndarray, arcs: list[int]) -> int:
    """Full + empty km of the arcs ``arcs``."""
    a = np.asarray(arcs, dtype=np.int64)
    t = g.trip[a]
    return int(g.cost[a].sum() + tkm[t[t >= 0]].sum())


def decompose_flow(g, x: np.ndarray, tkm: np.ndarray, l_max: int | None) -> tuple[list[list[int]], dict]:
    """Paths (arc lists, each from a wrap arc's head to its tail) of the integral flow ``x`` on ``g``.

    Each unit of a wrap arc's flow becomes one path: from the wrap arc's
    head, follow any out-arc with flow left (the lowest index first) until
    the wrap arc's tail; flow conservation and acyclicity without wrap arcs
    make every walk end there and use every unit exactly once. With
    ``l_max`` (rule ``"once"``), tail exchanges at shared station nodes then
    lower the total excess over ``l_max`` (module docstring, step 2), best
    exchange first, until none lowers it. Returns the paths (wrap arcs not
    included) and counts ``{"over_limit", "exchanges"}``.
    """
    x = np.rint(np.asarray(x, dtype=np.float64)).astype(np.int64)
    use = np.flatnonzero(x > 0)
    left = {int(a): int(x[a]) for a in use}
    order = use[np.argsort(g.tail[use], kind="stable")]
    out: dict[int, list[int]] = {}
    for a in order:
        if g.kind[a] != WRAP:
            out.setdefault(int(g.tail[a]), []).append(int(a))
    paths: list[list[int]] = []
    for w in use[g.kind[use] == WRAP]:
        w = int(w)
        for _ in range(int(x[w])):
            v, end, arcs = int(g.head[w]), int(g.tail[w]), []
            while v != end:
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
    counts = {"over_limit": 0, "exchanges": 0}
    if l_max is not None:
        counts["over_limit"] = sum(_path_km(g, tkm, p) > l_max for p in paths)
        counts["exchanges"] = _exchange_tails(g, tkm, paths, int(l_max))
    return paths, counts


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


def path_cycle(g, arcs: list[int], n_stations: int) -> tuple[int, tuple[int, ...], tuple[int, ...]]:
    """The cycle ``(start, leg codes, maintenance stops)`` of a path of the homes network.

    Legs: the trip of each TRIP arc, the empty legs of each arc's metadata
    (:func:`~rsbench.formulations.pool.encode_empty` codes); stops: bit
    ``k`` of an arc's ``maint`` with ``L`` legs before it is stop ``L + k``.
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
    return int(g.home[arcs[0]]), tuple(legs), tuple(sorted(set(stops)))


def _solve_mip(lp, opts: FlowPlanOptions, seed: int, time_limit: float):
    """HiGHS on ``lp`` with every column integer; ``(status, x or None, dual bound, seconds)``."""
    import highspy

    from ._highs import new_highs

    t0 = time.perf_counter()
    h = new_highs()
    h.setOptionValue("threads", int(opts.threads))
    h.setOptionValue("random_seed", int(seed))
    h.setOptionValue("time_limit", max(float(time_limit), 0.01))
    h.setOptionValue("mip_rel_gap", float(opts.mip_rel_gap))
    h.setOptionValue("mip_abs_gap", 1.0 - 1e-6)  # whole km: a gap below 1 km is closed
    if h.passModel(lp) == highspy.HighsStatus.kError:
        raise RuntimeError(f"flow_plan: HiGHS passModel failed ({lp.num_col_} arcs, {lp.num_row_} rows)")
    n = lp.num_col_
    h.changeColsIntegrality(n, np.arange(n, dtype=np.int32), np.full(n, highspy.HighsVarType.kInteger))
    h.run()
    status = h.getModelStatus()
    info = h.getInfo()
    x = np.asarray(h.getSolution().col_value) if info.primal_solution_status == 2 else None
    dual = float(info.mip_dual_bound)
    if status == highspy.HighsModelStatus.kOptimal and x is not None:
        dual = max(dual, float(info.objective_function_value) - (1.0 - 1e-6))  # closed by mip_abs_gap
    return h.modelStatusToString(status), x, dual, time.perf_counter() - t0


def flow_plan(instance: Instance, *, seed: int = 0, options: FlowPlanOptions | None = None, **overrides):
    """A complete plan from an integral flow of the homes time-space model (see the module docstring).

    Parameters
    ----------
    instance : Instance
        Either maintenance rule, any number of maintenance stations.
    seed : int
        HiGHS ``random_seed`` of the MIP; the same seed gives the same plan
        whenever the time limit does not bind.
    options : FlowPlanOptions, optional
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
    lp, _, g = timespace_lp(instance, fleet=opts.fleet, fleet_row=opts.fleet_row, homes=True)
    log = [{"phase": "build", "seconds": round(time.perf_counter() - t0, 3), "arcs": int(lp.num_col_)}]
    status, x, dual, mip_s = _solve_mip(lp, opts, seed, opts.time_limit)
    bound = max(0, math.ceil(dual - 1e-6 * max(1.0, abs(dual)))) if math.isfinite(dual) else 0
    log.append({"phase": "mip", "seconds": round(time.perf_counter() - t0, 3), "status": status, "dual": dual})
    base = dict(status=status, bound=bound, arcs=int(lp.num_col_), rows=int(lp.num_row_), mip_seconds=mip_s,
                log=log)
    if x is None:
        return None, FlowPlanInfo(flow_km=None, empty_km=None, trains=None, gap=None, fleet_met=False, paths=0,
                                  over_limit=0, exchanges=0, repaired=0, added=0,
                                  seconds=time.perf_counter() - t0, **base)
    tkm = np.asarray(tt.km, dtype=np.int64)
    flow_km = int(round(float(np.dot(np.rint(x), g.cost))))
    once = params.maintenance_rule == "once"
    paths, counts = decompose_flow(g, x, tkm, int(params.l_max_km) if once else None)
    # a path without a trip (a train maintained at home and standing; only a fleet row makes one) is no cycle
    rows = [r for r in (path_cycle(g, p, tt.network.n_stations) for p in paths) if any(c >= 0 for c in r[1])]
    log.append({"phase": "decompose", "seconds": round(time.perf_counter() - t0, 3), "paths": len(paths), **counts})
    rows, repaired, added = _repair(instance, rows)
    log.append({"phase": "repair", "seconds": round(time.perf_counter() - t0, 3), "repaired": repaired,
                "added": added, "cycles": len(rows)})
    plan = CyclePool.from_cycles(tt, 2, rows).to_plan(range(len(rows))) if rows else None
    rep = validate(plan, tt, params) if plan is not None else None
    if rep is None or not rep.complete:
        return None, FlowPlanInfo(flow_km=flow_km, empty_km=None, trains=None, gap=None, fleet_met=False,
                                  paths=len(paths), repaired=repaired, added=added,
                                  seconds=time.perf_counter() - t0, **counts, **base)
    e, t = int(rep.empty_km), int(rep.trains)
    met = opts.fleet is None or (t == opts.fleet if opts.fleet_row == "eq" else t <= opts.fleet)
    gap = 0.0 if e <= bound else (e - bound) / e
    return plan, FlowPlanInfo(flow_km=flow_km, empty_km=e, trains=t, gap=gap, fleet_met=met, paths=len(paths),
                              repaired=repaired, added=added, seconds=time.perf_counter() - t0, **counts, **base)


def _repair(instance: Instance, rows: list) -> tuple[list, int, int]:
    """The validator's verdict on ``rows``; a rejected cycle's trips re-split, then every trip covered.

    Returns ``(rows, repaired, added)``: the cycles (each passed the
    validator, or left for :func:`~rsbench.solvers.construct._checked`,
    which validates them all again and covers what is left), the number of
    rejected cycles, and trips covered by the completion.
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
    for z in bad:
        seq = [c for c in z[1] if c >= 0]  # the path's trips, in time order
        cost, cycles = split_chain(D, seq)
        good += [(cyc[1], tuple(cyc[2]), tuple(cyc[3])) for cyc in cycles]
    covered = np.zeros(tt.n_trips, dtype=bool)
    for r in good:
        covered[[c for c in r[1] if c >= 0]] = True
    missing = int((~covered).sum())
    out, _ = _checked(instance, good, [])
    return out, n_bad, missing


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
