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
- ``cfg`` (D + 1, C, 5): the non-dominated configurations of every level,
  each ``(a, t_sched, t_empty, maintained, m)``, and ``cfg_n`` (D + 1,);
- the output buffers ``out_*`` (one row per cycle) and ``out_legs``.

:func:`run` advances the search by at most ``step_limit`` successor
examinations and returns a status, so that the Python driver can check
budgets, grow full buffers and update a progress bar between calls.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["INF", "N_CFG", "DONE", "PAUSED", "FULL", "LIMIT", "CFG_OVERFLOW", "init_search", "run"]

#: "never": the empty-leg time of a configuration that may not start one
INF = np.int64(1) << np.int64(40)
#: configurations kept per level (at most 3 are ever needed, see enumerate.py)
N_CFG = 6

DONE, PAUSED, FULL, LIMIT, CFG_OVERFLOW = 0, 1, 2, 3, 4

_A, _TS, _TE, _FLAG, _M = 0, 1, 2, 3, 4


@njit(cache=True, inline="always")
def _dom(fa, sa, ea, ma, fb, sb, eb, mb, cross):
    """Whether configuration A = (fa, sa, ea, ma) dominates B (see enumerate.py).

    ``cross``: a maintained configuration may dominate an unmaintained one
    (mode 1 only; in mode 2 a later maintenance allows an extra empty leg).
    """
    if fa < fb or (fa > fb and not cross):
        return False
    if sa > sb or ea > eb:
        return False
    if fb == 1 and ma > mb:
        return False
    return True


@njit(cache=True)
def _insert(cfg, cfg_n, d, a, ts, te, flag, m, cross):
    """Add a configuration to level ``d`` unless dominated; drop those it dominates.

    Returns ``False`` only if the level would exceed ``N_CFG`` entries.
    """
    n = cfg_n[d]
    for i in range(n):
        if _dom(cfg[d, i, _FLAG], cfg[d, i, _TS], cfg[d, i, _TE], cfg[d, i, _M], flag, ts, te, m, cross):
            return True
    # remove entries dominated by the new one
    k = 0
    for i in range(n):
        dominated = _dom(flag, ts, te, m, cfg[d, i, _FLAG], cfg[d, i, _TS], cfg[d, i, _TE], cfg[d, i, _M], cross)
        if not dominated:
            if k != i:
                for f in range(5):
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
    cfg_n[d] = k + 1
    return True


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
def init_search(s, mode, K, H, M, succ_ptr, succ_dep, st, station, fkm, ekm, nfull, pos, emp, cfg, cfg_n):
    """Reset the search state to stop 0 at start station ``s`` (output counters kept)."""
    st[0] = 0
    station[0] = s
    fkm[0] = 0
    ekm[0] = 0
    nfull[0] = 0
    cfg_n[0] = 0
    cross = mode == 1
    _insert(cfg, cfg_n, 0, 0, 0, INF, 0, -1, cross)
    if s == H:
        _insert(cfg, cfg_n, 0, 0, M, M, 1, 0, cross)
    _open_level(0, mode, K, succ_ptr, succ_dep, station, pos, emp, cfg, cfg_n)


