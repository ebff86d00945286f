r"""The restricted master of column generation, its column store and the cover MIP.

Columns are mode-2 cycles (:class:`~rsbench.solvers.pricing.PricedColumn`),
kept once each in a :class:`ColumnStore` with the arrays that branching
needs (each trip's predecessor and successor in its column, in the node
codes of :class:`~rsbench.solvers.pricing.ArcRules`). The restricted master
LP (:class:`RestrictedMaster`, HiGHS) is

.. math::

    \min \sum_j c_j x_j + A \sum_t a_t \quad \text{s.t.} \quad
    \sum_{j \ni t} x_j + a_t = 1 \;\; \forall t, \qquad x, a \ge 0,

over a subset of the store, ``c_j = k e_j + tau`` (``k`` the cost of an
empty km, 1 but for objectives without one, and ``tau`` the cost of a
train: the tie-break weight of the default objective) and one artificial
``a_t`` per trip of cost ``A``. With a fleet size ``m`` the master has one
more row, ``sum_j x_j + f_+ - f_- = m`` (``<= m`` with ``fleet_row="le"``),
whose two artificials ``f_+, f_-`` (cost ``A``) keep it feasible at every
node; its dual ``mu`` enters the pricing as a column cost ``tau - mu``.
The artificials only relax the master, so every Lagrangian bound computed from
its duals is valid; a column is switched off in a branch-and-price node by
an upper bound of 0.

:func:`cover_mip` solves the binary partitioning problem over given columns
in a *fresh* HiGHS (nothing warm-started but an optional incumbent via
``setSolution``). Its objective and bound are never used: the selection is
checked to be an exact cover and its cost recomputed from the columns (the
HiGHS 1.16 fault of issue 18: a MIP started from a solution can report an
objective and a bound below the true cost).
"""

from __future__ import annotations

import numpy as np

from ._highs import new_highs
from .pricing import PricedColumn

__all__ = ["ColumnStore", "RestrictedMaster", "LPSolution", "cover_mip", "is_exact_cover"]

#: HiGHS simplex strategy of the master LP (4: primal; added columns keep the basis primal feasible)
SIMPLEX_STRATEGY = 4


class ColumnStore:
    """Every column generated in a run, once each (identity: start and legs).

    Arrays (extended incrementally after :meth:`add`): ``empty_km``,
    ``start``, ``n_trips``; the trips of column ``j`` in driving order are
    ``trip_idx[trip_ptr[j]:trip_ptr[j+1]]`` with ``pred`` / ``succ`` the node
    code before and after each (``N + start`` at the ends) and ``col_of``
    the column of each entry.
    """

    _ARRAYS = ("empty_km", "start", "n_trips", "trip_ptr", "trip_idx", "pred", "succ", "col_of")

    def __init__(self, n_trips: int, n_stations: int):
        self.n = int(n_trips)
        self.k = int(n_stations)
        self.columns: list[PricedColumn] = []
        self.key_id: dict[tuple, int] = {}
        self._built = 0  # columns already in the arrays
        self._a = {name: np.zeros(0, dtype=np.int64) for name in self._ARRAYS}
        self._a["trip_ptr"] = np.zeros(1, dtype=np.int64)

    def __len__(self) -> int:
        return len(self.columns)

    def add(self, cols) -> list[int]:
        """Ids of ``cols`` in the store (new ones appended)."""
        ids = []
        for c in cols:
            key = (c.start, c.legs)
            j = self.key_id.get(key)
            if j is None:
                j = self.key_id[key] = len(self.columns)
                self.columns.append(c)
            ids.append(j)
        return ids

    def _extend(self) -> None:
        new = self.columns[self._built:]
        if not new:
            return
        n, a = self.n, self._a
        lens = np.array([len(c.trips) for c in new], dtype=np.int64)
        idx = np.fromiter((t for c in new for t in c.trips), dtype=np.int64, count=int(lens.sum()))
        start = np.array([c.start for c in new], dtype=np.int64)
        ptr = a["trip_ptr"][-1] + np.concatenate([[0], np.cumsum(lens)])
        ends = n + np.repeat(start, lens)
        pred = np.empty_like(idx)
        succ = np.empty_like(idx)
        if len(idx):
            pred[1:] = idx[:-1]
            succ[:-1] = idx[1:]
            loc = np.concatenate([[0], np.cumsum(lens)])
            first = loc[:-1][lens > 0]
            last = loc[1:][lens > 0] - 1
            pred[first] = ends[first]
            succ[last] = ends[last]
        col_of = np.repeat(np.arange(self._built, len(self.columns), dtype=np.int64), lens)
        parts = {"empty_km": np.array([c.empty_km for c in new], dtype=np.int64), "start": start, "n_trips": lens,
                 "trip_ptr": ptr[1:], "trip_idx": idx, "pred": pred, "succ": succ, "col_of": col_of}
        for name, v in parts.items():
            a[name] = np.concatenate([a[name], v])
        self._built = len(self.columns)

    def __getattr__(self, name):
        if name in ColumnStore._ARRAYS:
            if self._built < len(self.columns):
                self._extend()
            return self._a[name]
        raise AttributeError(name)

    def trips_of(self, j: int) -> tuple[int, ...]:
        return self.columns[j].trips


