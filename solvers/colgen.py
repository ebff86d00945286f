r"""Set partitioning over all mode-2 cycles by branch-and-price.

The model (README "Problem semantics", mode 2) orders complete plans by
(empty km, then trains), like the partitioning ILP of
:mod:`rsbench.formulations.setpartition`:

.. math::

    \min \sum_j \big(e_j + \tau\big) x_j \quad \text{s.t.} \quad
    \sum_{j \ni t} x_j = 1 \;\; \forall t, \qquad x_j \in \{0, 1\},

over *every* feasible mode-2 cycle ``j`` (``e_j`` its empty km), which is
not enumerated (except, within a budget, by the reduced-cost enumeration
below); ``tau = 1/(N+1)`` for ``N`` trips (0 with
``tie_break_trains=False``). A plan of ``E`` empty km and ``T`` trains costs
``E + tau T`` and ``1 <= T <= N``, so the integer ``C = (N+1) E + T``
orders plans exactly by (E, T); any lower bound ``B`` on the cost gives
``C >= ceil((N+1) B)`` and ``E >= ceil(((N+1) B - N) / (N+1))``.

Objectives and the fleet row
----------------------------
``objective`` (``ColgenOptions``) chooses what the plan minimises, with the
ILPs' semantics (:mod:`rsbench.formulations.objective`):
:meth:`~rsbench.formulations.objective.Objective.form` gives the combined
value as ``C = k E + b T`` (for ``empty-km``: ``k = N+1, b = 1``; for
``trains``: ``k = 1, b = E_cap + 1`` with ``E_cap = N l_max`` above any
plan's empty km; for ``cost``: ``k = (N+1) c_E, b = (N+1) c_T + 1``). The
master and the pricing work in units of ``C / k`` (km; ``C / scale`` when
``k = 0``): column cost ``e_j + tau`` with ``tau = b / k``, so the default
is the model above, float for float. ``fleet = m`` adds the row ``sum_j x_j
= m`` (or ``<= m``) to the master; its dual ``mu`` is a column cost in the
pricing (``tau - mu``) and a term ``m mu`` in the bound
(:meth:`BranchAndPrice.lagrangian`), and every incumbent must meet it.

Column generation
-----------------
The restricted master LP (:mod:`rsbench.solvers.master`, HiGHS) starts from
the columns of a complete plan of short cycles (:meth:`BranchAndPrice.
trivial_plan`: each trip alone where the semantics allow it, otherwise a
cheap cycle through it), so it is feasible from the first round; one
artificial column per trip stays as a fallback for branch nodes. Duals
``pi`` drive the pricing (:mod:`rsbench.solvers.pricing`), a resource-
constrained shortest path per start station, priced in parallel threads.
Wentges smoothing prices at ``alpha * center + (1 - alpha) * pi``, the
center being the duals of the best Lagrangian bound so far, and falls back
to ``pi`` on a mis-price; with ``heuristic_labels > 0`` rounds with a label
cap come first and an exact round confirms. At the root the trip artificials
cost ``y_t + delta`` (``transport_box``): a dual box around the
transportation duals ``y`` (:meth:`BranchAndPrice.transport_box`, dual
feasible: :mod:`rsbench.formulations.bounds`), widened x4 while an
artificial stays in a converged LP. Beyond ``max_lp_columns`` the
nonbasic columns of largest reduced cost leave the LP (they stay in the
store for the MIP and the pool).

The bound
---------
For any duals ``pi`` and any plan ``x`` with ``n_s`` cycles starting at
``s``, ``sum_j c_j x_j = sum_t pi_t + sum_j rc_j x_j >= sum_t pi_t + sum_s
n_s min(0, rc_s)``, ``rc_s`` the least reduced cost of a cycle from ``s``
(exact pricing computes it). With ``n_s <= U_s`` (trips departing from
``s``; ``N`` at the maintenance station, where a cycle may start with an
empty leg) and ``sum_s n_s <= N``, the worst case is filled greedily, most
negative ``rc_s`` first: the Lagrangian bound, valid for every node whose
decisions the pricing respected, whatever the master LP is (artificial
columns included). Bounds come from these duals only, never from a MIP.

Branch-and-price
----------------
Arc branching (:mod:`rsbench.solvers.branching`): the most fractional arc
flow of the node's LP (consecutive trips, or a start station and the first
or last trip) is forbidden in one child and forced in the other; the
pricing respects the decisions (:class:`~rsbench.solvers.pricing.ArcRules`)
and the master switches incompatible columns off. Integral arc flows give
an integer plan of the LP's cost. Node selection ``"depth"`` continues with
the forcing child and restarts from the best bound when a node closes;
``"best"`` always takes the best bound. The global bound is the least bound
of the open nodes.

Reduced-cost enumeration
------------------------
When the root has converged with a gap, the full mode-2 enumeration is run
once within ``enum_cycles`` cycles (and a tenth of the time left). At the
root's duals ``pi`` every plan no worse than the incumbent ``z`` uses only
cycles of reduced cost at most ``z - LB(pi)``; a cold partitioning MIP over
those proves the optimum when it ends optimal (its status is the proof;
the plan's cost is recomputed, no objective or bound is read). It runs only
while the filter keeps at most ``ENUM_KEEP * N`` cycles (tried again when the
incumbent improves); otherwise, or over the budget, the tree goes on
(:meth:`BranchAndPrice.enumerate_gap`).

Incumbents
----------
The trivial plan first; then the construction heuristic's plan
(:mod:`rsbench.solvers.construct`: successor matching, split DP and window
re-matching, no LP; with ``construct``), whose cycles are also columns of the
master from its first LP; then integral node LPs, a fix-and-price dive at the
root (fix the LP's 1-columns and the largest fractional ones, forbid their
trips in the pricing, re-generate), and periodic restricted-master MIPs over
all stored columns (a fresh HiGHS with a short limit, started from the
incumbent). Every incumbent is checked to be an exact cover and its cost is
recomputed from its columns, never read from a solver.
"""

from __future__ import annotations

import dataclasses
import heapq
import math
import os
import time
from dataclasses import dataclass

import numpy as np

from ..formulations.enumerate import EnumerationBudgetError, enumerate_cycles
from ..formulations.enumerate import warm_up as warm_up_enumeration
from ..formulations.objective import CombinedForm, Objective
from ..formulations.bounds import transport_bound, transport_duals
from ..formulations.timespace import by_groups, by_home, timespace_bound, timespace_network
from ..formulations.pool import CyclePool
from ..instances.args import fraction, one_of, optional_whole, seconds, whole
from ..instances.model import Instance
from . import branching
from ._highs import new_highs
from .options import Options, make_options
from .master import ColumnStore, RestrictedMaster, cover_mip, is_exact_cover
from .construct import construct_plan, price_cover
from .pricing import (ArcRules, PricedColumn, PricingNetwork, _empty_km, check_maintenance_rule, maintenance_stops,
                      price, single_trip_columns, warm_up)
from .result import Result, Status

__all__ = ["ColgenOptions", "run_colgen", "solve_colgen", "priced_pool", "BranchAndPrice"]

NODE_SELECTIONS = ("depth", "best")
#: the fleet-size row: ``sum x = fleet`` or ``sum x <= fleet``
FLEET_ROWS = ("eq", "le")
IPM = False
#: the root may also claim convergence when its LP value is within the tolerance of the node's best Lagrangian bound
#: (sound, but off: with the transportation probe's bound it ends DB 2019 5 hubs' root before the trains
#: tie-break is priced, and the tree then took 458+ nodes and 499-600 s where the full root closes at 1 node
#: in 40 s; README "The root with the transportation duals")
BEST_BOUND_CONVERGENCE = False
#: how the root's master LPs are solved (``ColgenOptions.root_lp``)
ROOT_LPS = ("simplex", "ipm")
#: a dive stops generating columns once its LP is within this relative gap of its Lagrangian bound
DIVE_TOLERANCE = 1e-3
#: LP rounding (a cheap incumbent) every this many column-generation rounds
ROUNDING_ROUNDS = 5
#: pricing rounds of the greedy start at most
GREEDY_ROUNDS = 10
#: label cap per node of the greedy start's pricing (a heuristic: no bound is read from it). Exact, one call
#: on generate_sized(3200, 13) took 90 s and 4.7 GiB (154.7 M labels); capped at 64, 9.8 s and 0.7 GiB
GREEDY_LABELS = 64
#: shares of the time left that the reduced-cost enumeration may spend enumerating, and on its MIP
ENUM_SHARE, ENUM_MIP_SHARE = 0.1, 0.75
#: the enumeration's MIP runs only over at most this many cycles per trip (measured: 63 N closed in 7 s,
#: 616 N not in 48 s; the tree closed that case in 2 nodes)
ENUM_KEEP = 100
#: per-trip bonus (km) and pricing rounds of the transportation warm start (:meth:`BranchAndPrice.transport_warm`)
WARM_BONUS, WARM_ROUNDS = 5.0, 10
#: exact pricings of each scaled-dual bound probe (:meth:`BranchAndPrice.scaled_bound`)
PROBE_STEPS = 4


def _version() -> str:
    try:
        import numba

        h = new_highs()
        return f"highspy {h.versionMajor()}.{h.versionMinor()}.{h.versionPatch()}, numba {numba.__version__}"
    except Exception:  # pragma: no cover
        return "highspy"