@njit(cache=True)
def return_bounds(
    s, mode, K, H, turn, succ_ptr, succ_trip, succ_dep, t_origin, t_dest, t_arr, t_km, e_km, lb, R, RH, SM, SMH, KR
):
    """Lower bounds on the km still needed after a scheduled trip, to finish at ``s``.

    ``R[j]``: the fewest km of any continuation after trip ``j`` that ends at
    ``s``; ``RH[j]``: the same through the maintenance station ``H``. A
    continuation is nothing (if ``j`` arrives at ``s``), a scheduled trip
    from there departing at or after ``arr_j + turn`` followed by its own
    continuation, or (mode 2) an empty leg to ``y`` followed by at least
    ``lb[y, s]`` km. Maintenance times are ignored, so these are relaxations
    (lower bounds). Trips are processed by decreasing departure, keeping per
    station the suffix minima of ``km + R`` over its departures.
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
                vh = e_km[x, y] + (lb[y, H] + lb[H, s])
                if vh < best_h:
                    best_h = vh
        if x == H and best < best_h:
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
        KR[q] = t_km[j] + best


@njit(cache=True)
def run(
    s, mode, K, H, M, turn, lmax, P,
    succ_ptr, succ_trip, succ_dep,
    t_dest, t_dep, t_arr, t_km, e_km, e_min, lb, R, RH, SM, SMH, KR,
    st, station, fkm, ekm, nfull, pos, emp, path, cfg, cfg_n,
    out_end, out_start, out_m, out_fkm, out_ekm, out_nfull, out_legs,
    max_rows, step_limit,
):
    """Advance the search from start ``s``; see the module docstring for the state.

    Returns ``DONE`` (search finished), ``PAUSED`` (``step_limit`` reached),
    ``FULL`` (an output buffer needs to grow), ``LIMIT`` (``max_rows`` rows
    written and one more cycle found; that cycle is not written) or
    ``CFG_OVERFLOW`` (more than ``N_CFG`` configurations, a bug).
    """
    D = path.shape[0]
    rows_cap = out_end.shape[0]
    legs_cap = out_legs.shape[0]
    mt = M if M > turn else turn  # max(M, turn)
    cross = mode == 1
    # after maintenance at H another empty leg may follow: its bound back to s
    h_empty_back = INF
    for y in range(K):
        if y != H and e_km[H, y] + lb[y, s] < h_empty_back:
            h_empty_back = e_km[H, y] + lb[y, s]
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
        # --- choose the next leg ---------------------------------------------
        # skip the departures that cannot get home within l_max (a tight inner loop)
        q = pos[d]
        hi = succ_ptr[c + 1]
        room = lmax - fkm[d] - ekm[d]
        while q < hi and KR[q] > room:
            q += 1
        pos[d] = q
        if q < hi:
            j = succ_trip[q]
            pos[d] = q + 1
            dep = t_dep[j]
            b = t_dest[j]
            arr = t_arr[j]
            cfg_n[nd] = 0
            for i in range(cfg_n[d]):
                if cfg[d, i, _TS] <= dep:
                    if not _insert(cfg, cfg_n, nd, arr, arr + turn, arr, cfg[d, i, _FLAG], cfg[d, i, _M], cross):
                        return CFG_OVERFLOW
                    if cfg[d, i, _FLAG] == 0 and b == H:
                        if not _insert(cfg, cfg_n, nd, arr, arr + mt, arr + M, 1, nd, cross):
                            return CFG_OVERFLOW
            leg = j
            back = R[j]
            back_h = RH[j]
            nf = nfull[d] + 1
            f_km = fkm[d] + t_km[j]
            e_km_ = ekm[d]
        elif emp[d] < K:
            b = emp[d]
            emp[d] += 1
            if b == c:
                continue
            if fkm[d] + ekm[d] + e_km[c, b] + lb[b, s] > lmax:
                continue
            cfg_n[nd] = 0
            for i in range(cfg_n[d]):
                te = cfg[d, i, _TE]
                if te >= INF:
                    continue
                a2 = te + e_min[c, b]
                if a2 > P:
                    continue
                if not _insert(cfg, cfg_n, nd, a2, a2 + turn, INF, cfg[d, i, _FLAG], cfg[d, i, _M], cross):
                    return CFG_OVERFLOW
                if cfg[d, i, _FLAG] == 0 and b == H:
                    if not _insert(cfg, cfg_n, nd, a2, a2 + mt, a2 + M, 1, nd, cross):
                        return CFG_OVERFLOW
            if cfg_n[nd] == 0:
                continue
            leg = -1 - (c * K + b)
            # next comes a scheduled trip from b (or, after maintenance at H, an empty leg)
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
            if b == H:
                if h_empty_back < back:
                    back = h_empty_back
                back_h = back
            nf = nfull[d]
            f_km = fkm[d]
            e_km_ = ekm[d] + e_km[c, b]
        else:
            st[0] = d - 1
            continue
        path[d] = leg
        # --- is the prefix a cycle? (legs path[0..d], L = nd) ------------------
        has_maint = False
        if b == s and nf >= 1:
            best = -1
            for i in range(cfg_n[nd]):
                if cfg[nd, i, _FLAG] == 1 and cfg[nd, i, _M] < nd:
                    if best < 0 or cfg[nd, i, _M] < best:
                        best = cfg[nd, i, _M]
            if best < 0 and s == H:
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
                out_m[r] = best
                out_fkm[r] = f_km
                out_ekm[r] = e_km_
                out_nfull[r] = nf
                st[1] = r + 1
        # --- descend? ------------------------------------------------------------
        if nd >= D:
            continue
        km = f_km + e_km_
        if km + back > lmax:
            continue
        for i in range(cfg_n[nd]):
            if cfg[nd, i, _FLAG] == 1:
                has_maint = True
        if not has_maint and s != H and km + back_h > lmax:
            continue
        station[nd] = b
        fkm[nd] = f_km
        ekm[nd] = e_km_
        nfull[nd] = nf
        _open_level(nd, mode, K, succ_ptr, succ_dep, station, pos, emp, cfg, cfg_n)
        st[0] = nd
