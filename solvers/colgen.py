"""Set partitioning over all mode-2 cycles by column generation.

The model (README "Problem semantics", mode 2) is

.. math::

    \\min \\sum_j e_j x_j \\quad \\text{s.t.} \\quad
    \\sum_{j \\ni t} x_j = 1 \\;\\; \\forall t, \\qquad x_j \\in \\{0, 1\\},

over *every* feasible mode-2 cycle ``j`` (``e_j`` its empty km), which is
never enumerated. The restricted master LP runs in HiGHS (highspy, columns
added incrementally and re-solved warm from the previous basis by the primal
simplex); it starts from one artificial column per trip, so it is feasible
from the first round, and from the columns of a greedy cover built by the
pricing (:meth:`ColumnGeneration.initial_cover`). The artificial cost starts
near the cost of one empty leg and is raised only while artificials stay in
the LP optimum. Duals ``pi_t`` of the rows drive the pricing
(:mod:`rsbench.solvers.pricing`), a resource-constrained shortest path per
start station that returns many columns of negative reduced cost per round;
by default every round is exact. Wentges dual smoothing prices at a convex
combination of the LP duals and the best-bound duals, falling back to the LP
duals on a mis-price. Beyond ``max_lp_columns`` the nonbasic columns of
largest reduced cost leave the LP (they stay available to the MIP).

The bound
---------
For any duals ``pi`` and any integer plan ``x`` (``sum_j |j| x_j = N``, so at
most ``N`` cycles), ``sum_j e_j x_j = sum_t pi_t + sum_j rc_j x_j >=
sum_t pi_t + N min(0, rc_min)`` where ``rc_min`` is the least reduced cost of
*any* cycle -- exactly what an exact pricing round computes. This Lagrangian
bound is evaluated after every exact round; when the pricing proves
``rc_min >= 0`` it is the LP optimum itself. Empty km are integers, so the
reported bound is its ceiling (less a 1e-6 safety margin). It is valid with
artificial columns still in the LP: those only relax the master further.

The integer plan
----------------
Price-and-branch: a MIP in HiGHS over all generated columns. If a gap above
``gap`` remains, a *dive* follows: fix the LP columns at 1 and the largest
fractional one, forbid their trips in the pricing, re-generate columns to LP
optimality on the rest, repeat until the LP is integral; every column met on
the way joins the pool and the MIP is solved once more over all of them.
The dive improves the incumbent, never the bound (no branch-and-price tree).
Among plans of equal empty km the one with the fewest trains is then chosen,
by a second MIP over the generated columns (``sum_j x_j`` subject to
``sum_j e_j x_j <= E``): a tie-break within the generated columns, not a
proof over all cycles.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from ..formulations.pool import CyclePool
from ._highs import new_highs
from ..instances.model import Instance
from .pricing import PricedColumn, PricingNetwork, price
from .result import Result, Status, relative_gap

__all__ = ["ColgenOptions", "run_colgen", "ColumnGeneration"]

#: share of the time limit the root column generation may use
ROOT_SHARE = 0.7
#: HiGHS simplex strategy of the master LP (4: primal; added columns keep the basis primal feasible)
SIMPLEX_STRATEGY = 4


def _version() -> str:
    try:
        import numba

        h = new_highs()
        return f"highspy {h.versionMajor()}.{h.versionMinor()}.{h.versionPatch()}, numba {numba.__version__}"
    except Exception:  # pragma: no cover
        return "highspy"


@dataclass(frozen=True)
class ColgenOptions:
    """Knobs of :func:`run_colgen` (all checked on construction).

    Attributes
    ----------
    time_limit : float
        Wall seconds for the whole run.
    gap : float
        Target relative gap ``(objective - bound) / objective``; below it the
        run stops and reports OPTIMAL.
    max_columns : int
        Columns added per pricing round.
    heuristic_labels : int
        Label cap per node in the heuristic rounds (0: every round exact).
    dive : bool
        Dive when the MIP over the generated columns leaves a gap.
    tie_break_trains : bool
        Prefer fewer trains among plans of equal empty km (generated columns).
    smoothing : float
        Wentges dual smoothing weight ``alpha`` of the stability center (0: off).
    max_lp_columns : int
        When the master LP holds more columns, the nonbasic ones of largest
        reduced cost are dropped from the LP down to 2/3 of it (0: never);
        the final MIP still sees every generated column.
    """

    time_limit: float = 60.0
    gap: float = 1e-3
    max_columns: int = 300
    heuristic_labels: int = 0
    dive: bool = True
    tie_break_trains: bool = True
    smoothing: float = 0.5
    max_lp_columns: int = 6000

    def __post_init__(self):
        if not (isinstance(self.smoothing, (int, float)) and 0 <= self.smoothing < 1):
            raise ValueError(f"smoothing: expected 0 <= alpha < 1, got {self.smoothing!r}")
        if not (isinstance(self.time_limit, (int, float)) and self.time_limit > 0):
            raise ValueError(f"time_limit: expected seconds > 0, got {self.time_limit!r}")
        if not (isinstance(self.gap, (int, float)) and 0 <= self.gap < 1):
            raise ValueError(f"gap: expected 0 <= gap < 1, got {self.gap!r}")
        for name, lo in (("max_columns", 1), ("heuristic_labels", 0), ("max_lp_columns", 0)):
            v = getattr(self, name)
            if not isinstance(v, (int, np.integer)) or isinstance(v, bool) or v < lo:
                raise ValueError(f"{name}: expected a whole number >= {lo}, got {v!r}")


@dataclass
class _Master:
    """The restricted master LP in HiGHS: rows = trips, columns appended."""

    n_trips: int
    big: float
    max_lp_columns: int = 0  #: purge nonbasic columns beyond this many (0: never)
    h: object = None
    columns: list = field(default_factory=list)  #: every PricedColumn generated (ids = positions)
    key_id: dict = field(default_factory=dict)  #: (start, legs) -> column id
    lp_set: set = field(default_factory=set)  #: ids in the LP
    in_lp: list = field(default_factory=list)  #: column id at LP position n_trips + i
    fixed: set = field(default_factory=set)
    purged: int = 0

    def __post_init__(self):
        import highspy

        self.h = new_highs()
        self.h.setOptionValue("simplex_strategy", SIMPLEX_STRATEGY)
        n = self.n_trips
        ones = np.ones(n)
        self.h.addRows(n, ones, ones, 0, np.zeros(1, dtype=np.int32), np.zeros(0, dtype=np.int32), np.zeros(0))
        # artificial column per trip: feasibility from round one
        self.h.addCols(
            n, np.full(n, self.big), np.zeros(n), np.full(n, highspy.kHighsInf), n,
            np.arange(n, dtype=np.int32), np.arange(n, dtype=np.int32), np.ones(n),
        )

    def add(self, cols: list[PricedColumn]) -> int:
        """Append columns not in the LP (new ones, or purged ones priced again); returns how many."""
        import highspy

        ids: list[int] = []
        for c in cols:
            key = (c.start, c.legs)
            j = self.key_id.get(key)
            if j is None:
                j = self.key_id[key] = len(self.columns)
                self.columns.append(c)
            elif j in self.lp_set:
                continue
            self.lp_set.add(j)
            ids.append(j)
        if not ids:
            return 0
        starts, idx = [], []
        for j in ids:
            starts.append(len(idx))
            idx += sorted(self.columns[j].trips)
        m = len(ids)
        self.h.addCols(
            m, np.array([self.columns[j].empty_km for j in ids], dtype=np.float64), np.zeros(m),
            np.full(m, highspy.kHighsInf), len(idx), np.array(starts, dtype=np.int32),
            np.array(idx, dtype=np.int32), np.ones(len(idx)),
        )
        self.in_lp += ids
        return m

    def solve(self) -> tuple[float, np.ndarray, np.ndarray]:
        """LP optimum: (objective, row duals, x) with ``x[:N]`` the artificials, ``x[N + id]`` column ``id``."""
        self.h.run()
        status = self.h.getModelStatus()
        if str(status) not in ("HighsModelStatus.kOptimal",):
            raise RuntimeError(f"restricted master LP: HiGHS status {status}")
        sol = self.h.getSolution()
        info = self.h.getInfo()
        obj = float(info.objective_function_value)
        self.iterations = int(info.simplex_iteration_count)
        n = self.n_trips
        val = np.array(sol.col_value, dtype=np.float64)
        x = np.zeros(n + len(self.columns))
        x[:n] = val[:n]
        x[n + np.array(self.in_lp, dtype=np.int64)] = val[n:]
        if self.max_lp_columns and len(self.in_lp) > self.max_lp_columns:
            self._purge(val, np.array(sol.col_dual, dtype=np.float64))
        return obj, np.array(sol.row_dual, dtype=np.float64), x

    def _purge(self, val: np.ndarray, dual: np.ndarray) -> None:
        """Drop the nonbasic columns of largest reduced cost down to 2/3 of the cap.

        They stay in :attr:`columns` (the final MIP sees them) and may come
        back if priced again; the basis stays valid (only nonbasic columns at 0 go).
        """
        n = self.n_trips
        pos = np.arange(len(self.in_lp))
        ids = np.array(self.in_lp, dtype=np.int64)
        cand = pos[(val[n:] <= 1e-9) & (dual[n:] > 1e-6) & ~np.isin(ids, list(self.fixed))]
        n_drop = min(len(cand), len(self.in_lp) - (2 * self.max_lp_columns) // 3)
        if n_drop <= 0:
            return
        drop = np.sort(cand[np.argsort(-dual[n:][cand], kind="stable")[:n_drop]])
        self.h.deleteCols(len(drop), (n + drop).astype(np.int32))
        keep = np.ones(len(self.in_lp), dtype=bool)
        keep[drop] = False
        self.lp_set.difference_update(int(j) for j in ids[drop])
        self.in_lp = [int(j) for j in ids[keep]]
        self.purged += int(n_drop)

    def set_big(self, big: float) -> None:
        """Change the cost of the artificial columns."""
        self.big = float(big)
        n = self.n_trips
        self.h.changeColsCost(n, np.arange(n, dtype=np.int32), np.full(n, self.big))

    def _position(self, col_id: int) -> int:
        return self.n_trips + self.in_lp.index(int(col_id))

    def fix(self, col_ids) -> None:
        """Fix columns (by id) at 1."""
        for j in col_ids:
            self.fixed.add(int(j))
            self.h.changeColBounds(self._position(j), 1.0, 1.0)

    def release(self) -> None:
        """Undo :meth:`fix`."""
        for j in self.fixed:
            self.h.changeColBounds(self._position(j), 0.0, math.inf)
        self.fixed.clear()


def _mip(columns: list[PricedColumn], n_trips: int, time_limit: float, seed: int,
         objective: str = "empty", cap: float | None = None, start: np.ndarray | None = None):
    """Binary set partitioning over ``columns``; returns (selected indices, status, bound)."""
    import highspy

    h = new_highs()
    h.setOptionValue("time_limit", max(float(time_limit), 0.5))
    h.setOptionValue("random_seed", int(seed))
    h.setOptionValue("mip_rel_gap", 0.0)
    h.setOptionValue("mip_abs_gap", 1.0 - 1e-6)  # integral objective: a gap below 1 is optimality
    n = len(columns)
    ones = np.ones(n_trips)
    h.addRows(n_trips, ones, ones, 0, np.zeros(1, dtype=np.int32), np.zeros(0, dtype=np.int32), np.zeros(0))
    starts, idx = [], []
    for c in columns:
        starts.append(len(idx))
        idx += sorted(c.trips)
    cost = np.array([c.empty_km for c in columns], dtype=np.float64)
    obj = cost if objective == "empty" else np.ones(n)
    h.addCols(n, obj, np.zeros(n), np.ones(n), len(idx), np.array(starts, dtype=np.int32),
              np.array(idx, dtype=np.int32), np.ones(len(idx)))
    h.changeColsIntegrality(n, np.arange(n, dtype=np.int32), np.array([highspy.HighsVarType.kInteger] * n))
    if cap is not None:
        h.addRow(-highspy.kHighsInf, float(cap), n, np.arange(n, dtype=np.int32), cost)
    if start is not None:
        sol = highspy.HighsSolution()
        sol.col_value = list(map(float, start))
        sol.value_valid = True
        h.setSolution(sol)
    h.run()
    info = h.getInfo()
    status = str(h.getModelStatus()).split(".")[-1]
    if info.primal_solution_status != 2:  # kSolutionStatusFeasible
        return None, status, float(info.mip_dual_bound)
    x = np.array(h.getSolution().col_value)
    return np.flatnonzero(x > 0.5), status, float(info.mip_dual_bound)


class ColumnGeneration:
    """One column-generation run over an instance (see the module docstring)."""

    def __init__(self, instance: Instance, options: ColgenOptions, seed: int = 0):
        self.instance = instance
        self.options = options
        self.seed = int(seed)
        self.net = PricingNetwork.from_instance(instance)
        n = instance.timetable.n_trips
        self.n = n
        # artificial cost: starts near the cost of one empty leg, so the duals
        # stay on the scale of empty km; raised while artificials stay in the
        # LP optimum (any cost keeps the bound valid: artificials only relax)
        self.big_final = float(2 * instance.params.l_max_km + 1)
        self.master = _Master(n, big=float(min(self.big_final, 2 * int(instance.network.km.max()))),
                              max_lp_columns=options.max_lp_columns)
        self.log: list[dict] = []
        self.best_bound = -math.inf
        self.lp_obj = math.inf
        self.converged = False
        self.t0 = time.perf_counter()

    def elapsed(self) -> float:
        return time.perf_counter() - self.t0

    def left(self) -> float:
        return self.options.time_limit - self.elapsed()

    # ------------------------------------------------------------------
    def initial_cover(self, deadline: float) -> np.ndarray | None:
        """A greedy complete plan from the pricing; its columns start the master.

        Repeatedly price with ``pi_t = 2 km_t`` on the uncovered trips (so the
        reduced cost is minus the paper's weight ``2 full_km - empty_km``) and
        take the returned columns, best first, that are disjoint from what is
        covered. Returns the master column indices of the plan, or None when
        some trip stayed uncovered (the artificial columns then cover it).
        """
        allowed = np.ones(self.n, dtype=bool)
        pi = 2.0 * self.instance.timetable.km.astype(np.float64)
        chosen: list[int] = []
        while allowed.any() and self.elapsed() < deadline:
            res = price(self.net, np.where(allowed, pi, 0.0), allowed=allowed, max_columns=self.options.max_columns)
            if not res.columns:
                break
            self.master.add(res.columns)
            for c in res.columns:
                if all(allowed[t] for t in c.trips):
                    chosen.append(self.master.key_id[(c.start, c.legs)])
                    allowed[list(c.trips)] = False
            self.log.append({"phase": "greedy", "t": round(self.elapsed(), 3), "columns": len(self.master.columns),
                             "uncovered": int(allowed.sum())})
        return None if allowed.any() else np.array(chosen, dtype=np.int64)

    def generate(self, allowed: np.ndarray | None = None, deadline: float | None = None, phase: str = "root"):
        """Column generation to LP optimality (or the deadline); returns (obj, duals, x, proven).

        Dual smoothing (Wentges): pricing runs at ``alpha * center + (1 -
        alpha) * pi``, the center being the duals of the best Lagrangian bound
        so far; columns negative at the LP duals ``pi`` are added. When none
        is (a mis-price), the round is repeated at ``pi`` itself, so the run
        only stops after an exact round at the LP duals finds nothing.
        """
        opt = self.options
        deadline = self.options.time_limit if deadline is None else deadline
        heuristic = opt.heuristic_labels > 0
        center, center_lb = None, -math.inf
        while True:
            t_lp = time.perf_counter()
            obj, pi, x = self.master.solve()
            t_lp = time.perf_counter() - t_lp
            if allowed is not None:
                pi = np.where(allowed, pi, 0.0)
            if self.elapsed() > deadline:
                return obj, pi, x, False
            exact = not heuristic
            alpha = opt.smoothing if (center is not None and exact) else 0.0
            t_pr = time.perf_counter()
            while True:
                pis = pi if alpha == 0 else alpha * center + (1 - alpha) * pi
                res = price(self.net, pis, allowed=allowed, max_labels=0 if exact else opt.heuristic_labels,
                            max_columns=opt.max_columns)
                lb = float(pis.sum()) + self.n * min(0.0, res.min_rc)
                if exact:
                    if allowed is None:
                        self.best_bound = max(self.best_bound, lb)
                    if lb > center_lb:
                        center, center_lb = pis.copy(), lb
                cols = [c for c in res.columns if c.empty_km - float(pi[list(c.trips)].sum()) < -1e-6]
                if cols or alpha == 0:
                    break
                alpha = 0.0  # mis-price: retry at the LP duals
            t_pr = time.perf_counter() - t_pr
            added = self.master.add(cols)
            entry = {"phase": phase, "t": round(self.elapsed(), 3), "lp": obj, "exact": exact, "alpha": alpha,
                     "min_rc": res.min_rc, "added": added, "columns": len(self.master.columns),
                     "labels": res.n_labels, "lp_s": round(t_lp, 4), "iters": self.master.iterations,
                     "price_s": round(t_pr, 4)}
            if exact:
                entry["lagrangian"] = lb
            self.log.append(entry)
            if added == 0:
                if exact and allowed is None and np.any(x[: self.n] > 1e-6) and self.master.big < self.big_final:
                    self.master.set_big(min(4 * self.master.big, self.big_final))
                    center, center_lb = None, -math.inf
                    continue
                if exact:
                    return obj, pi, x, True
                heuristic = False  # confirm with an exact round
            else:
                heuristic = opt.heuristic_labels > 0

    # ------------------------------------------------------------------
    def bound(self) -> float:
        """Integer lower bound on the empty km (ceil of the best Lagrangian bound)."""
        if not math.isfinite(self.best_bound):
            return 0.0
        return float(max(0, math.ceil(self.best_bound - 1e-6)))

    def dive(self, deadline: float) -> np.ndarray | None:
        """Fix-and-regenerate dive; returns the plan it ends in (column indices) or None.

        Every round: column generation to LP optimality over the trips not yet
        covered by fixed columns, then fix the columns at 1 and the largest
        fractional one (on large LPs the largest tenth of the fractional
        columns, pairwise disjoint). Ends when the LP is integral (a plan), when it needs
        an artificial column (a dead end), or at the deadline. The columns it
        meets stay in the master for the final MIP.
        """
        n_art = self.n
        allowed = np.ones(self.n, dtype=bool)
        fixed: list[int] = []
        plan = None
        while self.elapsed() < deadline:
            obj, pi, x, proven = self.generate(allowed=allowed, deadline=deadline, phase="dive")
            if np.any(x[:n_art] > 1e-6):
                break  # artificial columns needed: the fixing went wrong
            xr = x[n_art:]
            frac = np.flatnonzero((xr > 1e-6) & (xr < 1 - 1e-6))
            if len(frac) == 0:
                plan = np.flatnonzero(xr > 0.5)
                break
            fix = [int(j) for j in np.flatnonzero(xr >= 1 - 1e-6) if j not in fixed]
            # the largest fractional columns, pairwise disjoint: one, or a tenth
            # of the fractional ones on large LPs (fewer regeneration rounds)
            taken = np.zeros(self.n, dtype=bool)
            want = max(1, len(frac) // 10)
            for j in frac[np.argsort(-xr[frac], kind="stable")]:
                t = list(self.master.columns[int(j)].trips)
                if not taken[t].any():
                    fix.append(int(j))
                    taken[t] = True
                    want -= 1
                    if want == 0:
                        break
            self.master.fix(fix)
            fixed += fix
            for j in fix:
                allowed[list(self.master.columns[j].trips)] = False
        self.master.release()
        return plan


def run_colgen(
    instance: Instance,
    *,
    seed: int = 0,
    time_limit: float = 60.0,
    gap: float = 1e-3,
    max_columns: int = 300,
    heuristic_labels: int = 0,
    dive: bool = True,
    tie_break_trains: bool = True,
    smoothing: float = 0.5,
    max_lp_columns: int = 6000,
) -> Result:
    """Minimum-empty-km complete plan by column generation and price-and-branch.

    Parameters
    ----------
    instance : Instance
    seed : int
        HiGHS ``random_seed`` of the MIPs (the column generation itself is
        deterministic).
    time_limit : float
        Wall seconds for the whole run.
    gap : float
        Target relative gap; the run stops once ``(objective - bound) /
        objective <= gap``.
    max_columns, heuristic_labels, dive, tie_break_trains, smoothing, max_lp_columns
        See :class:`ColgenOptions`.

    Returns
    -------
    Result
        ``objective`` the empty km of the plan, ``bound`` the proven lower
        bound (see the module docstring), status OPTIMAL when the gap is
        within ``gap``, LIMIT when time ran out first (plan and bound kept),
        INFEASIBLE when some trip is in no feasible cycle. ``raw`` holds the
        round log, ``lp_bound`` (the converged LP value, None if not
        converged), ``lagrangian_bound``, ``n_columns``, ``mip_status``,
        ``dived``, ``trains``.
    """
    if not isinstance(instance, Instance):
        raise TypeError(f"instance: expected an Instance, got {type(instance).__name__}")
    opts = ColgenOptions(time_limit=time_limit, gap=gap, max_columns=max_columns,
                         heuristic_labels=heuristic_labels, dive=dive, tie_break_trains=tie_break_trains, smoothing=smoothing,
                         max_lp_columns=max_lp_columns)
    wall0 = time.perf_counter()
    cpu0 = time.process_time()
    cg = ColumnGeneration(instance, opts, seed)
    tt = instance.timetable
    raw: dict = {"dived": False}
    greedy = cg.initial_cover(deadline=0.2 * opts.time_limit)
    # the root may use 70 % of the time: the rest is kept for the dive and the MIP
    obj_lp, pi, x, proven = cg.generate(deadline=ROOT_SHARE * opts.time_limit)
    if proven:
        cg.converged = True
        cg.lp_obj = obj_lp
    art = x[: cg.n]
    raw["artificial_in_lp"] = float(art.sum())
    bound = cg.bound()

    def finish(status, sel, termination, mip_status=""):
        res = Result("colgen", status, termination=termination, version=_version())
        res.bound = bound
        res.raw = raw
        raw.update(
            log=cg.log, lp_bound=cg.lp_obj if cg.converged else None, lagrangian_bound=cg.best_bound,
            n_columns=len(cg.master.columns), purged=cg.master.purged, mip_status=mip_status,
        )
        if sel is not None:
            cols = [cg.master.columns[j] for j in sel]
            pool = CyclePool.from_cycles(tt, 2, [(c.start, c.legs, c.maint_stop) for c in cols])
            res.plan = pool.to_plan(range(len(cols)))
            res.objective = float(sum(c.empty_km for c in cols))
            raw["trains"] = len(cols)
            res.metrics = _metrics(res.plan, instance)
        res.seconds = time.perf_counter() - wall0
        res.cpu_seconds = time.process_time() - cpu0
        return res

    cols = cg.master.columns
    covered = np.zeros(cg.n, dtype=bool)
    for c in cols:
        covered[list(c.trips)] = True
    if proven and not covered.all():
        t = int(np.flatnonzero(~covered)[0])
        return finish(Status.INFEASIBLE, None, f"trip {tt.ids[t]!r} is in no feasible cycle")
    if not covered.all():
        return finish(Status.LIMIT, None, "time limit before every trip was in a column")

    cost = lambda sel: float(sum(cols[j].empty_km for j in sel))  # noqa: E731
    xr = x[cg.n :]
    sel, best, mip_status = None, None, ""
    if greedy is not None:
        sel, best = greedy, cost(greedy)
        raw["source"] = "greedy"
    if raw["artificial_in_lp"] <= 1e-6 and np.all((xr < 1e-6) | (xr > 1 - 1e-6)):
        lp_sel = np.flatnonzero(xr > 0.5)  # the LP solution is integral
        if best is None or cost(lp_sel) < best:
            sel, best = lp_sel, cost(lp_sel)
            raw["source"] = "lp"
    if (best is None or relative_gap(best, bound) > opts.gap) and opts.dive and cg.left() > 1:
        raw["dived"] = True
        t_dive = time.perf_counter()
        d = cg.dive(deadline=cg.elapsed() + 0.5 * cg.left())
        raw["dive_s"] = time.perf_counter() - t_dive
        cols = cg.master.columns
        if d is not None and (best is None or cost(d) < best):
            sel, best = d, cost(d)
            raw["source"] = "dive"
    if (best is None or relative_gap(best, bound) > opts.gap) and cg.left() > 0.5:
        t_mip = time.perf_counter()
        start = None
        if sel is not None:
            start = np.zeros(len(cols))
            start[sel] = 1
        sel2, mip_status, _ = _mip(cols, cg.n, max(cg.left(), 1.0), seed, start=start)
        raw["mip_s"] = time.perf_counter() - t_mip
        if sel2 is not None and (best is None or cost(sel2) < best):
            sel, best = sel2, cost(sel2)
            raw["source"] = "mip"
    if sel is None:
        return finish(Status.LIMIT, None, f"no integer plan over the generated columns (MIP {mip_status})")
    t_tb = time.perf_counter()
    if opts.tie_break_trains and cg.left() > 0.5:
        start = np.zeros(len(cols))
        start[sel] = 1
        sel3, _, _ = _mip(cols, cg.n, min(max(cg.left(), 1.0), 10.0), seed,
                          objective="trains", cap=best + 0.5, start=start)
        if sel3 is not None and len(sel3) <= len(sel) and sum(cols[j].empty_km for j in sel3) <= best:
            sel = sel3
    raw["tie_break_s"] = time.perf_counter() - t_tb
    g = relative_gap(best, bound)
    if g is not None and g <= opts.gap:
        return finish(Status.OPTIMAL, sel, f"gap {g:.2e} <= {opts.gap:g}", mip_status)
    why = "LP converged" if cg.converged else "time limit during column generation"
    return finish(Status.LIMIT, sel, f"gap {g:.2e} > {opts.gap:g} ({why})", mip_status)


def _metrics(plan, instance: Instance) -> dict:
    try:
        from ..formulations.validate import validate
    except ImportError:  # pragma: no cover
        return {}
    rep = validate(plan, instance.timetable, instance.params)
    return {
        "empty_km": rep.empty_km, "full_km": rep.full_km, "trains": rep.trains, "weight": rep.weight,
        "complete": rep.complete, "valid": rep.valid, "violations": list(rep.violations),
    }