class LPSolution:
    """An optimal restricted-master LP: objective, row duals and the column values."""

    __slots__ = ("objective", "duals", "ids", "values", "artificial", "iterations", "fleet_dual", "fleet_art")

    def __init__(self, objective, duals, ids, values, artificial, iterations, fleet_dual=0.0, fleet_art=0.0):
        self.objective = float(objective)
        self.duals = duals  #: (N,) row duals pi
        self.ids = ids  #: store ids of the LP's columns
        self.values = values  #: their values
        self.artificial = artificial  #: (N,) artificial values
        self.iterations = int(iterations)
        self.fleet_dual = float(fleet_dual)  #: dual mu of the fleet-size row (0 without one)
        self.fleet_art = float(fleet_art)  #: value of its artificials f_+ + f_-

    @property
    def art_max(self) -> float:
        """The largest artificial value (trip rows and the fleet row)."""
        return max(float(self.artificial.max()) if len(self.artificial) else 0.0, self.fleet_art)

    def support(self, tol: float = 1e-9):
        """(store ids, values) of the columns above ``tol``."""
        m = self.values > tol
        return self.ids[m], self.values[m]


class RestrictedMaster:
    """The restricted master LP in HiGHS: rows = trips (then the fleet row), artificial columns first, then store columns.

    ``tau`` is the cost of a column (a train), ``km_cost`` that of an empty
    km; ``fleet`` (None: no row) the fleet size ``m`` of the row
    ``sum x = m`` (``fleet_row="eq"``) or ``sum x <= m`` (``"le"``).
    """

    def __init__(self, store: ColumnStore, tau: float, art_cost: float, max_lp_columns: int = 0,
                 km_cost: float = 1.0, fleet: int | None = None, fleet_row: str = "eq"):
        import highspy

        self.store = store
        self.n = store.n
        self.tau = float(tau)
        self.km_cost = float(km_cost)
        self.fleet = None if fleet is None else int(fleet)
        #: LP columns before the store's: one artificial per trip, two for the fleet row
        self.n_art = self.n + (2 if fleet is not None else 0)
        self.art_cost = float(art_cost)
        self.art_costs = np.full(self.n_art, self.art_cost)  #: per artificial column (trip rows, then the fleet row's)
        self.max_lp_columns = int(max_lp_columns)
        self.in_lp: list[int] = []  #: store id at LP position n + i
        self.lp_pos: dict[int, int] = {}
        self.upper = np.zeros(0)  #: current upper bound per LP position of store columns
        self.lower = np.zeros(0)
        self.purged = 0
        self.cold_retries = 0  #: solves repeated cold after HiGHS ended with status kUnknown
        self.iterations = 0
        self.h = new_highs()
        self.h.setOptionValue("simplex_strategy", SIMPLEX_STRATEGY)
        n = self.n
        ones = np.ones(n)
        self.h.addRows(n, ones, ones, 0, np.zeros(1, dtype=np.int32), np.zeros(0, dtype=np.int32), np.zeros(0))
        self.h.addCols(
            n, np.full(n, self.art_cost), np.zeros(n), np.full(n, highspy.kHighsInf), n,
            np.arange(n, dtype=np.int32), np.arange(n, dtype=np.int32), np.ones(n),
        )
        if self.fleet is not None:
            lo = float(self.fleet) if fleet_row == "eq" else -highspy.kHighsInf
            self.h.addRow(lo, float(self.fleet), 0, np.zeros(0, dtype=np.int32), np.zeros(0))
            self.h.addCols(2, np.full(2, self.art_cost), np.zeros(2), np.full(2, highspy.kHighsInf), 2,
                           np.arange(2, dtype=np.int32), np.full(2, n, dtype=np.int32), np.array([1.0, -1.0]))
        self._mask = None  #: allowed(store id array) -> bool array, the current node's rule
        self._bounds_changed = False

    # columns ---------------------------------------------------------------
    def cost(self, ids) -> np.ndarray:
        return self.km_cost * self.store.empty_km[np.asarray(ids, dtype=np.int64)] + self.tau

    def add(self, ids) -> int:
        """Put store columns ``ids`` into the LP (those not in it yet); returns how many."""
        import highspy

        new = [int(j) for j in dict.fromkeys(ids) if int(j) not in self.lp_pos]
        if not new:
            return 0
        st = self.store
        starts, idx = [], []
        for j in new:
            starts.append(len(idx))
            idx += sorted(st.columns[j].trips)
            if self.fleet is not None:
                idx.append(self.n)  # the fleet row
        m = len(new)
        ub = np.full(m, highspy.kHighsInf)
        if self._mask is not None:
            ub[~self._mask(np.array(new, dtype=np.int64))] = 0.0
        self.h.addCols(
            m, np.array([self.km_cost * st.columns[j].empty_km + self.tau for j in new], dtype=np.float64),
            np.zeros(m), ub,
            len(idx), np.array(starts, dtype=np.int32), np.array(idx, dtype=np.int32), np.ones(len(idx)),
        )
        for j in new:
            self.lp_pos[j] = len(self.in_lp)
            self.in_lp.append(j)
        self.upper = np.concatenate([self.upper, ub])
        self.lower = np.concatenate([self.lower, np.zeros(m)])
        return m

    def solve(self, time_limit: float | None = None, interior: bool = False) -> LPSolution | None:
        """LP optimum, or None when HiGHS stopped without one (time limit).

        ``interior``: by the interior point method without crossover (no
        basis; central duals, which stabilise column generation); otherwise
        by the simplex method, warm from the last basis.
        """
        if time_limit is not None:  # HiGHS compares its limit with the run time summed over every run()
            self.h.setOptionValue("time_limit", self.h.getRunTime() + max(float(time_limit), 0.01))
        if interior:
            self.h.setOptionValue("solver", "ipm")
            self.h.setOptionValue("run_crossover", "off")
        else:
            self.h.setOptionValue("solver", "simplex")
            # after bound changes the basis stays dual feasible: dual simplex; after new columns: primal
            self.h.setOptionValue("simplex_strategy", 1 if self._bounds_changed else SIMPLEX_STRATEGY)
            self._bounds_changed = False
        self.h.run()
        status = str(self.h.getModelStatus())
        if status == "HighsModelStatus.kUnknown" and not interior:
            # simplex trouble from the warm basis (seen once in a branch node of DB 2019): once more, cold, dual
            self.h.clearSolver()
            self.h.setOptionValue("simplex_strategy", 1)
            self.h.run()
            status = str(self.h.getModelStatus())
            self.cold_retries += 1
        if status != "HighsModelStatus.kOptimal":
            if "TimeLimit" in status or "IterationLimit" in status:
                return None
            raise RuntimeError(f"restricted master LP: HiGHS status {status}")
        sol = self.h.getSolution()
        info = self.h.getInfo()
        self.iterations = int(info.simplex_iteration_count) + int(info.ipm_iteration_count)
        n, na = self.n, self.n_art
        val = np.array(sol.col_value, dtype=np.float64)
        ids = np.array(self.in_lp, dtype=np.int64)
        # the objective recomputed from the values, never read from the solver
        objective = float(self.art_costs @ val[:na]) + float(self.cost(ids) @ val[na:])
        dual = np.array(sol.row_dual, dtype=np.float64)
        out = LPSolution(objective, dual[:n], ids, val[na:], val[:n], self.iterations,
                         fleet_dual=dual[n] if na > n else 0.0, fleet_art=float(val[n:na].sum()))
        if self.max_lp_columns and len(self.in_lp) > self.max_lp_columns:
            self._purge(val, np.array(sol.col_dual, dtype=np.float64))
        return out

    def _purge(self, val: np.ndarray, dual: np.ndarray) -> None:
        """Drop the nonbasic columns of largest reduced cost down to 2/3 of the cap.

        They stay in the store (the MIP sees them) and come back if priced
        again; the basis stays valid (only nonbasic columns at 0 go).
        """
        n = self.n_art
        pos = np.arange(len(self.in_lp))
        cand = pos[(val[n:] <= 1e-9) & (dual[n:] > 1e-6) & (self.lower <= 0)]
        n_drop = min(len(cand), len(self.in_lp) - (2 * self.max_lp_columns) // 3)
        if n_drop <= 0:
            return
        drop = np.sort(cand[np.argsort(-dual[n:][cand], kind="stable")[:n_drop]])
        self.h.deleteCols(len(drop), (n + drop).astype(np.int32))
        keep = np.ones(len(self.in_lp), dtype=bool)
        keep[drop] = False
        self.in_lp = [j for j, k in zip(self.in_lp, keep) if k]
        self.lp_pos = {j: i for i, j in enumerate(self.in_lp)}
        self.upper = self.upper[keep]
        self.lower = self.lower[keep]
        self.purged += int(n_drop)

    # bounds ----------------------------------------------------------------
    def set_art_cost(self, cost: float) -> None:
        self.art_cost = float(cost)
        n = self.n_art
        self.art_costs = np.full(n, self.art_cost)
        self.h.changeColsCost(n, np.arange(n, dtype=np.int32), self.art_costs)

    def set_trip_art_costs(self, costs) -> None:
        """Cost ``u_t`` of each trip's artificial column: the dual box ``pi_t <= u_t`` (the fleet row's stay)."""
        costs = np.asarray(costs, dtype=np.float64)
        if costs.shape != (self.n,):
            raise ValueError(f"costs: expected shape ({self.n},), got {costs.shape}")
        self.art_costs[: self.n] = costs
        self.art_cost = float(self.art_costs.max())
        self.h.changeColsCost(self.n, np.arange(self.n, dtype=np.int32), costs)

    def _apply(self, lower: np.ndarray, upper: np.ndarray) -> None:
        changed = np.flatnonzero((lower != self.lower) | (upper != self.upper))
        if len(changed):
            self._bounds_changed = True
            self.h.changeColsBounds(len(changed), (self.n_art + changed).astype(np.int32), lower[changed],
                                    upper[changed])
        self.lower, self.upper = lower, upper

    def restrict(self, mask) -> None:
        """Switch off every LP column for which ``mask(store ids)`` is False (None: all on)."""
        import highspy

        self._mask = mask
        ids = np.array(self.in_lp, dtype=np.int64)
        upper = np.full(len(ids), highspy.kHighsInf)
        if mask is not None and len(ids):
            upper[~mask(ids)] = 0.0
        self._apply(self.lower.copy(), upper)

    def fix(self, ids) -> None:
        """Fix store columns ``ids`` (in the LP) at 1."""
        lower = self.lower.copy()
        lower[[self.lp_pos[int(j)] for j in ids]] = 1.0
        self._apply(lower, self.upper)

    def release(self) -> None:
        """Undo :meth:`fix`."""
        self._apply(np.zeros(len(self.in_lp)), self.upper)


def is_exact_cover(store: ColumnStore, ids, n_trips: int) -> bool:
    """Whether columns ``ids`` cover every trip exactly once."""
    ids = np.asarray(ids, dtype=np.int64)
    cnt = np.zeros(n_trips, dtype=np.int64)
    for j in ids:
        cnt[list(store.columns[int(j)].trips)] += 1
    return bool(np.all(cnt == 1))


def cover_mip(store: ColumnStore, ids, n_trips: int, tau: float, time_limit: float, seed: int,
              start=None, km_cost: float = 1.0, fleet: int | None = None, fleet_row: str = "eq",
              proof: bool = False):
    """A cheapest exact cover by the store columns ``ids`` within ``time_limit`` (store ids), or None.

    Column cost ``km_cost * e_j + tau``; ``fleet``: the fleet-size row of
    :class:`RestrictedMaster`. A fresh HiGHS MIP (``mip_rel_gap`` 0); ``start`` (store ids of a known
    cover) is passed with ``setSolution``. HiGHS's objective and bound are
    not used: the answer is returned only when it is an exact cover, and its
    cost is for the caller to recompute.

    With ``proof=True`` (a cold solve: ``start`` must be None) returns
    ``(selection, proven)``: ``proven`` is True when HiGHS ended optimal,
    that is, no exact cover by ``ids`` costs less than ``selection``, or
    (``selection`` None) none exists.
    """
    import highspy

    if proof and start is not None:
        raise ValueError("start: a proof needs a cold solve, expected None")
    ids = np.asarray(ids, dtype=np.int64)
    if len(ids) == 0 or time_limit <= 0:
        return (None, False) if proof else None
    h = new_highs()
    h.setOptionValue("time_limit", max(float(time_limit), 0.05))
    h.setOptionValue("random_seed", int(seed))
    h.setOptionValue("mip_rel_gap", 0.0)
    h.setOptionValue("presolve", "off")  # HiGHS 1.16 presolve ignores the time limit on such pools (README)
    n = len(ids)
    ones = np.ones(n_trips)
    h.addRows(n_trips, ones, ones, 0, np.zeros(1, dtype=np.int32), np.zeros(0, dtype=np.int32), np.zeros(0))
    if fleet is not None:
        h.addRow(float(fleet) if fleet_row == "eq" else -highspy.kHighsInf, float(fleet), 0,
                 np.zeros(0, dtype=np.int32), np.zeros(0))
    starts, idx = [], []
    for j in ids:
        starts.append(len(idx))
        idx += sorted(store.columns[int(j)].trips)
        if fleet is not None:
            idx.append(n_trips)
    cost = float(km_cost) * store.empty_km[ids] + float(tau)
    h.addCols(n, cost.astype(np.float64), np.zeros(n), np.ones(n), len(idx), np.array(starts, dtype=np.int32),
              np.array(idx, dtype=np.int32), np.ones(len(idx)))
    h.changeColsIntegrality(n, np.arange(n, dtype=np.int32), np.array([highspy.HighsVarType.kInteger] * n))
    if start is not None:
        where = {int(j): i for i, j in enumerate(ids)}
        x0 = np.zeros(n)
        ok = True
        for j in start:
            if int(j) in where:
                x0[where[int(j)]] = 1.0
            else:
                ok = False
        if ok:
            sol = highspy.HighsSolution()
            sol.col_value = list(map(float, x0))
            sol.value_valid = True
            h.setSolution(sol)
    h.run()
    status = str(h.getModelStatus())
    info = h.getInfo()
    sel = None
    if info.primal_solution_status == 2:  # kSolutionStatusFeasible
        x = np.array(h.getSolution().col_value)
        sel = ids[x > 0.5]
        if not is_exact_cover(store, sel, n_trips):
            sel = None
        elif fleet is not None and (len(sel) > fleet or (fleet_row == "eq" and len(sel) != fleet)):
            sel = None
    if not proof:
        return sel
    proven = (status == "HighsModelStatus.kOptimal" and sel is not None) or status == "HighsModelStatus.kInfeasible"
    return sel, proven
