"""Numba core of the cycle enumerator: a resumable depth-first search.

See :mod:`rsbench.formulations.enumerate` for the semantics and the proof
sketch; this module only holds the compiled loop and its state layout.

State of one search (one start station ``s``), all preallocated numpy arrays:

- ``st`` (int64, 4): ``[depth, rows_written, legs_written, steps_total]``;
  ``depth == -1`` means the search from ``s`` is finished; the counters run
  on over all start stations, which share the output buffers;
- per level ``d`` (the stop after ``d`` legs), arrays of length ``D + 1``:
  ``station``, ``fkm``, ``ekm`` (full and empty km so far), ``nfull``,
  ``pos`` (next index into the successor list of ``station``) and ``emp``
  (next destination of an empty leg to try, ``K`` when none is allowed);
- ``path`` (D,): the leg codes of the current prefix;
- ``cfg`` (D + 1, C, 7): the non-dominated configurations of every level,
  each ``(a, t_sched, t_empty, maintained, m, head, tail)`` (``head`` and
  ``tail``, the km before the first and since the last maintenance stop,
  are used by the rule ``"interval"`` only), and ``cfg_n`` (D + 1,);
- the output buffers ``out_*`` (one row per cycle) and ``out_legs``.

:func:`run` (one per maintenance rule, in :data:`KERNELS`) advances the search by about ``step_limit`` successor
examinations (a departure skipped by the km bound counts as one, so the
work of a call is bounded by ``step_limit`` plus one station's departures)
and returns a status, so that the Python driver can check budgets, grow
full buffers and update a progress bar between calls.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = [
    "INF", "N_CFG", "N_FIELDS", "DONE", "PAUSED", "FULL", "LIMIT", "CFG_OVERFLOW",
    "KERNELS", "return_bounds", "canonical_stops",
]

#: "never": the empty-leg time of a configuration that may not start one
INF = np.int64(1) << np.int64(40)
#: configurations kept per level (at most 3 are ever needed under "once",
#: see enumerate.py; under "interval" the driver grows the array if needed)
N_CFG = 6
#: fields of a configuration (the rule "once" uses the first 5)
N_FIELDS = 7

DONE, PAUSED, FULL, LIMIT, CFG_OVERFLOW = 0, 1, 2, 3, 4

_A, _TS, _TE, _FLAG, _M, _HEAD, _TAIL = 0, 1, 2, 3, 4, 5, 6


#: outcomes of the rule "interval" child step (besides 0, done)
_GONE, _OVER, _CLOSES = 1, 2, 3


@njit(cache=True, inline="always")
def _closes(f, head, tail, a, at_h, M, P, lmax):
    """Whether a prefix back at its start at ``a``, in this state, is a cycle (rule "interval").

    Either the km since the last stop plus those before the first fit
    (``f = 1``), or this final stop is a maintenance stop: at a maintenance
    station, ``P - a >= M`` (the km up to it were checked on the way).
    Decided on every configuration before dominance: maintenance in the
    final stop needs ``P - a >= M``, which a configuration maintained here
    for going on does not say.
    """
    if f == 1 and head + tail <= lmax:
        return True
    return at_h and P - a >= M


@njit(cache=True)
def _open_level(d, mode, K, succ_ptr, succ_dep, station, pos, emp, cfg, cfg_n):
    """Set the successor iterators of a freshly filled level ``d``."""
    c = station[d]
    min_ts = INF
    any_te = False
    for i in range(cfg_n[d]):
        if cfg[d, i, _TS] < min_ts:
            min_ts = cfg[d, i, _TS]
        if cfg[d, i, _TE] < INF:
            any_te = True
    lo = succ_ptr[c]
    hi = succ_ptr[c + 1]
    pos[d] = lo + np.searchsorted(succ_dep[lo:hi], min_ts)
    emp[d] = 0 if (mode == 2 and any_te) else K


@njit(cache=True)
def return_bounds(
    s, mode, K, is_h, interval, turn, succ_ptr, succ_trip, succ_dep, t_origin, t_dest, t_arr, t_km, e_km, lb, lbh, lbm,
    R, RH, SM, SMH, KR
):
    """Lower bounds on the km still needed after a scheduled trip, to finish at ``s``.

    ``R[j]``: the fewest km of any continuation after trip ``j`` that ends at
    ``s``; ``RH[j]``: the same through a maintenance station. A
    continuation is nothing (if ``j`` arrives at ``s``), a scheduled trip
    from there departing at or after ``arr_j + turn`` followed by its own
    continuation, or (mode 2) an empty leg to ``y`` followed by at least
    ``lb[y, s]`` km (``lbh[y, s]`` through a maintenance station). Maintenance
    times are ignored, so these are relaxations (lower bounds). Trips are
    processed by decreasing departure, keeping per station the suffix minima
    of ``km + R`` over its departures. ``KR`` (by successor position) is
    what taking the trip needs at least: ``km + R`` under "once", and under
    "interval" ``km + min(R, lbm[destination])`` (home, or the next
    maintenance station; ``INF`` when home is out of reach).
    """
    n = t_km.shape[0]
    pos_of = np.empty(n, dtype=np.int64)
    for q in range(succ_trip.shape[0]):
        pos_of[succ_trip[q]] = q
    # global order by decreasing (departure, index) = reverse of a sort by departure
    deps = np.empty(n, dtype=np.int64)
    for q in range(n):
        deps[succ_trip[q]] = succ_dep[q]
    order = np.argsort(deps * n + np.arange(n), kind="mergesort")
    for r in range(n - 1, -1, -1):
        j = order[r]
        x = t_dest[j]
        best = INF
        best_h = INF
        if x == s:
            best = 0
        lo = succ_ptr[x]
        hi = succ_ptr[x + 1]
        p = lo + np.searchsorted(succ_dep[lo:hi], t_arr[j] + turn)
        if p < hi:
            if SM[p] < best:
                best = SM[p]
            best_h = SMH[p]
        if mode == 2:
            for y in range(K):
                if y == x:
                    continue
                v = e_km[x, y] + lb[y, s]
                if v < best:
                    best = v
                vh = e_km[x, y] + lbh[y, s]
                if vh < best_h:
                    best_h = vh
        if is_h[x] and best < best_h:
            best_h = best
        if best > INF:
            best = INF
        if best_h > INF:
            best_h = INF
        R[j] = best
        RH[j] = best_h
        q = pos_of[j]
        o = t_origin[j]
        v = t_km[j] + best
        vh = t_km[j] + best_h
        if q + 1 < succ_ptr[o + 1]:
            if SM[q + 1] < v:
                v = SM[q + 1]
            if SMH[q + 1] < vh:
                vh = SMH[q + 1]
        SM[q] = v
        SMH[q] = vh
        if not interval:
            KR[q] = t_km[j] + best
        elif best >= INF:
            KR[q] = INF
        else:
            KR[q] = t_km[j] + min(best, lbm[x])


def _rule_dom(interval: bool):
    """``dom(fa, sa, ea, ma, ha, ta, fb, sb, eb, mb, hb, tb, cross)`` of one rule (see enumerate.py).

    Whether configuration A = (fa, sa, ea, ma, ha, ta) dominates B.
    ``cross``: a maintained configuration may dominate an unmaintained one
    (under "once" in mode 1 only: in mode 2 a later maintenance allows an
    extra empty leg). Under "interval" it always may (B can maintain
    wherever A can), and maintained ones compare head and tail km instead
    of the stop. The rule is a closure constant, so its branch is pruned
    (see :func:`_kernels`).
    """

    @njit(cache=True, inline="always")
    def dom(fa, sa, ea, ma, ha, ta, fb, sb, eb, mb, hb, tb, cross):
        if interval:
            if fa < fb or sa > sb or ea > eb:
                return False
            if fa == 1 and fb == 1 and (ha > hb or ta > tb):
                return False
            return True
        else:
            if fa < fb or (fa > fb and not cross):
                return False
            if sa > sb or ea > eb:
                return False
            if fb == 1 and ma > mb:
                return False
            return True

    return dom


_dom_once, _dom_interval = _rule_dom(False), _rule_dom(True)


def _rule_insert(interval: bool):
    """``insert(cfg, cfg_n, d, a, ts, te, flag, m, head, tail, cross)`` of one rule.

    Adds a configuration to level ``d`` unless dominated and drops those it
    dominates; returns ``False`` only if the level would exceed its
    capacity. Under "once" ``cfg`` holds the first 5 fields only (head and
    tail unused).
    """

    @njit(cache=True)
    def insert(cfg, cfg_n, d, a, ts, te, flag, m, head, tail, cross):
        n = cfg_n[d]
        for i in range(n):
            if interval:
                gone = _dom_interval(cfg[d, i, _FLAG], cfg[d, i, _TS], cfg[d, i, _TE], cfg[d, i, _M], cfg[d, i, _HEAD],
                                     cfg[d, i, _TAIL], flag, ts, te, m, head, tail, cross)
            else:
                gone = _dom_once(cfg[d, i, _FLAG], cfg[d, i, _TS], cfg[d, i, _TE], cfg[d, i, _M], 0, 0,
                                 flag, ts, te, m, 0, 0, cross)
            if gone:
                return True
        # remove entries dominated by the new one
        k = 0
        for i in range(n):
            if interval:
                keep = not _dom_interval(flag, ts, te, m, head, tail, cfg[d, i, _FLAG], cfg[d, i, _TS],
                                         cfg[d, i, _TE], cfg[d, i, _M], cfg[d, i, _HEAD], cfg[d, i, _TAIL], cross)
            else:
                keep = not _dom_once(flag, ts, te, m, 0, 0, cfg[d, i, _FLAG], cfg[d, i, _TS], cfg[d, i, _TE],
                                     cfg[d, i, _M], 0, 0, cross)
            if keep:
                if k != i:
                    for f in range(cfg.shape[2]):
                        cfg[d, k, f] = cfg[d, i, f]
                k += 1
        if k >= cfg.shape[1]:
            cfg_n[d] = k
            return False
        cfg[d, k, _A] = a
        cfg[d, k, _TS] = ts
        cfg[d, k, _TE] = te
        cfg[d, k, _FLAG] = flag
        cfg[d, k, _M] = m
        if interval:
            cfg[d, k, _HEAD] = head
            cfg[d, k, _TAIL] = tail
        cfg_n[d] = k + 1
        return True

    return insert


_insert_once, _insert_interval = _rule_insert(False), _rule_insert(True)


@njit(cache=True, inline="always")
def _children_once(cfg, cfg_n, d, i, nd, a, te, te_maint, at_h, mt, turn, cross):
    """Rule "once": the children of configuration ``i`` of level ``d`` at a stop reached at ``a``.

    Not maintained here (next empty leg at ``te``), and, while unmaintained
    at a maintenance station, maintained here (``te_maint``). ``False`` on
    overflow.
    """
    f = cfg[d, i, _FLAG]
    if not _insert_once(cfg, cfg_n, nd, a, a + turn, te, f, cfg[d, i, _M], 0, 0, cross):
        return False
    if f == 0 and at_h:
        if not _insert_once(cfg, cfg_n, nd, a, a + mt, te_maint, 1, nd, 0, 0, cross):
            return False
    return True


@njit(cache=True, inline="always")
def _children(cfg, cfg_n, d, i, nd, a, te, te_maint, at_h, w, run_km, home, s_h, M, P, lmax, mt, turn, cross):
    """Rule "interval": the children of configuration ``i`` of level ``d`` after a leg of ``w`` km.

    Not maintained here, and at a maintenance station also maintained
    here (tail 0). Returns ``_GONE`` when the km since the last stop (or
    before the first) pass ``l_max``, ``_OVER`` on overflow, ``_CLOSES``
    when the leg arrives ``home`` at the start and :func:`_closes` says
    the prefix is a cycle, else 0.
    """
    f = cfg[d, i, _FLAG]
    tail = (cfg[d, i, _TAIL] if f == 1 else run_km) + w
    if tail > lmax:
        return _GONE
    head = cfg[d, i, _HEAD] if f == 1 else tail
    if not _insert_interval(cfg, cfg_n, nd, a, a + turn, te, f, -1, head, tail, cross):
        return _OVER
    if at_h:
        if not _insert_interval(cfg, cfg_n, nd, a, a + mt, te_maint, 1, nd, head, 0, cross):
            return _OVER
    if home and _closes(f, head, tail, a, s_h, M, P, lmax):
        return _CLOSES
    return 0


def _kernels(interval: bool):
    """The search kernels of one maintenance rule: ``(init_search, run)``.

    ``interval`` is a constant of the compiled code (a closure variable), so
    numba prunes the other rule's branches before typing: the rule "once"
    compiles as if the rule "interval" did not exist, and the "interval"
    kernels compile only when first used. numba caches each variant apart
    (the closures hold nothing but the bool and call the helpers of their
    rule by global name: a captured dispatcher would change the cache key in
    every process).
    """

    @njit(cache=True)
    def init_search(s, mode, K, is_h, M, succ_ptr, succ_dep, st, station, fkm, ekm, nfull, pos, emp, cfg, cfg_n):
        """Reset the search state to stop 0 at start station ``s`` (output counters kept)."""
        st[0] = 0
        station[0] = s
        fkm[0] = 0
        ekm[0] = 0
        nfull[0] = 0
        cfg_n[0] = 0
        cross = mode == 1
        if interval:
            _insert_interval(cfg, cfg_n, 0, 0, 0, INF, 0, -1, 0, 0, cross)
            if is_h[s]:
                _insert_interval(cfg, cfg_n, 0, 0, M, M, 1, 0, 0, 0, cross)
        else:
            _insert_once(cfg, cfg_n, 0, 0, 0, INF, 0, -1, 0, 0, cross)
            if is_h[s]:
                _insert_once(cfg, cfg_n, 0, 0, M, M, 1, 0, 0, 0, cross)
        _open_level(0, mode, K, succ_ptr, succ_dep, station, pos, emp, cfg, cfg_n)


    @njit(cache=True)
    def run(
        s, mode, K, is_h, M, turn, lmax, P,
        succ_ptr, succ_trip, succ_dep,
        t_dest, t_dep, t_arr, t_km, e_km, e_min, lb, lbm, h_empty_back, R, RH, SM, SMH, KR,
        st, station, fkm, ekm, nfull, pos, emp, path, cfg, cfg_n,
        out_end, out_start, out_m, out_fkm, out_ekm, out_nfull, out_legs,
        max_rows, step_limit,
    ):
        """Advance the search from start ``s``; see the module docstring for the state.

        ``is_h[c]``: whether station ``c`` is a maintenance station;
        ``lbm[c]``: a lower bound on the km from ``c`` to a maintenance station;
        ``h_empty_back[b]``: for a maintenance station ``b``, the least km of an
        empty leg from ``b`` plus the station bound from there back to ``s``.
        Under "interval" the rows get ``m = -1``; the driver fills the stops.

        Returns ``DONE`` (search finished), ``PAUSED`` (``step_limit`` reached),
        ``FULL`` (an output buffer needs to grow), ``LIMIT`` (``max_rows`` rows
        written and one more cycle found; that cycle is not written) or
        ``CFG_OVERFLOW`` (more configurations than ``cfg`` holds: a bug under
        "once", a reason to grow ``cfg`` under "interval").
        """
        D = path.shape[0]
        rows_cap = out_end.shape[0]
        legs_cap = out_legs.shape[0]
        mt = M if M > turn else turn  # max(M, turn)
        cross = mode == 1
        steps = 0
        while True:
            d = st[0]
            if d < 0:
                return DONE
            if steps >= step_limit:
                return PAUSED
            if st[1] + 1 > rows_cap or st[2] + D + 1 > legs_cap:
                return FULL
            steps += 1
            st[3] += 1
            c = station[d]
            nd = d + 1
            run_km = fkm[d] + ekm[d]
            # the km the prefix already "uses" against l_max: all of it under "once";
            # under "interval" the least km since the last stop (before the first) over the configurations
            used = run_km
            if interval:
                for i in range(cfg_n[d]):
                    if cfg[d, i, _FLAG] == 1 and cfg[d, i, _TAIL] < used:
                        used = cfg[d, i, _TAIL]
            # --- choose the next leg ---------------------------------------------
            # skip the departures that cannot get home (or, "interval", to a maintenance station) within l_max
            q = pos[d]
            hi = succ_ptr[c + 1]
            room = lmax - used
            while q < hi and KR[q] > room:
                q += 1
            # each skipped departure counts as a step: the skips of one slice can run to n per step
            steps += q - pos[d]
            pos[d] = q
            if q < hi:
                j = succ_trip[q]
                pos[d] = q + 1
                dep = t_dep[j]
                b = t_dest[j]
                arr = t_arr[j]
                w = t_km[j]
                cfg_n[nd] = 0
                closes = False
                for i in range(cfg_n[d]):
                    if cfg[d, i, _TS] <= dep:
                        if interval:
                            status = _children(cfg, cfg_n, d, i, nd, arr, arr, arr + M, is_h[b], w, run_km, b == s,
                                               is_h[s], M, P, lmax, mt, turn, cross)
                            if status == _OVER:
                                return CFG_OVERFLOW
                            closes = closes or status == _CLOSES
                        elif not _children_once(cfg, cfg_n, d, i, nd, arr, arr, arr + M, is_h[b], mt, turn, cross):
                            return CFG_OVERFLOW
                if interval:
                    if cfg_n[nd] == 0:
                        continue
                leg = j
                back = R[j]
                back_h = RH[j]
                nf = nfull[d] + 1
                f_km = fkm[d] + w
                e_km_ = ekm[d]
            elif emp[d] < K:
                b = emp[d]
                emp[d] += 1
                if b == c:
                    continue
                w = e_km[c, b]
                if interval:
                    if used + w + min(lbm[b], lb[b, s]) > lmax:
                        continue
                else:
                    if run_km + w + lb[b, s] > lmax:
                        continue
                if interval:
                    # the second empty leg in a row: no third may follow, even after maintenance
                    second = d >= 1 and path[d - 1] < 0
                cfg_n[nd] = 0
                closes = False
                for i in range(cfg_n[d]):
                    te = cfg[d, i, _TE]
                    if te >= INF:
                        continue
                    a2 = te + e_min[c, b]
                    if a2 > P:
                        continue
                    if interval:
                        te2 = INF if second else a2 + M
                        status = _children(cfg, cfg_n, d, i, nd, a2, INF, te2, is_h[b], w, run_km, b == s, is_h[s], M,
                                           P, lmax, mt, turn, cross)
                        if status == _OVER:
                            return CFG_OVERFLOW
                        closes = closes or status == _CLOSES
                    elif not _children_once(cfg, cfg_n, d, i, nd, a2, INF, a2 + M, is_h[b], mt, turn, cross):
                        return CFG_OVERFLOW
                if cfg_n[nd] == 0:
                    continue
                leg = -1 - (c * K + b)
                # next comes a scheduled trip from b (or, after maintenance at b, an empty leg)
                min_ts = INF
                for i in range(cfg_n[nd]):
                    if cfg[nd, i, _TS] < min_ts:
                        min_ts = cfg[nd, i, _TS]
                lo = succ_ptr[b]
                hi = succ_ptr[b + 1]
                p = lo + np.searchsorted(succ_dep[lo:hi], min_ts)
                back = INF
                back_h = INF
                if p < hi:
                    back = SM[p]
                    back_h = SMH[p]
                if b == s:
                    back = 0
                if is_h[b]:
                    if h_empty_back[b] < back:
                        back = h_empty_back[b]
                    back_h = back
                nf = nfull[d]
                f_km = fkm[d]
                e_km_ = ekm[d] + w
            else:
                st[0] = d - 1
                continue
            path[d] = leg
            # --- is the prefix a cycle? (legs path[0..d], L = nd) ------------------
            has_maint = False
            if b == s and nf >= 1:
                best = -1
                if interval:
                    if closes:
                        best = nd  # any value: the driver computes the stops
                else:
                    for i in range(cfg_n[nd]):
                        if cfg[nd, i, _FLAG] == 1 and cfg[nd, i, _M] < nd:
                            if best < 0 or cfg[nd, i, _M] < best:
                                best = cfg[nd, i, _M]
                    if best < 0 and is_h[s]:
                        for i in range(cfg_n[nd]):
                            if P - cfg[nd, i, _A] >= M:
                                best = nd
                                break
                if best >= 0:
                    r = st[1]
                    if r >= max_rows:
                        return LIMIT
                    p = st[2]
                    for k in range(nd):
                        out_legs[p + k] = path[k]
                    st[2] = p + nd
                    out_end[r] = p + nd
                    out_start[r] = s
                    if interval:
                        out_m[r] = -1
                    else:
                        out_m[r] = best
                    out_fkm[r] = f_km
                    out_ekm[r] = e_km_
                    out_nfull[r] = nf
                    st[1] = r + 1
            # --- descend? ------------------------------------------------------------
            if nd >= D:
                continue
            km = f_km + e_km_
            if interval:
                if back >= INF:
                    continue
                # keep the configurations that can still reach a maintenance station, or home
                # and from there the first stop, within l_max
                k = 0
                for i in range(cfg_n[nd]):
                    if cfg[nd, i, _FLAG] == 1:
                        need = cfg[nd, i, _TAIL] + min(lbm[b], back + cfg[nd, i, _HEAD])
                    else:
                        need = km + lbm[b]
                    if need <= lmax:
                        if k != i:
                            for f in range(N_FIELDS):
                                cfg[nd, k, f] = cfg[nd, i, f]
                        k += 1
                cfg_n[nd] = k
                if k == 0:
                    continue
            else:
                if km + back > lmax:
                    continue
                for i in range(cfg_n[nd]):
                    if cfg[nd, i, _FLAG] == 1:
                        has_maint = True
                if not has_maint and not is_h[s] and km + back_h > lmax:
                    continue
            station[nd] = b
            fkm[nd] = f_km
            ekm[nd] = e_km_
            nfull[nd] = nf
            _open_level(nd, mode, K, succ_ptr, succ_dep, station, pos, emp, cfg, cfg_n)
            st[0] = nd

    return init_search, run


#: ``KERNELS[interval]``: the ``(init_search, run)`` of the rule "once" (False) or "interval" (True)
KERNELS = {False: _kernels(False), True: _kernels(True)}


# --- the canonical maintenance stops of a cycle (rule "interval") ----------------------

_BIG = np.int64(1) << np.int64(30)


@njit(cache=True, inline="always")
def _stop_ok(k, L, r, x, cand, sched, depk, P, M, turn):
    """Whether stop ``k``, released at ``r``, admits ``x`` (1: maintenance there) with its next leg."""
    if x == 1 and not cand[k]:
        return False
    if k == L:
        return r <= P and (x == 0 or P - r >= M)
    if sched[k]:
        w = depk[k] - r
        if w < 0 or (k >= 1 and w < turn) or (x == 1 and w < M):
            return False
        return True
    # an empty leg: only right after a scheduled one, or at a maintenance stop
    return x == 1 or (k >= 1 and sched[k - 1])


@njit(cache=True)
def _next_release(k, r, x, sched, arrk, emink, M):
    if sched[k]:
        return arrk[k]
    return r + M * x + emink[k]


@njit(cache=True, inline="always")
def _table(V, k, ci, nz, p, cum, lmax):
    """``V[k, ci, nz]``, or ``_BIG`` when the km since the last stop ``p`` already exceed ``l_max``."""
    if cum[k] - cum[p] > lmax:
        return _BIG
    return V[k, ci, nz]


@njit(cache=True)
def _stops_table(f, L, C, cpos, cidx, cand, sched, run, depk, base, cum, P, M, turn, lmax, V):
    """Fill ``V[k, ci, nz]``: fewest further stops from stop ``k`` given the first stop ``f``.

    The state is the last stop ``p = cpos[ci]`` (``f <= p < k``) and ``nz <=
    run[k]``, the maintenance stops in the run of empty legs before ``k``
    (the release of stop ``k`` is ``base[k] + M nz``). Only states with
    ``cum[k] - cum[p] <= l_max`` are filled; :func:`_table` reads the others
    as ``_BIG`` (infeasible).
    """
    head = cum[f]
    ci_f = cidx[f]
    hi = C
    for k in range(L, f, -1):
        while hi > 0 and cpos[hi - 1] >= k:
            hi -= 1
        for ci in range(hi - 1, ci_f - 1, -1):
            p = cpos[ci]
            if cum[k] - cum[p] > lmax:
                break
            for nz in range(run[k] + 1):
                r = base[k] + M * nz
                best = _BIG
                if _stop_ok(k, L, r, 0, cand, sched, depk, P, M, turn):
                    if k == L:
                        if cum[L] - cum[p] + head <= lmax:
                            best = 0
                    else:
                        v = _table(V, k + 1, ci, 0 if sched[k] else nz, p, cum, lmax)
                        if v < best:
                            best = v
                if cand[k] and _stop_ok(k, L, r, 1, cand, sched, depk, P, M, turn):
                    if k == L:
                        v = 1
                    else:
                        v = 1 + _table(V, k + 1, cidx[k], 0 if sched[k] else min(nz + 1, 2), k, cum, lmax)
                    if v < best:
                        best = v
                V[k, ci, nz] = best


@njit(cache=True)
def _cycle_stops(s, legs, K, is_h, M, turn, P, lmax, t_dest, t_dep, t_arr, t_km, e_km, e_min,
                 station, sched, run, depk, arrk, emink, base, cum, cand, cpos, cidx, V, out, o):
    """The canonical maintenance stops of one cycle into ``out[o:]``; returns how many (0: none feasible).

    Canonical: the fewest stops, then the lexicographically smallest list
    (README "Problem semantics", rule "interval"). Times are fixed by the
    legs except after empty legs, whose departure waits ``M`` at a
    maintenance stop; a backward table over (stop, last stop, maintenance
    stops in the current run of empty legs) gives the fewest stops for each
    first stop, and a forward pass picks the earliest stop that keeps the
    count. ``O(C^2 L)`` for ``C`` stops at maintenance stations (fewer:
    only last stops within ``l_max`` km are states, and the first stop that
    reaches ``ceil(total / l_max)`` stops ends the search).
    """
    L = legs.shape[0]
    station[0] = s
    cum[0] = 0
    for k in range(L):
        c = legs[k]
        if c >= 0:
            sched[k] = True
            depk[k] = t_dep[c]
            arrk[k] = t_arr[c]
            station[k + 1] = t_dest[c]
            cum[k + 1] = cum[k] + t_km[c]
        else:
            v = -1 - c
            a = v // K
            b = v % K
            sched[k] = False
            emink[k] = e_min[a, b]
            station[k + 1] = b
            cum[k + 1] = cum[k] + e_km[a, b]
    base[0] = 0
    run[0] = 0
    for k in range(L):
        base[k + 1] = _next_release(k, base[k], 0, sched, arrk, emink, M)
        run[k + 1] = 0 if sched[k] else min(run[k] + 1, 2)
    C = 0
    for k in range(L + 1):
        cand[k] = is_h[station[k]]
        cidx[k] = -1
        if cand[k]:
            cpos[C] = k
            cidx[k] = C
            C += 1
    # one stop, the earliest that works (the rule "once" restricted to these legs)
    if cum[L] <= lmax:
        for ci in range(C):
            f = cpos[ci]
            r = 0
            ok = True
            for k in range(L + 1):
                x = 1 if k == f else 0
                if not _stop_ok(k, L, r, x, cand, sched, depk, P, M, turn):
                    ok = False
                    break
                if k < L:
                    r = _next_release(k, r, x, sched, arrk, emink, M)
            if ok:
                out[o] = f
                return 1
    # fewest stops over every first stop f (no maintenance before f); each of the n
    # stretches has at most l_max km, so n >= ceil(total / l_max): stop there
    least = max(1, (cum[L] + lmax - 1) // lmax)
    best_n = _BIG
    best_f = -1
    for ci in range(C):
        if best_n == least:
            break
        f = cpos[ci]
        if cum[f] > lmax:
            break
        ok = True
        for k in range(f):
            if not _stop_ok(k, L, base[k], 0, cand, sched, depk, P, M, turn):
                ok = False
                break
        if not ok or not _stop_ok(f, L, base[f], 1, cand, sched, depk, P, M, turn):
            continue
        if f == L:
            n = 1
        else:
            _stops_table(f, L, C, cpos, cidx, cand, sched, run, depk, base, cum, P, M, turn, lmax, V)
            n = 1 + _table(V, f + 1, ci, 0 if sched[f] else 1, f, cum, lmax)
        if n < best_n:
            best_n = n
            best_f = f
    if best_f < 0 or best_n >= _BIG:
        return 0
    f = best_f
    out[o] = f
    n_out = 1
    if f < L:
        _stops_table(f, L, C, cpos, cidx, cand, sched, run, depk, base, cum, P, M, turn, lmax, V)
        p = f
        nz = 0 if sched[f] else 1
        need = best_n - 1
        for k in range(f + 1, L + 1):
            r = base[k] + M * nz
            take = False
            if cand[k] and cum[k] - cum[p] <= lmax and _stop_ok(k, L, r, 1, cand, sched, depk, P, M, turn):
                if k == L:
                    take = need == 1
                else:
                    take = 1 + _table(V, k + 1, cidx[k], 0 if sched[k] else min(nz + 1, 2), k, cum, lmax) == need
            if take:
                out[o + n_out] = k
                n_out += 1
                need -= 1
                p = k
                if k < L:
                    nz = 0 if sched[k] else min(nz + 1, 2)
            elif k < L and not sched[k]:
                pass  # nz unchanged through an empty leg without maintenance
            elif k < L:
                nz = 0
    return n_out


@njit(cache=True)
def canonical_stops(r0, r1, K, is_h, M, turn, P, lmax, t_dest, t_dep, t_arr, t_km, e_km, e_min,
                    out_end, out_start, out_m, out_legs, stop_end, stop_buf):
    """Canonical maintenance stops of the rows ``r0 .. r1-1``; ``out_m`` gets the first stop.

    ``stop_end[r]`` is the end offset of row ``r``'s stops in ``stop_buf``
    (its start is ``stop_end[r - 1]``, or 0). Returns the first row without
    a feasible stop list (a bug), or -1.
    """
    max_l = 1
    for r in range(r0, r1):
        lo = out_end[r - 1] if r > 0 else 0
        if out_end[r] - lo > max_l:
            max_l = out_end[r] - lo
    n = max_l + 1
    station = np.empty(n, dtype=np.int64)
    sched = np.empty(n, dtype=np.bool_)
    run = np.empty(n, dtype=np.int64)
    depk = np.empty(n, dtype=np.int64)
    arrk = np.empty(n, dtype=np.int64)
    emink = np.empty(n, dtype=np.int64)
    base = np.empty(n, dtype=np.int64)
    cum = np.empty(n, dtype=np.int64)
    cand = np.empty(n, dtype=np.bool_)
    cpos = np.empty(n, dtype=np.int64)
    cidx = np.empty(n, dtype=np.int64)
    V = np.empty((n, n, 3), dtype=np.int64)
    o = stop_end[r0 - 1] if r0 > 0 else 0
    for r in range(r0, r1):
        lo = out_end[r - 1] if r > 0 else 0
        cnt = _cycle_stops(np.int64(out_start[r]), out_legs[lo:out_end[r]], K, is_h, M, turn, P, lmax,
                           t_dest, t_dep, t_arr, t_km, e_km, e_min,
                           station, sched, run, depk, arrk, emink, base, cum, cand, cpos, cidx, V, stop_buf, o)
        if cnt == 0:
            return r
        out_m[r] = stop_buf[o]
        o += cnt
        stop_end[r] = o
    return -1