@dataclass(frozen=True)
class ColgenOptions(Options):
    """Options of :func:`run_colgen` (the one place of their defaults; checked on construction).

    Attributes
    ----------
    time_limit : float
        Wall seconds for the whole run (compiling the pricing kernels is
        done before the clock starts).
    gap : float
        Target relative gap of the combined objective ``C = (N+1) E + T``
        (of ``E`` with ``tie_break_trains=False``); 0 proves the optimum.
    max_columns : int
        Columns added per pricing round (0: ``max(300, N // 2)``).
    heuristic_labels : int
        Label cap of the heuristic pricing rounds (0: every round exact).
    dive : bool
        Dive at the root when a gap is left.
    enum_cycles : int
        Budget (cycles) of the reduced-cost enumeration after the root
        (:meth:`BranchAndPrice.enumerate_gap`; 0: off).
    branching : bool
        Branch-and-price; False stops after the root and the heuristics.
    node_selection : {"depth", "best"}
        Depth first along the forcing child with best-bound restarts, or
        best bound.
    tie_break_trains : bool
        Among plans of equal empty km prefer fewer trains (``tau = 1/(N+1)``).
    smoothing : float
        Wentges dual smoothing weight ``alpha`` of the stability center (0: off).
    max_lp_columns : int
        Columns in the master LP beyond which nonbasic ones of largest
        reduced cost are dropped to 2/3 of it (they stay in the store;
        0: ``max(3000, 6 N)``).
    threads : int
        Start stations priced in parallel (0: every core); the result does
        not depend on it.
    mip_seconds : float
        Time limit of each restricted-master MIP.
    mip_rounds : int
        Column-generation rounds between two periodic MIPs (doubled after
        each MIP that found nothing better); rounds, not seconds, so that
        the same seed gives the same plan whenever no time limit binds.
    objective : {"empty-km", "trains", "cost"}
        What the plan minimises, with the ILPs' semantics
        (:mod:`rsbench.formulations.objective`): empty km then trains (the
        default), trains then empty km, or ``train_cost * trains + km_cost *
        empty_km`` (ties by trains for whole-number weights). ``gap`` is
        relative to that objective's combined value ``C``.
    train_cost, km_cost : float or None
        The weights of ``objective="cost"`` (finite, >= 0, not both 0;
        refused with the other objectives).
    fleet : int or None
        The fleet-size row in the master (None: none): plans of exactly
        ``fleet`` trains (``fleet_row="eq"``) or at most that many (``"le"``).
    fleet_row : {"eq", "le"}
    dual_box : float
        Boxstep stabilisation: the artificial columns' cost (an upper bound
        on every dual ``pi_t``) starts at ``dual_box * E_inc / N``, the
        incumbent's empty km per trip after the greedy start, and is
        multiplied by 4 whenever the LP converges with an artificial column
        above 0, and restored once the root converges (0: off, the cost
        starts near two empty legs).
    probe_rounds : int
        A scaled-dual bound probe (:meth:`BranchAndPrice.scaled_bound`) in
        the root's first exact round and then every this many exact rounds
        while the bound is weak (0: off).
    transport : bool
        Start the root with the transportation bound
        (:func:`~rsbench.formulations.bounds.transport_bound`).
    construct : bool
        Start from the plan of the construction heuristic
        (:func:`~rsbench.solvers.construct.construct_plan`, no LP): its
        cycles join the master as columns before the first LP, its plan is
        the first incumbent when it beats the trivial plan.
    construct_share : float
        Share of ``time_limit`` the construction heuristic may spend.
    construct_min_trips : int
        The construction start runs only on instances of at least this many
        trips (0: always). Below, the root LP converges in seconds and the
        heuristic only costs time: paper-190 seeds 0 and 1 took 5.9 s and
        2.7 s with it against 1.8 s and 1.5 s without (README).
    transport_center : bool
        Start the root's Wentges smoothing at the transportation duals
        (:func:`~rsbench.formulations.bounds.transport_duals`, dual
        feasible: their Lagrangian bound is the transportation bound), so
        the first exact pricing is pulled toward them; with ``smoothing``
        0 it does nothing.
    partial_pricing : int
        Partial pricing: after a full exact round, price only the start
        stations whose least reduced cost was negative, for at most this
        many rounds in a row and until they find no column; then a full
        round, which alone gives a Lagrangian bound or a convergence claim
        (0: every round prices every station).
    transport_warm : bool
        Warm-start the root LP with the columns of least slack at the
        transportation duals (:meth:`BranchAndPrice.transport_warm`); off
        where the transportation bound is 0.
    transport_box : float
        A dual box around the transportation duals at the root
        (:meth:`BranchAndPrice.transport_box`): trip duals at most this
        many km above them, widened x4 whenever the LP converges with an
        artificial column above 0 (0: off).
    root_lp : {"simplex", "ipm"}
        How the root's master LPs are solved: HiGHS's primal simplex, warm
        from the last basis, or its interior point method without
        crossover (central duals; dives and branch nodes always use the
        simplex, the first of them cold).
    transport_probe : bool
        The root's bound probes search the segment from the transportation
        duals to the LP duals instead of the ray from 0
        (:meth:`BranchAndPrice.scaled_bound` with ``origin``).
    timespace : bool
        Start the root with the time-space bound as well
        (:func:`~rsbench.formulations.timespace.timespace_bound` with
        ``homes``: maintenance, times and homes seen, equal to the
        set-partitioning LP where the km limit does not bind), the larger
        of the two; its seconds count in ``time_limit``.
    timespace_share : float
        Share of ``time_limit`` the time-space LP may take (stopped by it,
        it claims no bound).
    timespace_min_trips : int
        The time-space bound is computed only on instances of at least this
        many trips (0: always); below, the root LP converges in seconds.
    timespace_max_arcs : int
        The one-commodity LP runs first; then the LP with one copy per
        maintenance station and one for the other homes
        (:func:`~rsbench.formulations.timespace.by_groups`), then the
        home-station LP, each only up to this many arcs: an LP stopped by
        its time limit has no usable duals, hence no bound (README "The
        time-space bound" has the measured times).
    flow : bool
        Start from the plan of the time-space flow MIP
        (:func:`~rsbench.solvers.flowplan.flow_plan`, after the
        construction start and from its plan): its cycles join the master
        as columns, its plan is an incumbent when it is better. On by
        default; with ``flow_min_trips`` and ``flow_large_only`` it runs only
        where the root converges poorly without it (db-13hub-2d at 600 s:
        42,219 km / 200 trains against 102,446 / 332 without it).
    flow_share : float
        Share of ``time_limit`` the flow MIP may spend.
    flow_min_trips : int
        The flow start runs only on instances of at least this many trips
        (0: always).
    flow_large_only : bool
        The flow start runs only where the homes time-space network has more
        than ``timespace_max_arcs`` arcs (its model is then the grouped or
        the one-commodity network, :func:`~rsbench.solvers.flowplan.flow_network`).
    timespace_center : bool
        The root's dual point (the Wentges centre, the ``transport_box``
        centre, the ``transport_warm`` pricing point and the probes'
        origin) is the time-space LP's duals folded into master duals
        (:func:`~rsbench.formulations.timespace.timespace_duals`,
        :meth:`BranchAndPrice.timespace_point`) instead of the
        transportation duals: the duals of the best LP that ``timespace``
        solved anyway, no second solve. Needs ``timespace``; falls back to
        the transportation duals where that LP gave no duals.
    timespace_center_min_trips : int
        Trips below which ``timespace_center`` does nothing (0: always):
        DB 2019 5 hubs (623 trips) is optimal sooner without it (README
        "The root from the time-space duals").
    timespace_box : float
        Where the root's dual point is the time-space point
        (``timespace_center``), the width of the dual box around it in km
        instead of ``transport_box`` (the same box:
        :meth:`BranchAndPrice.transport_box`; 0: no box).
    """

    time_limit: float = 60.0
    gap: float = 1e-3
    max_columns: int = 0
    heuristic_labels: int = 0
    dive: bool = True
    enum_cycles: int = 1_000_000
    branching: bool = True
    node_selection: str = "depth"
    tie_break_trains: bool = True
    smoothing: float = 0.5
    max_lp_columns: int = 0
    threads: int = 0
    mip_seconds: float = 5.0
    mip_rounds: int = 20
    objective: str = "empty-km"
    train_cost: float | None = None
    km_cost: float | None = None
    fleet: int | None = None
    fleet_row: str = "eq"
    dual_box: float = 0.0
    probe_rounds: int = 10
    transport: bool = True
    construct: bool = True
    construct_share: float = 0.1
    construct_min_trips: int = 500
    transport_center: bool = False
    partial_pricing: int = 0
    transport_warm: bool = False
    transport_box: float = 20.0
    root_lp: str = "simplex"
    transport_probe: bool = True
    timespace: bool = True
    timespace_share: float = 0.3
    timespace_min_trips: int = 500
    timespace_max_arcs: int = 250_000
    flow: bool = True
    flow_share: float = 0.3
    flow_min_trips: int = 500
    flow_large_only: bool = True
    timespace_center: bool = True
    timespace_center_min_trips: int = 700
    timespace_box: float = 5.0

    def __post_init__(self):
        seconds(self.time_limit, "time_limit", hint="whole run")
        fraction(self.gap, "gap")
        fraction(self.smoothing, "smoothing")
        fraction(self.construct_share, "construct_share", lo_open=True)
        fraction(self.timespace_share, "timespace_share", lo_open=True)
        seconds(self.mip_seconds, "mip_seconds")
        for name in ("dual_box", "transport_box", "timespace_box"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise ValueError(f"{name}: expected a finite number >= 0, got {v!r}")
        for name in ("max_columns", "heuristic_labels", "max_lp_columns", "threads", "enum_cycles", "probe_rounds",
                     "construct_min_trips", "partial_pricing", "timespace_min_trips",
                     "timespace_max_arcs"):
            whole(getattr(self, name), name, 0)
        whole(self.mip_rounds, "mip_rounds", 1)
        for name in ("dive", "branching", "tie_break_trains", "transport", "construct", "transport_center",
                     "transport_warm", "transport_probe", "timespace"):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(f"{name}: expected True or False, got {getattr(self, name)!r}")
        one_of(self.node_selection, "node_selection", NODE_SELECTIONS)
        obj = self.objective_spec()  # checks objective, train_cost and km_cost
        if not self.tie_break_trains and obj.name != "empty-km":
            raise ValueError(f"tie_break_trains: False is only for objective 'empty-km', got {obj.name!r}")
        optional_whole(self.fleet, "fleet", 1)
        one_of(self.fleet_row, "fleet_row", FLEET_ROWS)
        one_of(self.root_lp, "root_lp", ROOT_LPS)
        if not isinstance(self.flow, bool):
            raise ValueError(f"flow: expected True or False, got {self.flow!r}")
        fraction(self.flow_share, "flow_share", lo_open=True)
        whole(self.flow_min_trips, "flow_min_trips", 0)
        if not isinstance(self.flow_large_only, bool):
            raise ValueError(f"flow_large_only: expected True or False, got {self.flow_large_only!r}")
        if not isinstance(self.timespace_center, bool):
            raise ValueError(f"timespace_center: expected True or False, got {self.timespace_center!r}")
        whole(self.timespace_center_min_trips, "timespace_center_min_trips", 0)

    def objective_spec(self) -> Objective:
        """The :class:`~rsbench.formulations.objective.Objective` of these options."""
        return Objective(self.objective, self.train_cost, self.km_cost)


#: flow_plan's networks as the steps of BranchAndPrice.timespace_bound
FLOW_STEPS = {"one": "one", "groups": "depots", "homes": "homes"}


@dataclass
class _NodeLP:
    """What column generation at one node ended with."""

    lp: object  #: LPSolution of the last master solve (None if none)
    bound: float  #: best Lagrangian bound of the node (objective units)
    converged: bool  #: the last exact pricing at the LP duals found no column
    pruned: bool  #: the bound reached the cutoff


class BranchAndPrice:
    """One run over an instance (see the module docstring).

    ``store``: a :class:`~rsbench.solvers.master.ColumnStore` of an earlier
    run over the same instance to start from (its columns are feasible
    cycles whatever the objective or fleet size); ``warm``: store ids to put
    into the master LP at the start.
    """

    def __init__(self, instance: Instance, options: ColgenOptions, seed: int = 0, store: ColumnStore | None = None,
                 warm=()):
        self.t0 = time.perf_counter()
        self.instance = instance
        self.options = options
        self.seed = int(seed)
        self.net = PricingNetwork.from_instance(instance)
        n, k = self.net.n_trips, self.net.n_stations
        self.n, self.k = n, k
        self.objective = options.objective_spec()
        #: no plan has more empty km: at most N cycles of at most l_max km each (rule "once")
        self.empty_cap = n * int(instance.params.l_max_km)
        # C = km E + train T; the LP's units are C / scale (km, or trains when an empty km costs nothing)
        self.form = (self.objective.form(n, self.empty_cap) if options.tie_break_trains
                     else CombinedForm(1.0, 0.0, 1.0, 0.0, None, True))
        self.scale = self.form.km if self.form.km > 0 else self.form.scale
        self.km_cost = self.form.km / self.scale  # 1.0 whenever an empty km costs
        self.tau = self.form.train / self.scale  # the cost of a column (default: 1 / (N+1))
        self.fleet = options.fleet
        self.threads = options.threads or (os.cpu_count() or 1)
        self.max_cols = options.max_columns or max(300, n // 2)
        if store is not None and (store.n, store.k) != (n, k):
            raise ValueError(f"store: holds columns of {store.n} trips and {store.k} stations, expected {n} and {k}")
        self.store = ColumnStore(n, k) if store is None else store
        # artificial cost near two empty legs: keeps the duals on the scale of empty km (raised when needed)
        art = float(min(2 * instance.params.l_max_km, 2 * int(instance.network.km.max())) + 1)
        art = max(art * self.km_cost + (self.tau if self.tau >= 1 else 0.0), 2 * self.tau)  # above any column's cost
        self.master = RestrictedMaster(self.store, self.tau, art_cost=art,
                                       max_lp_columns=options.max_lp_columns or max(3000, 6 * n),
                                       km_cost=self.km_cost, fleet=options.fleet, fleet_row=options.fleet_row)
        self.master.add(warm)
        caps = self.net.origin_count.astype(np.float64).copy()
        caps[self.net.maint_mask] = n  # a cycle from a maintenance station may start with empty legs
        self.caps = np.minimum(caps, n)
        self.no_rules = ArcRules.none(n, k)
        #: combined value above every plan's: at most N cycles and :func:`_plan_empty_km_cap` empty km
        self.plan_cap = self.combined(_plan_empty_km_cap(instance), n)
        self.incumbent: np.ndarray | None = None
        self.inc_cost = (math.inf, math.inf)  # (E, T)
        self.inc_source = ""
        self.root_bound = -math.inf
        self.global_bound = -math.inf  # objective units
        self.root_lp = None
        self.converged_root = False
        self.log: list[dict] = []
        self.stats = {"nodes": 0, "pruned": 0, "integral_nodes": 0, "mip_runs": 0, "max_depth": 0,
                      "art_raises": 0, "open_at_end": 0, "trivial_multi": 0}
        self.rounds = 0  # column-generation rounds so far (every phase)
        self.last_mip_round = 0
        self.mip_interval = options.mip_rounds
        self.last_duals = None
        self.last_mu = 0.0
        self.stop_reason = ""
        self.enum = None  # reduced-cost enumeration: None not run, False done or over budget, else its arrays
        self.enum_z = math.inf  # incumbent value at its last filter

    # ------------------------------------------------------------------ time
    def elapsed(self) -> float:
        return time.perf_counter() - self.t0

    def left(self) -> float:
        return self.options.time_limit - self.elapsed()

    # ------------------------------------------------------------------ units
    def combined(self, e: float, t: float) -> float:
        """The combined value ``C`` of a plan with ``e`` empty km and ``t`` trains."""
        return self.form.combined(e, t)

    def int_bound(self, b: float) -> float:
        """Least combined value ``C`` not excluded by the bound ``b`` in LP units (whole when the form is exact)."""
        if math.isinf(b):
            return b
        v = b * self.scale
        if not self.form.exact:
            return v
        return float(math.ceil(v - 1e-6 - 1e-12 * abs(v)))

    def fleet_ok(self, trains: int) -> bool:
        """Whether a plan of ``trains`` cycles satisfies the fleet-size row (always without one)."""
        if self.fleet is None:
            return True
        return trains == self.fleet if self.options.fleet_row == "eq" else trains <= self.fleet

    def col_cost(self, y: np.ndarray) -> float:
        """The pricing's column cost at duals ``y`` (``tau - mu`` with a fleet row, ``mu = y[N]``)."""
        return self.tau if self.fleet is None else self.tau - float(y[self.n])

    def reduced_cost(self, c, y: np.ndarray) -> float:
        """Reduced cost of column ``c`` at duals ``y`` (trip duals, then ``mu`` with a fleet row)."""
        return self.km_cost * c.empty_km + self.col_cost(y) - float(y[list(c.trips)].sum())

    def lp_value(self, e: float, t: float) -> float:
        """A plan's cost in LP units (the master's column costs summed): ``km_cost e + tau t``."""
        return self.km_cost * e + self.tau * t

    def root_duals(self) -> np.ndarray:
        """The root LP's duals as the pricing takes them: trip duals, then ``mu`` with a fleet row."""
        lp = self.root_lp
        if self.fleet is None:
            return lp.duals
        mu = lp.fleet_dual if self.options.fleet_row == "eq" else min(lp.fleet_dual, 0.0)
        return np.append(lp.duals, mu)

    @property
    def inc_combined(self) -> float:
        return math.inf if self.incumbent is None else self.combined(*self.inc_cost)

    def closed(self, bound: float) -> bool:
        """Whether a node (or the run) with objective bound ``bound`` cannot improve the incumbent enough.

        Without an incumbent: whether ``bound`` exceeds the cost of every
        possible plan (:attr:`plan_cap`), which proves that the node has no
        complete plan at all.
        """
        c = self.inc_combined
        if not math.isfinite(c):
            return self.int_bound(bound) > self.plan_cap
        return c - self.int_bound(bound) <= self.options.gap * c

    # ------------------------------------------------------------------ incumbent
    def offer(self, ids, source: str) -> bool:
        """Take ``ids`` (store ids) as the incumbent if it is an exact cover better than the current one."""
        if ids is None:
            return False
        ids = np.unique(np.asarray(ids, dtype=np.int64))
        if not is_exact_cover(self.store, ids, self.n) or not self.fleet_ok(len(ids)):
            return False
        e = float(self.store.empty_km[ids].sum())  # recomputed from the columns, never from a solver
        t = float(len(ids))
        if self.combined(e, t) < self.inc_combined:
            self.incumbent, self.inc_cost, self.inc_source = ids, (e, t), source
            self.log.append({"phase": "incumbent", "t": round(self.elapsed(), 3), "source": source,
                             "empty_km": e, "trains": t})
            return True
        return False

    # ------------------------------------------------------------------ start
    def trivial_plan(self) -> np.ndarray | None:
        """A complete plan of short cycles: each trip alone where possible, a cheap cycle through the rest.

        See :meth:`complete`; returns store ids, or None if some trip could
        not be covered that way.
        """
        t = self.elapsed()
        self.single = single_trip_columns(self.net, threads=self.threads)
        self.no_single = np.array([c is None for c in self.single])
        plan = self.complete(np.zeros(0, dtype=np.int64), timed=False)  # the first plan: never cut short
        self.stats["trivial_multi"] = 0 if plan is None else int(sum(len(self.store.trips_of(j)) > 1 for j in plan))
        self.log.append({"phase": "trivial", "t": round(self.elapsed(), 3), "seconds": round(self.elapsed() - t, 3),
                         "no_single": int(self.no_single.sum()), "complete": plan is not None})
        return plan

    def construct_start(self) -> None:
        """The construction heuristic's cycles as columns, and its plan (completed) as an incumbent.

        Runs :func:`~rsbench.solvers.construct.construct_plan` for
        ``construct_share * time_limit`` seconds (with ``construct``, on at
        least ``construct_min_trips`` trips); every
        cycle it returns passed the validator and is stored with its
        canonical maintenance stops (:func:`~rsbench.solvers.pricing.maintenance_stops`).
        Trips it leaves out are covered by :meth:`complete`.
        """
        opt = self.options
        if not opt.construct or self.n < opt.construct_min_trips:
            return
        t = self.elapsed()
        res = construct_plan(self.instance, seed=self.seed, time_limit=opt.construct_share * opt.time_limit)
        ids = self.add_rows(res.rows)
        better = self.offer(self.complete(ids), "construct")
        self.log.append({"phase": "construct", "t": round(self.elapsed(), 3), "seconds": round(self.elapsed() - t, 3),
                         "columns": len(ids), "empty_km": res.empty_km, "trains": res.trains,
                         "complete": res.complete, "improved": better})

    def add_rows(self, rows) -> list:
        """Validated cycles ``(start, leg codes, stops)`` into the store and the master; their store ids.

        Each is stored with its canonical maintenance stops
        (:func:`~rsbench.solvers.pricing.maintenance_stops`).
        """
        cols = []
        for start, legs, _ in rows:
            stops = maintenance_stops(self.net, start, legs)
            if stops is None:  # pragma: no cover - the validator passed it; the two readings disagree
                continue
            e = _empty_km(self.net, legs)
            cols.append(PricedColumn(int(start), tuple(int(c) for c in legs), stops[0], e, 0.0,
                                     stops if self.net.interval else ()))
        ids = self.store.add(cols)
        self.master.add(ids)
        return ids

    def flow_start(self) -> None:
        """The time-space flow MIP's cycles as columns, and its plan (completed) as an incumbent.

        Runs :func:`~rsbench.solvers.flowplan.flow_plan` for ``flow_share *
        time_limit`` seconds (with ``flow``, on at least ``flow_min_trips``
        trips), with the fleet row of the run and from the incumbent's
        cycles (the construction start's, where it ran); every plan it
        returns passed the validator. Its bound (the MIP's dual bound over the
        network it chose, :func:`~rsbench.solvers.flowplan.flow_network`) stands in
        for the same network's LP in :meth:`timespace_bound`. With
        ``flow_large_only`` it runs only where the homes network has more
        than ``timespace_max_arcs`` arcs (where :meth:`timespace_bound`
        solves the homes LP, the root converges well without it). It does not
        run where the incumbent already meets the transportation bound.
        """
        from .flowplan import flow_network, flow_plan

        opt = self.options
        if not opt.flow or self.n < opt.flow_min_trips or self.left() <= 0:
            return
        if opt.flow_large_only and flow_network(self.instance, "auto", opt.timespace_max_arcs)[0] == "homes":
            return
        if self.incumbent is not None and self.inc_cost[0] <= transport_bound(self.instance.timetable) * (1.0 + opt.gap):
            return  # the plan already meets the transportation bound (as in relaxation_bound): no better flow
        t = self.elapsed()
        start = None
        if self.incumbent is not None:
            cols = [self.store.columns[int(j)] for j in self.incumbent]
            start = [(c.start, c.legs, c.stops) for c in cols]
        plan, info = flow_plan(self.instance, seed=self.seed, start=start, threads=1,
                               time_limit=min(opt.flow_share * opt.time_limit, max(self.left(), 0.01)),
                               max_arcs=opt.timespace_max_arcs,
                               fleet=opt.fleet, fleet_row=opt.fleet_row)
        better = False
        ids: list = []
        if info.bound > 0:  # the same LP as a step of timespace_bound's (its bound or better): not solved twice
            self.flow_lp = {FLOW_STEPS[info.network]: info.bound}
        if plan is not None:
            ids = self.add_rows(info.cycles)
            better = self.offer(self.complete(ids), "flow")
        self.log.append({"phase": "flow", "t": round(self.elapsed(), 3), "seconds": round(self.elapsed() - t, 3),
                         "columns": len(ids), "empty_km": info.empty_km, "trains": info.trains,
                         "bound": info.bound, "status": info.status, "improved": better})

    def complete(self, chosen, timed: bool = True) -> np.ndarray | None:
        """Complete disjoint columns ``chosen`` (store ids) to a plan.

        Each uncovered trip goes alone in its cheapest single-trip cycle. A
        trip without one (for example one arriving too late to return empty
        before the end of the period) gets the cycle of least empty km that
        covers the most such trips among the uncovered ones (pricing with
        duals ``2 l_max + 1`` on them, -1 on the other uncovered trips).
        Returns store ids, or None when that fails.
        """
        chosen = [int(j) for j in chosen]
        used = np.zeros(self.n, dtype=bool)
        for j in chosen:
            used[list(self.store.trips_of(j))] = True
        cols = price_cover(self.net, self.single, used, threads=self.threads,
                           more=(lambda: self.left() > 0) if timed else None)
        if cols is None:
            return None
        ids = self.store.add(cols)
        self.master.add(ids)
        return np.array(chosen + ids, dtype=np.int64)

    def greedy_cover(self, deadline: float) -> np.ndarray | None:
        """The paper's greedy by the pricing: duals ``2 km_t`` on the uncovered trips, disjoint columns best first.

        The reduced cost is then minus the paper's weight ``2 full_km -
        empty_km``; every returned column joins the master, the chosen ones
        are completed by :meth:`complete`. A round starts only while twice
        the longest round so far fits before ``deadline`` (one more round and
        the completion, which costs about a round).
        """
        allowed = np.ones(self.n, dtype=bool)
        pi = 2.0 * self.instance.timetable.km.astype(np.float64)
        chosen: list[int] = []
        longest = 0.0  # the longest round so far: a round and the completion after it must fit the deadline
        for _ in range(GREEDY_ROUNDS):
            t = self.elapsed()
            if not allowed.any() or t + 2.0 * longest >= deadline:
                break
            res = price(self.net, np.where(allowed, pi, 0.0), allowed=allowed, max_columns=self.max_cols,
                        max_labels=GREEDY_LABELS, threads=self.threads)
            if not res.columns:
                break
            ids = self.store.add(res.columns)
            self.master.add(ids)
            for c, j in zip(res.columns, ids):
                if allowed[list(c.trips)].all():
                    chosen.append(j)
                    allowed[list(c.trips)] = False
            longest = max(longest, self.elapsed() - t)
        return self.complete(chosen)

    def round_lp(self, lp, source: str = "rounding") -> None:
        """LP rounding: the support's columns by decreasing value while disjoint, then :meth:`complete`."""
        ids, x = lp.support(1e-6)
        taken = np.zeros(self.n, dtype=bool)
        chosen = []
        for j in ids[np.argsort(-x, kind="stable")]:
            t = list(self.store.trips_of(int(j)))
            if not taken[t].any():
                taken[t] = True
                chosen.append(int(j))
        self.offer(self.complete(chosen), source)

    # ------------------------------------------------------------------ bounds
    def relaxation_bound(self) -> float:
        """The transportation bound before any LP (objective units): ``km_cost E_lb + tau T_lb``.

        ``T_lb`` is 1 (a plan has a train), or ``fleet`` with the row
        ``sum x = fleet``. See :func:`~rsbench.formulations.bounds.transport_bound`;
        valid at every node (a node only removes plans) and for every
        objective (its cost is ``km_cost E + tau T`` in these units, both
        weights >= 0).
        """
        t = self.elapsed()
        e_lb = transport_bound(self.instance.timetable)
        self.log.append({"phase": "transport", "t": round(self.elapsed(), 3), "seconds": round(self.elapsed() - t, 3),
                         "empty_km": e_lb})
        if not (self.incumbent is not None and self.inc_cost[0] <= e_lb * (1.0 + self.options.gap)):
            e_lb = max(e_lb, self.timespace_bound())  # not needed where a plan already meets the transportation bound
        t_lb = self.fleet if (self.fleet is not None and self.options.fleet_row == "eq") else 1
        return self.lp_value(float(e_lb), t_lb)

    def timespace_bound(self) -> int:
        """The time-space bound on empty km (:func:`~rsbench.formulations.timespace.timespace_bound`, ``homes``), 0 when off.

        With a fleet row it bounds the plans of that fleet (``eq``) or at most
        that fleet (``le``); like the transportation bound it is valid at
        every node (a node only removes plans) and for every objective.
        Skipped below ``timespace_min_trips`` trips; given
        ``timespace_share * time_limit`` seconds, at most the time left.
        Where :meth:`wants_timespace_duals`, the duals of the LP with the
        best bound are kept for :meth:`timespace_point`.
        """
        opt = self.options
        if not opt.timespace or self.n < opt.timespace_min_trips:
            return 0
        t = self.elapsed()
        deadline = t + min(opt.timespace_share * opt.time_limit, max(self.left(), 0.0))
        best = 0
        single = timespace_network(self.instance.timetable, self.instance.params)
        depots = list(self.instance.maintenance_indices)
        rest = [s for s in range(self.k) if s not in depots]
        grouped = by_groups(single, [[d] for d in depots] + ([rest] if rest else []))
        steps = [("one", single)]  # seconds, and a bound even where the larger LPs run out of time
        if grouped.n_arcs <= opt.timespace_max_arcs:
            steps.append(("depots", grouped))
        if self.k * single.n_arcs <= 2 * opt.timespace_max_arcs:  # the homes copy is at most k times the arcs
            steps.append(("homes", None))
        for name, network in steps:  # the cheaper relaxation first (seconds), then one copy per home station
            limit = deadline - self.elapsed()
            if limit <= 0:
                break
            if name in getattr(self, "flow_lp", {}):  # flow_start solved this LP (and a MIP over it)
                best = max(best, self.flow_lp[name])
                self.log.append({"phase": "timespace", "t": round(self.elapsed(), 3), "homes": name,
                                 "empty_km": self.flow_lp[name], "status": "flow_start's"})
                continue
            if network is None:
                network = by_home(single, self.k)
                if network.n_arcs > opt.timespace_max_arcs:
                    self.log.append({"phase": "timespace", "t": round(self.elapsed(), 3), "homes": name,
                                     "arcs": network.n_arcs, "status": "skipped (timespace_max_arcs)"})
                    break
            res = timespace_bound(self.instance, fleet=self.fleet, fleet_row=opt.fleet_row, time_limit=limit,
                                  threads=max(opt.threads, 1), network=network, duals=self.wants_timespace_duals())
            self.log.append({"phase": "timespace", "t": round(self.elapsed(), 3), "seconds": round(self.elapsed() - t, 3),
                             "homes": name, "empty_km": res.bound, "status": res.status, "arcs": res.arcs})
            kept = getattr(self, "_timespace_duals", None)
            if res.duals is not None and (kept is None or res.duals.bound > kept[0].bound):
                self._timespace_duals = (res.duals, name)  # the tightest LP's: the root's point
            best = max(best, res.bound)
            if res.status == "infeasible":
                break
        return best

    def transport_center(self) -> tuple[np.ndarray | None, float]:
        r"""The transportation duals as the root's stability center, and their Lagrangian bound.

        ``y = km_cost pi_T`` (:func:`~rsbench.formulations.bounds.transport_duals`; then ``mu = 0``
        with a fleet row): every column's reduced cost ``km_cost e_j + tau - km_cost sum_{t in j}
        pi_{T,t} >= tau >= 0`` (the proof is in :mod:`rsbench.formulations.bounds`), so every
        ``rc_s >= 0`` and :meth:`lagrangian` at ``y`` is ``km_cost E_lb`` without any pricing, valid at
        every node. ``(None, -inf)`` when the option is off, an empty km costs nothing or ``E_lb = 0`` (a
        balanced timetable: the center would be 0, which only halves the duals).
        """
        if not self.options.transport_center:
            return None, -math.inf
        return self.transport_point()

    def transport_point(self) -> tuple[np.ndarray | None, float]:
        """:meth:`transport_center` whatever the option (computed once per run).

        With ``timespace_center`` (on at least ``timespace_center_min_trips`` trips) the point is
        :meth:`timespace_point`'s where the time-space LP gave duals.
        """
        if self.km_cost <= 0:
            return None, -math.inf
        y, lb = self.timespace_point()
        if y is not None:
            return y, lb
        if getattr(self, "_transport_y", None) is None:
            td = transport_duals(self.instance.timetable)
            y = self.km_cost * td.pi.astype(np.float64)
            self._transport_y = (y if self.fleet is None else np.append(y, 0.0)) if td.bound > 0 else False
        if self._transport_y is False:
            return None, -math.inf
        y = self._transport_y.copy()
        return y, self.lagrangian(y, np.zeros(self.k))

    def wants_timespace_duals(self) -> bool:
        """Whether the root takes its dual point from the time-space LP (``timespace_center``, enough trips)."""
        opt = self.options
        return opt.timespace_center and self.n >= opt.timespace_center_min_trips and self.km_cost > 0

    def timespace_point(self) -> tuple[np.ndarray | None, float]:
        r"""The time-space LP's duals as the root's dual point, and a valid root bound there (computed once per run).

        The duals :meth:`timespace_bound` kept (its tightest LP's; :func:`~rsbench.formulations.timespace.
        timespace_duals`), in LP units: ``y = km_cost (pi, mu)``. The LP's wrap arcs cost nothing, so
        every mode-2 cycle has master reduced cost ``km_cost (e_j - mu - sum_{t in j} pi_t) + tau >= tau``
        at an optimal dual solution (module docstring of :mod:`rsbench.formulations.timespace`); but an
        interior point without crossover is only nearly optimal, so the bound is not assumed: it is
        :meth:`lagrangian` at ``y`` after one exact pricing, valid at the root. ``(None, -inf)`` unless
        :meth:`wants_timespace_duals` and the LP gave duals.
        """
        if not self.wants_timespace_duals() or getattr(self, "_timespace_duals", None) is None:
            return None, -math.inf
        if getattr(self, "_timespace_y", None) is None:
            d, name = self._timespace_duals
            y = self.km_cost * d.pi
            if self.fleet is not None:
                y = np.append(y, self.km_cost * d.fleet_dual)
            t = self.elapsed()
            res = price(self.net, y[: self.n], max_columns=1, km_cost=self.km_cost, col_cost=self.col_cost(y),
                        threads=self.threads)
            lb = self.lagrangian(y, res.station_min_rc)
            self._timespace_y = (y, lb)
            self.log.append({"phase": "timespace-point", "t": round(self.elapsed(), 3), "homes": name,
                             "seconds": round(self.elapsed() - t, 3), "lagrangian": lb, "min_rc": res.min_rc})
        y, lb = self._timespace_y
        return y.copy(), lb

    def root_center(self) -> tuple[np.ndarray | None, float]:
        """The root's Wentges centre: :meth:`timespace_point` where it has one, else :meth:`transport_center`."""
        y, lb = self.timespace_point()
        return (y, lb) if y is not None else self.transport_center()

    def transport_box(self, delta: float) -> None:
        r"""A dual box around the transportation duals: each trip's artificial column costs ``y_t + delta``.

        The artificial column of trip ``t`` (cost ``u_t``) adds the dual constraint ``pi_t <= u_t`` to
        the master, so its duals stay within ``y + delta`` of the center ``y`` from above (``u_t`` at most
        the unboxed artificial cost). The artificials only relax the master: every Lagrangian bound from
        the boxed duals is valid, and no convergence is claimed while an artificial is above 0; then the
        box is widened (``delta`` times 4, by :meth:`generate`) until it is the unboxed cost.
        """
        y, _ = self.transport_point()
        base = getattr(self, "art_unboxed", self.master.art_cost)
        if y is None or delta <= 0:  # no transportation duals: the artificial costs stay as they are
            self._box_delta = 0.0
            return
        if delta >= base:  # widened to nothing: the unboxed cost
            self._box_delta = 0.0
            self.master.set_art_cost(max(base, self.master.art_cost))
            return
        self._box_delta = float(delta)
        self.master.set_trip_art_costs(np.minimum(y[: self.n] + delta, base))
        self.log.append({"phase": "transport-box", "t": round(self.elapsed(), 3), "delta": float(delta)})

    def transport_warm(self, deadline: float) -> None:
        r"""Warm start of the root LP: columns of least slack at the transportation duals, and the plan they make.

        At ``y = km_cost pi_T`` every column has reduced cost ``km_cost s_j + tau >= tau``, ``s_j = e_j -
        sum_{t in j} pi_{T,t} >= 0`` its *slack* (:mod:`rsbench.formulations.bounds`); where the
        transportation bound is near the LP optimum (equal on DB 2019, 5 hubs) the LP's optimal columns
        have slack near 0. Pricing at ``y + delta`` (a bonus of :data:`WARM_BONUS` km per trip) returns
        the columns of ``km_cost s_j + tau < delta L_j`` (``L_j`` trips), the longest first; greedily, up
        to :data:`WARM_ROUNDS` times, the disjoint ones best first are kept and their trips taken out of
        the next pricing (like :meth:`greedy_cover`). Every returned column joins the master; the chosen
        ones, completed by :meth:`complete`, are offered as a plan. A heuristic: no bound is read from it.
        """
        y, _ = self.transport_point()
        if y is None:
            return
        t = self.elapsed()
        allowed = np.ones(self.n, dtype=bool)
        bonus = WARM_BONUS * self.km_cost
        chosen: list[int] = []
        n_cols = 0
        for _ in range(WARM_ROUNDS):
            if not allowed.any() or self.elapsed() >= deadline:
                break
            res = price(self.net, np.where(allowed, y[: self.n] + bonus, 0.0), allowed=allowed,
                        max_columns=self.max_cols, km_cost=self.km_cost, col_cost=self.tau, threads=self.threads)
            if not res.columns:
                break
            ids = self.store.add(res.columns)
            n_cols += self.master.add(ids)
            for c, j in zip(res.columns, ids):
                if allowed[list(c.trips)].all():
                    chosen.append(j)
                    allowed[list(c.trips)] = False
        self.offer(self.complete(chosen), "transport-warm")
        self.log.append({"phase": "transport-warm", "t": round(self.elapsed(), 3),
                         "seconds": round(self.elapsed() - t, 3), "added": n_cols, "chosen": len(chosen),
                         "covered": int((~allowed).sum())})

    def lagrangian(self, pi: np.ndarray, station_min: np.ndarray) -> float:
        r"""``sum pi + sum_s n_s min(0, rc_s)`` at the worst ``n_s <= U_s``, ``sum n_s <= N``.

        With a fleet row (``pi[N] = mu``, the row's dual, ``<= 0`` for
        ``"le"``): ``sum_t pi_t + m mu + sum_s n_s min(0, rc_s)`` at the
        worst ``n_s <= U_s``, ``sum n_s <= m``, the ``rc_s`` priced with
        column cost ``tau - mu``. Valid: a plan ``x`` of the node with
        ``sum x = m`` (or ``<= m``) costs

        .. math:: \sum_j c_j x_j = \sum_t \pi_t + \mu \sum_j x_j + \sum_j rc_j x_j
                  \ge \sum_t \pi_t + \mu m + \sum_s n_s \min(0, rc_s),

        since ``rc_j = c_j - mu - sum_{t in j} pi_t >= rc_s`` for a column
        from ``s``, ``mu sum x = mu m`` (equality) or ``>= mu m`` (``mu <=
        0``, ``sum x <= m``), and the ``n_s`` columns from ``s`` number at
        most ``U_s`` and ``m`` in all.
        """
        rc = np.minimum(station_min, 0.0)
        lb = float(pi[: self.n].sum())
        left = float(self.n)
        if self.fleet is not None:
            lb += self.fleet * float(pi[self.n])
            left = float(min(self.fleet, self.n))
        for s in np.argsort(rc, kind="stable"):
            if rc[s] >= 0 or left <= 0:
                break
            take = min(self.caps[s], left)
            lb += take * float(rc[s])
            left -= take
        return lb

    def scaled_bound(self, pi: np.ndarray, rules: ArcRules, at_one: float | None = None,
                     steps: int = 0, origin: np.ndarray | None = None,
                     at_zero: float = 0.0) -> tuple[float, np.ndarray]:
        r"""The best Lagrangian bound along the ray ``lambda * pi``, ``0 < lambda <= 1``, and its duals.

        ``L(pi)`` (:meth:`lagrangian` at exact pricing) is concave in ``pi``,
        so ``l(lambda) = L(lambda pi)`` is concave on ``[0, 1]`` with ``l(0)
        = 0`` (every column costs ``km_cost e_j + tau > 0``). Far from convergence the
        LP duals overshoot (``l(1) \ll 0``) while a shorter step of the same
        direction often bounds well: ``steps`` exact pricings (one column
        each, so the pruning is tight) each bisect the larger interval next
        to the best point found. Valid for every node whose rules the
        pricing respects, like any Lagrangian bound. ``at_one``: ``l(1)``
        when already priced.

        With ``origin`` (``y_0``, bound ``at_zero = L(y_0)``) the segment
        ``y_0 + lambda (pi - y_0)`` instead, concave in the same way: from
        the transportation duals (:meth:`transport_point`, ``l(0) = k
        E_lb``) every point above ``l(0)`` lifts the bound past the
        transportation bound.
        """
        steps = steps or PROBE_STEPS
        y0 = np.zeros_like(pi) if origin is None else origin

        def value(lam: float) -> float:
            y = y0 + lam * (pi - y0)
            res = price(self.net, y[: self.n], max_columns=1, km_cost=self.km_cost, col_cost=self.col_cost(y),
                        rules=rules, threads=self.threads)
            return self.lagrangian(y, res.station_min_rc)

        pts = {0.0: float(at_zero) if origin is not None else 0.0, 1.0: value(1.0) if at_one is None else float(at_one)}
        for _ in range(steps):
            xs = sorted(pts)
            i = max(range(len(xs)), key=lambda z: (pts[xs[z]], -z))
            cand = [(xs[i] - xs[i - 1], 0.5 * (xs[i] + xs[i - 1]))] if i > 0 else []
            if i + 1 < len(xs):
                cand.append((xs[i + 1] - xs[i], 0.5 * (xs[i] + xs[i + 1])))
            x = max(cand)[1]
            pts[x] = value(x)
        best = max(pts, key=lambda x: (pts[x], x))
        return pts[best], y0 + best * (pi - y0)

    # ------------------------------------------------------------------ column generation
    def generate(self, rules: ArcRules, decisions=(), allowed=None, deadline: float | None = None,
                 phase: str = "root") -> _NodeLP:
        """Column generation at a node to LP optimality, the deadline, or the cutoff."""
        opt = self.options
        deadline = opt.time_limit if deadline is None else deadline
        heuristic = opt.heuristic_labels > 0
        true_node = allowed is None
        root = phase == "root" and true_node and not decisions
        if root and opt.transport_warm and not getattr(self, "_warmed", False):
            self._warmed = True
            self.transport_warm(deadline)
        if root and getattr(self, "_box_delta", None) is None:
            width = opt.timespace_box if self.timespace_point()[0] is not None else opt.transport_box
            if width > 0:
                self.transport_box(width * self.km_cost)
        center, center_lb = self.root_center() if root else (None, -math.inf)
        node_lb = center_lb  # valid at the root: the transportation duals price no column negative, the time-space point was priced
        lp = None
        n_exact = 0  # exact pricing rounds at this node (the bound probes' clock)
        active, n_partial = None, 0  # stations of the last full exact round with a negative column; partial rounds since
        while True:
            self.periodic_heuristic()
            if self.elapsed() >= deadline:
                return _NodeLP(lp, node_lb, False, False)
            t_lp = time.perf_counter()
            sol = self.master.solve(time_limit=deadline - self.elapsed(), interior=IPM or (root and opt.root_lp == "ipm"))
            t_lp = time.perf_counter() - t_lp
            if sol is None:
                return _NodeLP(lp, node_lb, False, False)
            lp = sol
            if true_node:
                self.last_duals = sol.duals
                self.last_mu = sol.fleet_dual
            self.rounds += 1
            if true_node and self.rounds % ROUNDING_ROUNDS == 1:
                self.round_lp(sol)
            pi = sol.duals if allowed is None else np.where(allowed, sol.duals, 0.0)
            if self.fleet is not None:  # mu last; <= 0 for "le" (HiGHS's sign; clipped, the bound needs it)
                mu = sol.fleet_dual if self.options.fleet_row == "eq" else min(sol.fleet_dual, 0.0)
                pi = np.append(pi, mu)
            if self.elapsed() >= deadline:
                return _NodeLP(lp, node_lb, False, False)
            exact = not heuristic
            alpha0 = alpha = opt.smoothing if (center is not None and exact) else 0.0
            # partial pricing: only the stations whose last full exact round priced negative, until they find nothing
            full = not (exact and opt.partial_pricing and active is not None and len(active) < self.k
                        and n_partial < opt.partial_pricing)
            t_pr = time.perf_counter()
            while True:
                pis = pi if alpha == 0 else alpha * center + (1 - alpha) * pi
                res = price(self.net, pis[: self.n], allowed=allowed, max_labels=0 if exact else opt.heuristic_labels,
                            max_columns=self.max_cols, km_cost=self.km_cost, col_cost=self.col_cost(pis), rules=rules,
                            threads=self.threads, stations=None if full else active)
                if exact and full:  # a bound only from a full round: the others leave stations unpriced
                    lb = self.lagrangian(pis, res.station_min_rc)
                    if lb > center_lb:
                        center, center_lb = pis.copy(), lb
                    if true_node:
                        node_lb = max(node_lb, lb)
                cols = [c for c in res.columns if self.reduced_cost(c, pi) < -1e-6]
                if cols:
                    break
                if alpha != 0:
                    alpha = 0.0  # mis-price: retry at the LP duals
                elif not full:
                    full, alpha = True, alpha0  # the active stations are done: a full round
                else:
                    break
            if exact and full:
                active = np.flatnonzero(res.station_min_rc < -1e-6)
                n_partial = 0
            elif exact:
                n_partial += 1
            t_pr = time.perf_counter() - t_pr
            t_pb, plb = time.perf_counter(), None
            if exact and full and true_node:
                n_exact += 1
                if (phase == "root" and opt.probe_rounds and (n_exact - 1) % opt.probe_rounds == 0
                        and node_lb < (1 - 0.25 * opt.gap) * sol.objective):
                    y0, l0 = self.transport_point() if (root and opt.transport_probe) else (None, 0.0)
                    plb, _ = self.scaled_bound(pi, rules, at_one=lb if alpha == 0 else None, origin=y0,
                                               at_zero=l0)
                    node_lb = max(node_lb, plb)  # a bound only: the smoothing center stays the LP duals' best
            t_pb = time.perf_counter() - t_pb
            added = self.master.add(self.store.add(cols))
            entry = {"phase": phase, "t": round(self.elapsed(), 3), "lp": sol.objective, "exact": exact and full,
                     "alpha": alpha, "min_rc": res.min_rc, "added": added, "columns": len(self.store),
                     "labels": res.n_labels, "lp_s": round(t_lp, 4), "iters": sol.iterations,
                     "price_s": round(t_pr, 4)}
            if exact and full and true_node:
                entry["lagrangian"] = lb
            if not full:
                entry["stations"] = len(active)
            if plb is not None:
                entry.update(probe=plb, probe_s=round(t_pb, 4))
            self.log.append(entry)
            if true_node and self.closed(node_lb):
                return _NodeLP(lp, node_lb, False, True)
            tail = 0.25 * opt.gap if true_node else max(0.25 * opt.gap, DIVE_TOLERANCE)
            if exact and full and sol.art_max <= 1e-9 and (
                    (alpha == 0 and -self.lagrangian(np.zeros(len(pi)), res.station_min_rc) <= tail * abs(sol.objective))
                    or (BEST_BOUND_CONVERGENCE and true_node and sol.objective - node_lb <= tail * abs(sol.objective))):
                # converged within a quarter of the target gap: the LP value minus its Lagrangian bound, or minus
                # the node's best one (LP >= the master's LP optimum >= every Lagrangian bound of the node)
                self.unbox()
                return _NodeLP(lp, node_lb, True, False)
            if added == 0:
                if not exact:
                    heuristic = False  # confirm with an exact round
                    continue
                if true_node and sol.art_max > 1e-9 and self.master.art_cost < 1e9:
                    # artificial columns in the optimum: make them dearer (the bound stays valid)
                    if getattr(self, "_box_delta", None):
                        self.transport_box(4 * self._box_delta)
                    else:
                        self.master.set_art_cost(4 * self.master.art_cost)
                    self.stats["art_raises"] += 1
                    center, center_lb = self.root_center() if root else (None, -math.inf)
                    continue
                if true_node:
                    self.unbox()
                return _NodeLP(lp, node_lb, True, False)
            heuristic = opt.heuristic_labels > 0

    def unbox(self) -> None:
        """After a converged true node: the artificial cost back to at least its unboxed value.

        The box stabilises the root only; dives and branch nodes stop at
        artificial columns, which a low cost would make cheap. Raising the
        cost of columns at 0 keeps the LP optimal.
        """
        if getattr(self, "_box_delta", None):
            self._box_delta = 0.0  # the transportation box is spent
            self.master.set_art_cost(max(self.art_unboxed, self.master.art_cost))
        if self.master.art_cost < getattr(self, "art_unboxed", 0.0):
            self.master.set_art_cost(self.art_unboxed)

    # ------------------------------------------------------------------ heuristics
    def reduced_costs(self, pi: np.ndarray) -> np.ndarray:
        """Reduced cost of every stored column at duals ``pi``."""
        st = self.store
        if not len(st):
            return np.zeros(0)
        sums = np.add.reduceat(pi[st.trip_idx], st.trip_ptr[:-1]) if len(st.trip_idx) else np.zeros(len(st))
        if self.fleet is not None:
            sums = sums + self.last_mu
        return self.km_cost * st.empty_km + self.tau - sums

    def periodic_heuristic(self, force: bool = False) -> None:
        """A restricted-master MIP, every ``mip_interval`` rounds (doubled after each MIP that found nothing).

        Over the ``4 N`` stored columns of least reduced cost at the last LP
        duals and the incumbent's columns; see :func:`~rsbench.solvers.master.cover_mip`.
        """
        opt = self.options
        if not force and self.rounds - self.last_mip_round < self.mip_interval:
            return
        self.last_mip_round = self.rounds
        if self.incumbent is not None and self.closed(self.global_bound):
            return
        limit = min(opt.mip_seconds, 0.5 * self.left())
        if limit < 0.05:
            return
        t = time.perf_counter()
        ids = np.arange(len(self.store))
        if self.last_duals is not None and len(ids) > 4 * self.n:
            rc = self.reduced_costs(self.last_duals)
            ids = np.argsort(rc, kind="stable")[: 4 * self.n]
            if self.incumbent is not None:
                ids = np.union1d(ids, self.incumbent)
        sel = cover_mip(self.store, np.sort(ids), self.n, self.tau, limit, self.seed, start=self.incumbent,
                        km_cost=self.km_cost, fleet=self.fleet, fleet_row=opt.fleet_row)
        self.stats["mip_runs"] += 1
        better = self.offer(sel, "mip")
        self.mip_interval = opt.mip_rounds if better else 2 * self.mip_interval
        self.log.append({"phase": "mip", "t": round(self.elapsed(), 3), "columns": int(len(ids)),
                         "seconds": round(time.perf_counter() - t, 3), "improved": better})

    def enumeration_due(self) -> bool:
        """Whether to try :meth:`enumerate_gap` now: the root converged with a gap, and the incumbent improved
        since the last filter (or there was none)."""
        return bool(self.options.enum_cycles and self.enum is not False and self.converged_root
                    and self.incumbent is not None and self.lp_value(*self.inc_cost) < self.enum_z
                    and not self.closed(self.global_bound))

    def enumerate_gap(self) -> bool:
        r"""Reduced-cost enumeration: every mode-2 cycle, then a cold MIP over those that can improve.

        For the root's final LP duals ``pi`` and a plan ``x`` that contains
        cycle ``j``,

        .. math::  c^\top x = \sum_t \pi_t + \bar c_j + \sum_{i \ne j} \bar c_i x_i \ge \bar c_j + LB(\pi),

        ``LB`` the Lagrangian bound (:meth:`lagrangian`; exact here: the
        least reduced cost per station is read off the enumeration). So a
        plan of cost at most the incumbent's ``z`` uses only cycles with
        ``rc_j <= z - LB(pi)``, few when the gap is small. The partitioning
        MIP over them (a fresh HiGHS, nothing warm-started:
        :func:`~rsbench.solvers.master.cover_mip` with ``proof=True``)
        proves the optimum when it ends optimal: the plan it returns (cost
        recomputed from its columns) is then optimal. The enumeration runs
        once, within ``enum_cycles`` cycles and :data:`ENUM_SHARE` of the
        time left; the MIP only while at most :data:`ENUM_KEEP` ``N`` cycles
        pass the filter (tried again when the incumbent improves) and only
        once. Returns whether the optimum was proven. Costs, reduced costs
        and ``LB`` are the chosen objective's, in LP units
        (:meth:`lp_value`); with a fleet-size row ``mu`` enters both as in
        :meth:`lagrangian`, and the MIP has the row too.
        """
        if self.enum is None:
            self.enum = self._enumerate()
        if self.enum is False or self.left() <= 0:
            return False
        pool, rc, lb = self.enum
        z = self.lp_value(*self.inc_cost)
        keep = np.flatnonzero(rc <= z - lb + 1e-6 * max(1.0, abs(z)))
        entry = {"phase": "enumeration-mip", "t": round(self.elapsed(), 3), "kept": int(len(keep))}
        self.log.append(entry)
        self.enum_z = z
        if len(keep) > ENUM_KEEP * self.n:  # later filters only shrink (z falls, LB stays): keep these alone
            self.enum = (pool.select(keep), rc[keep], lb)
            return False
        self.enum = False  # one MIP per run
        interval = self.net.interval
        cols = [PricedColumn(int(pool.start[i]), tuple(int(c) for c in pool.legs_of(i)), int(pool.maint_stop[i]),
                             int(pool.empty_km[i]), float(rc[i]), pool.stops_of(i) if interval else ())
                for i in keep]
        ids = np.union1d(np.array(self.store.add(cols), dtype=np.int64), self.incumbent)
        t = self.elapsed()
        sel, proven = cover_mip(self.store, ids, self.n, self.tau, ENUM_MIP_SHARE * self.left(), self.seed,
                                km_cost=self.km_cost, fleet=self.fleet, fleet_row=self.options.fleet_row, proof=True)
        self.offer(sel, "enumeration")
        proven = proven and sel is not None  # the incumbent's columns pass the filter: the MIP has a plan
        entry.update(proven=proven, seconds=round(self.elapsed() - t, 3))
        return proven

    def _enumerate(self):
        """``(pool, reduced costs, LB)`` of every mode-2 cycle at the root duals, or False over the budget."""
        t = self.elapsed()
        entry = {"phase": "enumeration", "t": round(t, 3)}
        self.log.append(entry)
        inst, duals = self.instance, self.root_duals()
        try:
            pool = enumerate_cycles(inst.timetable, inst.params, mode=2, max_cycles=self.options.enum_cycles,
                                    max_seconds=max(ENUM_SHARE * self.left(), 0.01))
        except EnumerationBudgetError as exc:
            entry.update(cycles=exc.found, over_budget=True, seconds=round(self.elapsed() - t, 3))
            return False
        lens = np.diff(pool.trip_ptr)
        sums = np.bincount(np.repeat(np.arange(pool.n_cycles), lens), weights=duals[pool.trip_idx],
                           minlength=pool.n_cycles)
        rc = self.km_cost * pool.empty_km + self.col_cost(duals) - sums
        station_min = np.full(self.k, np.inf)
        np.minimum.at(station_min, pool.start, rc)
        lb = self.lagrangian(duals, station_min)
        entry.update(cycles=pool.n_cycles, lagrangian=lb, seconds=round(self.elapsed() - t, 3))
        return pool, rc, lb

    def dive(self, rules: ArcRules, deadline: float, lp=None) -> None:
        """Fix-and-price dive from the current node (``lp``: its solved LP); offers the plan it ends in.

        Each round fixes the LP's 1-columns and the ``k`` largest fractional
        ones (pairwise disjoint) and re-generates columns over the trips not
        yet covered. ``k`` starts at a fiftieth of the fractional columns,
        doubles while the LP value does not rise (by more than 0.01 %) and
        halves when it rises by more than 1 %. Ends when the LP is integral
        (a plan), needs an artificial column, or at the deadline.
        """
        allowed = np.ones(self.n, dtype=bool)
        fixed: list[int] = []
        k, prev = 0, None
        last, done = lp, False
        while self.elapsed() < deadline:
            if lp is None:
                res = self.generate(rules, allowed=allowed, deadline=deadline, phase="dive")
                last = res.lp if res.lp is not None else last
                if res.lp is None or not res.converged:
                    break
                lp = res.lp
            if np.any(lp.artificial[allowed] > 1e-6) or lp.fleet_art > 1e-6:
                break
            ids, x = lp.support()
            frac = (x > 1e-6) & (x < 1 - 1e-6)
            if not frac.any():
                self.offer(np.concatenate([np.array(fixed, dtype=np.int64), ids[x > 0.5]]), "dive")
                done = True
                break
            n_frac = int(frac.sum())
            if prev is None:
                k = max(1, n_frac // 50)
            else:
                rise = (lp.objective - prev) / max(abs(prev), 1.0)
                k = min(2 * k, max(1, n_frac // 4)) if rise <= 1e-4 else (max(1, k // 2) if rise > 1e-2 else k)
            prev = lp.objective
            fix = [int(j) for j in ids[x >= 1 - 1e-6] if int(j) not in fixed]
            taken = np.zeros(self.n, dtype=bool)
            fids, fx = ids[frac], x[frac]
            want = k
            for j in fids[np.argsort(-fx, kind="stable")]:
                t = list(self.store.trips_of(int(j)))
                if not taken[t].any():
                    fix.append(int(j))
                    taken[t] = True
                    want -= 1
                    if want == 0:
                        break
            self.master.fix(fix)
            fixed += fix
            for j in fix:
                allowed[list(self.store.trips_of(j))] = False
            lp = None
        if not done:  # stopped early (deadline, artificials): round what it has, the fixed columns first
            if last is not None:
                self.round_lp(last, "dive-rounding")
            else:
                self.offer(self.complete(fixed), "dive-rounding")
        self.master.release()

    # ------------------------------------------------------------------ nodes
    def node_rules(self, decisions) -> ArcRules:
        if not decisions:
            return self.no_rules
        return ArcRules.from_decisions(self.n, self.k, self.net.pos, [(d.a, d.b, d.value) for d in decisions])

    def enter(self, decisions) -> ArcRules:
        """Make the master and the pricing respect ``decisions``."""
        if decisions:
            store = self.store
            self.master.restrict(lambda ids: branching.compatible(store, decisions, ids))
        else:
            self.master.restrict(None)
        return self.node_rules(decisions)

    def evaluate(self, node: branching.Node, deadline: float):
        """Price node ``node``; returns ("pruned" | "integral" | "branch" | "limit", arc or None)."""
        rules = self.enter(node.decisions)
        res = self.generate(rules, node.decisions, deadline=deadline, phase="root" if node.depth == 0 else "node")
        node.bound = max(node.bound, res.bound)
        if node.depth == 0:
            self.root_bound = max(self.root_bound, res.bound)
            self.root_lp = res.lp
            self.converged_root = res.converged
        if res.pruned or (res.converged and self.closed(node.bound)):
            return "pruned", None
        if not res.converged:
            return "limit", None
        lp = res.lp
        ids, x = lp.support()
        codes, flows = branching.arc_flows(self.store, ids, x)
        arc = branching.choose_arc(codes, flows, self.n + self.k, self.n)
        if arc is None:
            self.offer(branching.plan_from_flows(self.store, ids, x), "lp" if node.depth == 0 else "node")
            return "integral", None
        return "branch", arc

    def search(self) -> None:
        """Root, heuristics and the tree, after :meth:`trivial_plan`."""
        opt = self.options
        # the relaxation bounds first: the greedy start may overrun its deadline on large instances
        # (gen-3200 at 300 s: 145 s against 75 s), and the bound must not wait for it
        first_bound = self.relaxation_bound() if opt.transport else -math.inf
        t = self.elapsed()
        self.offer(self.greedy_cover(deadline=t + 0.25 * opt.time_limit), "greedy")
        self.log.append({"phase": "greedy", "t": round(self.elapsed(), 3), "seconds": round(self.elapsed() - t, 3),
                         "columns": len(self.store)})
        self.art_unboxed = self.master.art_cost
        if opt.dual_box > 0 and self.incumbent is not None:
            # a dual box: the artificial cost caps every dual (raised x4 while artificials stay in the LP optimum)
            self.master.set_art_cost(min(self.art_unboxed, max(1.0, opt.dual_box * self.lp_value(*self.inc_cost) / self.n)))
        root = branching.Node(first_bound, 0)
        self.root_bound = max(self.root_bound, root.bound)
        self.global_bound = -math.inf
        self.tolerance_bound = math.inf  # least bound of the nodes closed by the gap tolerance only
        counter = 1
        open_nodes: list = []
        current = root
        dived = False

        def close(nd) -> None:
            self.stats["pruned"] += 1
            if self.incumbent is not None and self.int_bound(nd.bound) < self.inc_combined:
                self.tolerance_bound = min(self.tolerance_bound, nd.bound)

        while current is not None or open_nodes:
            if current is None:
                current = heapq.heappop(open_nodes)
            node, current = current, None
            if self.closed(node.bound):
                close(node)
                continue
            if self.left() <= 0:
                heapq.heappush(open_nodes, node)
                break
            self.stats["nodes"] += 1
            self.stats["max_depth"] = max(self.stats["max_depth"], node.depth)
            what, arc = self.evaluate(node, deadline=opt.time_limit)
            if node.depth == 0:
                self.global_bound = node.bound
            if what == "limit":
                heapq.heappush(open_nodes, node)
                break
            if node.depth == 0 and what == "branch":
                if opt.dive and self.left() > 1:
                    dived = True
                    self.dive(self.enter(()), deadline=self.elapsed() + 0.5 * self.left(), lp=self.root_lp)
                if not self.closed(node.bound):
                    self.periodic_heuristic(force=True)
            if what == "branch" and self.closed(node.bound):
                what = "pruned"  # the heuristics closed the gap
            if what == "pruned":
                close(node)
            elif what == "integral":
                self.stats["integral_nodes"] += 1
            elif not opt.branching:
                heapq.heappush(open_nodes, node)
                break
            else:
                a, b, _ = arc
                kids = [branching.Node(node.bound, counter + v, node.decisions + (branching.Decision(a, b, v),),
                                       node.depth + 1) for v in (1, 0)]
                counter += 2
                if opt.node_selection == "depth":
                    current = kids[0]
                    heapq.heappush(open_nodes, kids[1])
                else:
                    for kid in kids:
                        heapq.heappush(open_nodes, kid)
            if self.enumeration_due() and self.enumerate_gap():
                open_nodes, current = [], None  # the MIP proved the incumbent optimal over the whole problem
                self.tolerance_bound = math.inf
            bounds = [nd.bound for nd in open_nodes] + ([current.bound] if current is not None else [])
            self.global_bound = min(bounds + [self.tolerance_bound])
            if self.closed(self.global_bound):
                break
        self.stats["open_at_end"] = len(open_nodes) + (current is not None)
        self.stats["dived"] = dived
        rest = [nd.bound for nd in open_nodes] + ([current.bound] if current is not None else [])
        # inf when the tree is exhausted with every node's bound at the incumbent: the incumbent is optimal
        self.global_bound = min(rest + [self.tolerance_bound])
        self.enter(())


def _plan_empty_km_cap(instance: Instance) -> float:
    """Empty km above every complete plan's (the cap that lets :meth:`BranchAndPrice.closed` prove a node empty).

    Rule "once": at most ``N`` cycles of at most ``l_max`` km each. Rule
    "interval" bounds the km between stops only, so a cycle's empty legs
    are counted instead: at most two before each of its trips and two
    after the last (README "Problem semantics"), so at most ``2 (N + C)
    <= 4 N`` in a plan of ``C <= N`` cycles, each of at most the longest
    distance of the network.
    """
    n = instance.timetable.n_trips
    if instance.params.maintenance_rule == "interval":
        return 4.0 * n * float(instance.network.km.max())
    return n * float(instance.params.l_max_km)


def _check_instance(instance) -> None:
    if not isinstance(instance, Instance):
        raise TypeError(f"instance: expected an Instance, got {type(instance).__name__}")
    check_maintenance_rule(instance.params)


def run_colgen(instance: Instance, *, seed: int = 0, options: ColgenOptions | None = None, **overrides) -> Result:
    """Least-empty-km (then fewest-trains) complete plan by branch-and-price.

    Parameters
    ----------
    instance : Instance
    seed : int
        HiGHS ``random_seed`` of the MIPs (everything else is deterministic).
    options : ColgenOptions, optional
        Defaults when omitted.
    **overrides
        Fields of :class:`ColgenOptions` (an unknown name raises ValueError
        listing the valid ones).

    Returns
    -------
    Result
        ``objective`` the plan's value of ``options.objective`` (empty km
        by default; trains; or the weighted cost), ``bound`` a proven lower
        bound on it; status OPTIMAL when the combined gap is within ``gap``, LIMIT
        when the time ran out first (with the best plan and the bound),
        INFEASIBLE when a trip is in no feasible cycle. ``raw``: ``trains``,
        ``trains_bound`` (fewest trains a plan of the incumbent's empty km
        can have, when those are proven optimal), ``combined`` /
        ``combined_bound`` (``C``), ``root_bound`` (the root's Lagrangian
        bound, in the LP's units ``C / scale``: ``E + tau T`` by default), ``lagrangian_bound`` (the
        run's final bound in those units: the least over the open nodes, at
        most the incumbent's value), ``lp_bound`` (the root master LP value
        at convergence, which is within ``gap / 4`` of its Lagrangian bound
        and exact with ``gap=0``; None if the root did not converge), ``n_columns``, ``nodes``, ``source``, ``log``.
    """
    _check_instance(instance)
    return solve_colgen(instance, make_options(ColgenOptions, options, overrides), seed)[0]


def solve_colgen(instance: Instance, opts: ColgenOptions, seed: int = 0, store: ColumnStore | None = None,
                 warm=(), start=None, make=None) -> tuple[Result, BranchAndPrice]:
    """:func:`run_colgen` starting from an earlier run's columns; returns the result and the run.

    ``store`` and ``warm`` as for :class:`BranchAndPrice` (the fleet-size
    frontier reuses one store over every point); ``start``: store ids of a
    plan offered as an incumbent after the trivial plan (judged like every
    incumbent: an exact cover meeting the fleet row, its cost recomputed);
    ``make``: the :class:`BranchAndPrice` class to run (a subclass, for
    example one that records every cover it is offered).
    """
    warm_up()  # numba kernels compiled or loaded before any clock starts
    if opts.enum_cycles:
        warm_up_enumeration((instance.params.maintenance_rule,))
    wall0, cpu0 = time.perf_counter(), time.process_time()
    bp = (make or BranchAndPrice)(instance, opts, seed, store=store, warm=warm)
    bp.t0 = wall0
    trivial = bp.trivial_plan()
    if trivial is None:
        from ..instances.checks import unserviceable_trips

        bad = unserviceable_trips(instance)
        if bad:
            res = Result("colgen", Status.INFEASIBLE, version=_version(),
                         termination=f"trip {bad[0]!r} is in no feasible cycle ({len(bad)} such trips)")
            res.seconds = time.perf_counter() - wall0
            res.cpu_seconds = time.process_time() - cpu0
            return res, bp
    bp.offer(trivial, "trivial")
    bp.offer(start, "start")
    if store is None:  # a warm start (the fleet frontier's later points) has its columns already
        bp.construct_start()
        bp.flow_start()
    bp.search()
    return _result(bp, instance, wall0, cpu0), bp


def _result(bp: BranchAndPrice, instance: Instance, wall0: float, cpu0: float) -> Result:
    opts = bp.options
    res = Result("colgen", Status.LIMIT, version=_version())
    res.raw.update(
        log=bp.log, n_columns=len(bp.store), purged=bp.master.purged, lp_cold_retries=bp.master.cold_retries,
        source=bp.inc_source,
        root_bound=bp.root_bound,
        lagrangian_bound=min(bp.global_bound, bp.km_cost * bp.inc_cost[0] + bp.tau * bp.inc_cost[1]),
        plan_objective=bp.objective.to_dict(), fleet=opts.fleet, fleet_row=opts.fleet_row if opts.fleet else None,
        lp_bound=bp.root_lp.objective if (bp.converged_root and bp.root_lp is not None) else None,
        threads=bp.threads, max_columns=bp.max_cols, tau=bp.tau, **bp.stats,
    )
    if bp.incumbent is None:  # only when the trivial plan failed and no heuristic found a plan
        if bp.global_bound == math.inf:  # every node closed without a plan: each bound above every plan's cost
            res.status = Status.INFEASIBLE
            res.termination = (f"no set of cycles covers every trip exactly once (Lagrangian bounds above "
                               f"the cost of any plan; {bp.stats['nodes']} nodes)")
        else:
            res.status = Status.LIMIT
            res.termination = ("time limit before a complete plan was found (some trip has no single-trip "
                               "cycle) or infeasibility was proven")
    else:
        e, t = bp.inc_cost
        c_inc = bp.inc_combined
        c_lb = min(bp.int_bound(bp.global_bound), c_inc)  # global_bound = inf: the tree is exhausted
        value = bp.objective.value(int(t), e)
        v_lb = bp.form.value_bound(c_lb) if math.isfinite(c_lb) else 0
        res.objective = float(value)
        res.bound = float(min(max(v_lb, 0), value))
        cols = [bp.store.columns[int(j)] for j in bp.incumbent]
        pool = CyclePool.from_cycles(instance.timetable, 2, [(c.start, c.legs, c.stops) for c in cols])
        res.plan = pool.to_plan(range(len(cols)))
        res.metrics = _metrics(res.plan, instance)
        gap_c = 0.0 if c_lb >= c_inc else ((c_inc - c_lb) / c_inc if math.isfinite(c_lb) else math.inf)
        res.raw.update(trains=int(t), empty_km=int(e), combined=c_inc,
                       combined_bound=c_lb if math.isfinite(c_lb) else None,
                       combined_gap=gap_c if math.isfinite(gap_c) else None)
        if opts.tie_break_trains and bp.objective.name == "empty-km" and res.bound >= e:
            res.raw["trains_bound"] = int(max(1, c_lb - bp.scale * e))
        nodes = f"{bp.stats['nodes']} nodes"
        if gap_c <= opts.gap:
            res.status = Status.OPTIMAL
            what = bp.objective.name.replace("-", " ") + (f", then {bp.form.tie.replace('-', ' ')}" if bp.form.tie else "")
            res.termination = f"optimal in {what} (combined gap {gap_c:.2e} <= {opts.gap:g}; {nodes})"
        elif not opts.branching and bp.converged_root and bp.stop_reason != "time":
            res.termination = f"combined gap {gap_c:.2e} > {opts.gap:g} after the root (branching off; {nodes})"
        else:
            where = "tree" if bp.converged_root else "root column generation"
            res.termination = (f"time limit in the {where}: combined gap {gap_c:.2e} > {opts.gap:g} "
                               f"({nodes}, {bp.stats['open_at_end']} open)")
    res.seconds = time.perf_counter() - wall0
    res.cpu_seconds = time.process_time() - cpu0
    return res


def priced_pool(instance: Instance, *, seed: int = 0, time_limit: float = 60.0, max_columns: int | None = None,
                options: ColgenOptions | None = None) -> CyclePool:
    """The mode-2 columns that column generation generates at the root, as a pool.

    Runs the root of :func:`run_colgen` (no dive, no branching) for at most
    ``time_limit`` seconds and returns every column it generated and kept
    (each a feasible cycle, once each, with its smallest feasible
    maintenance stop); with ``max_columns``, the ones of least reduced cost
    at the last duals. The trivial plan's columns are among them, so the
    pool holds a complete plan whenever the instance has one that way.

    Examples
    --------
    >>> from rsbench.instances.generator import generate_sized
    >>> pool = priced_pool(generate_sized(12, 3, seed=1), time_limit=10)
    >>> pool.mode, pool.n_cycles > 0
    (2, True)
    >>> priced_pool(generate_sized(12, 3, seed=1), max_columns=0)
    Traceback (most recent call last):
    ...
    ValueError: max_columns: expected a whole number >= 1, got 0
    """
    _check_instance(instance)
    if max_columns is not None:
        whole(max_columns, "max_columns", 1)
    base = options if options is not None else ColgenOptions()
    opts = dataclasses.replace(base, time_limit=time_limit, branching=False, dive=False)
    warm_up()
    bp = BranchAndPrice(instance, opts, seed)
    bp.offer(bp.trivial_plan(), "trivial")
    bp.evaluate(branching.Node(-math.inf, 0), deadline=opts.time_limit)
    st = bp.store
    ids = np.arange(len(st))
    if max_columns is not None and len(ids) > max_columns:
        pi = bp.root_lp.duals if bp.root_lp is not None else np.zeros(bp.n)
        rc = np.array([bp.km_cost * c.empty_km + bp.tau - pi[list(c.trips)].sum() for c in st.columns])
        ids = np.sort(np.argsort(rc, kind="stable")[:max_columns])
    cols = [st.columns[int(j)] for j in ids]
    return CyclePool.from_cycles(instance.timetable, 2, [(c.start, c.legs, c.stops) for c in cols])


def _metrics(plan, instance: Instance) -> dict:
    from ..formulations.validate import validate

    rep = validate(plan, instance.timetable, instance.params)
    return {
        "empty_km": rep.empty_km, "full_km": rep.full_km, "trains": rep.trains, "weight": rep.weight,
        "complete": rep.complete, "valid": rep.valid, "violations": list(rep.violations),
    }
