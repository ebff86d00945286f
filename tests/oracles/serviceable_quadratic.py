"""The quadratic serviceability programmes, frozen: the slow reference of ``rsbench.instances.checks``.

These are the kernels ``unserviceable_trips`` used before it became
near-linear (issue 17): every pair of trips ``j < j2`` is tried as a
connection, ``O(K n^2)`` time. The fast kernels aggregate the sources of
a connection per station pair instead; on every instance both must give
the same answer (``tests/instances/test_checks.py``).
"""

import numba
import numpy as np

from rsbench.instances.checks import (
    INF, _OVERFLOW, _exact_serviceable, _exact_serviceable_interval, _front_add, _gap_option, _extend_prefixes,
    _interval_ends, _interval_ok, _label_arrays,
)

__all__ = ["quadratic_once", "quadratic_interval"]


@numba.njit(cache=True)
def _connection(x, t, y, dep2, hs, mm, tau, ekm, emin):
    """km of the cheapest connection from (station x, time t) to a trip from y at dep2.

    Returns (without maintenance, with one maintenance at a station of
    ``hs``); INF when impossible.
    """
    c0 = INF
    if y == x:
        if dep2 >= t + tau:
            c0 = 0
    elif dep2 >= t + emin[x, y] + tau:
        c0 = ekm[x, y]
    c1 = INF
    mt = max(mm, tau)
    for h in hs:
        if x == h:
            if y == h:
                if dep2 >= t + mt:
                    c1 = min(c1, 0)
            elif dep2 >= t + mm + emin[h, y] + tau:
                c1 = min(c1, ekm[h, y])
        else:
            if y == h:
                if dep2 >= t + emin[x, h] + mt:
                    c1 = min(c1, ekm[x, h])
            elif dep2 >= t + emin[x, h] + mm + emin[h, y] + tau:
                c1 = min(c1, ekm[x, h] + ekm[h, y])
    return c0, c1


@numba.njit(cache=True)
def _serviceable_core(o, d, dep, arr, tkm, ekm, emin, hs, mm, tau, period, lmax):
    n = o.shape[0]
    k = ekm.shape[0]
    is_h = np.zeros(k, dtype=np.bool_)
    for h in hs:
        is_h[h] = True
    pre = np.full((k, 2, n), INF, dtype=np.int64)
    suf = np.full((k, 2, n), INF, dtype=np.int64)
    # starts: (s, minute 0) -> first trip j
    for j in range(n):
        y = o[j]
        pre[y, 0, j] = tkm[j]
        if is_h[y] and dep[j] >= mm:
            pre[y, 1, j] = tkm[j]
        for h in hs:
            if y != h and dep[j] >= mm + emin[h, y] + tau:
                pre[h, 1, j] = min(pre[h, 1, j], ekm[h, y] + tkm[j])
    # ends: after trip j -> back at s by the end of the period
    for j in range(n):
        x = d[j]
        t = arr[j]
        for s in range(k):
            if x == s:
                suf[s, 0, j] = 0
                if is_h[s] and period - t >= mm:
                    suf[s, 1, j] = 0
            else:
                a2 = t + emin[x, s]
                if a2 <= period:
                    suf[s, 0, j] = min(suf[s, 0, j], ekm[x, s])
                    if is_h[s] and period - a2 >= mm:
                        suf[s, 1, j] = min(suf[s, 1, j], ekm[x, s])
            for h in hs:
                if s == h:
                    continue
                if x == h:
                    if t + mm + emin[h, s] <= period:
                        suf[s, 1, j] = min(suf[s, 1, j], ekm[h, s])
                elif t + emin[x, h] + mm + emin[h, s] <= period:
                    suf[s, 1, j] = min(suf[s, 1, j], ekm[x, h] + ekm[h, s])
    # forward over trips in departure order (the arrays are sorted by departure)
    for j in range(n):
        for j2 in range(j + 1, n):
            if dep[j2] < arr[j]:
                continue
            c0, c1 = _connection(d[j], arr[j], o[j2], dep[j2], hs, mm, tau, ekm, emin)
            if c0 >= INF and c1 >= INF:
                continue
            cm = min(c0, c1)
            for s in range(k):
                p0 = pre[s, 0, j]
                p1 = pre[s, 1, j]
                if p0 < INF:
                    if c0 < INF:
                        pre[s, 0, j2] = min(pre[s, 0, j2], p0 + c0 + tkm[j2])
                    if c1 < INF:
                        pre[s, 1, j2] = min(pre[s, 1, j2], p0 + c1 + tkm[j2])
                if p1 < INF:
                    pre[s, 1, j2] = min(pre[s, 1, j2], p1 + cm + tkm[j2])
    # backward
    for j in range(n - 1, -1, -1):
        for j2 in range(j + 1, n):
            if dep[j2] < arr[j]:
                continue
            c0, c1 = _connection(d[j], arr[j], o[j2], dep[j2], hs, mm, tau, ekm, emin)
            if c0 >= INF and c1 >= INF:
                continue
            for s in range(k):
                q0 = suf[s, 0, j2]
                q1 = suf[s, 1, j2]
                if c0 < INF:
                    if q0 < INF:
                        suf[s, 0, j] = min(suf[s, 0, j], c0 + tkm[j2] + q0)
                    if q1 < INF:
                        suf[s, 1, j] = min(suf[s, 1, j], c0 + tkm[j2] + q1)
                if c1 < INF:
                    q = min(q0, q1)
                    if q < INF:
                        suf[s, 1, j] = min(suf[s, 1, j], c1 + tkm[j2] + q)
    ok = np.zeros(n, dtype=np.bool_)
    for j in range(n):
        for s in range(k):
            best = INF
            if pre[s, 1, j] < INF:
                q = min(suf[s, 0, j], suf[s, 1, j])
                if q < INF:
                    best = min(best, pre[s, 1, j] + q)
            if pre[s, 0, j] < INF and suf[s, 1, j] < INF:
                best = min(best, pre[s, 0, j] + suf[s, 1, j])
            if best <= lmax:
                ok[j] = True
                break
    return ok


@numba.njit(cache=True)
def _extend_suffixes(Q0, qf, ql, qn, j, j2, kind, a, b, w, lmax):
    """Suffixes after trip ``j`` through a gap option ``(kind, a, b)`` and the suffixes after trip ``j2``.

    ``False`` when a front is full.
    """
    for s in range(Q0.shape[0]):
        if kind == 0:
            if a + w + Q0[s, j2] <= lmax:
                Q0[s, j] = min(Q0[s, j], a + w + Q0[s, j2])
            for i in range(qn[s, j2]):
                f2 = a + w + qf[s, j2, i]
                if f2 <= lmax and not _front_add(qf, ql, qn, s, j, f2, ql[s, j2, i]):
                    return False
        else:
            last = INF
            if b + w + Q0[s, j2] <= lmax:
                last = b + w + Q0[s, j2]  # the last maintenance stop is in this gap
            for i in range(qn[s, j2]):
                if b + w + qf[s, j2, i] <= lmax and ql[s, j2, i] < last:
                    last = ql[s, j2, i]
            if last < INF and not _front_add(qf, ql, qn, s, j, a, last):
                return False
    return True


@numba.njit(cache=True)
def _interval_core(o, d, dep, arr, tkm, conn, start, end, period, lmax, cap):
    """The frozen quadratic "interval" programme: every pair ``j < j2`` through every gap option.

    ``(ok, status)`` as in ``rsbench.instances.checks._interval_core``.
    """
    n, K, Q = o.shape[0], conn.shape[0], conn.shape[2]
    ok = np.zeros(n, dtype=np.bool_)
    P0, ph, pt, pn, Q0, qf, ql, qn = _label_arrays(K, n, cap)
    if not _interval_ends(o, d, dep, arr, tkm, start, end, period, lmax, P0, ph, pt, pn, Q0, qf, ql, qn):
        return ok, _OVERFLOW
    # forward (a trip's successors depart after it, so they come later in this order), then backward
    for forward in (True, False):
        for step in range(n):
            j = step if forward else n - 1 - step
            x = d[j]
            for j2 in range(j + 1, n):
                for q in range(Q):
                    kind, a, b = _gap_option(conn, x, o[j2], q, dep[j2] - arr[j])
                    if kind < 0:
                        continue
                    if forward:
                        fine = _extend_prefixes(P0, ph, pt, pn, j, P0, ph, pt, pn, j2, kind, a, b, tkm[j2], lmax)
                    else:
                        fine = _extend_suffixes(Q0, qf, ql, qn, j, j2, kind, a, b, tkm[j2], lmax)
                    if not fine:
                        return ok, _OVERFLOW
    _interval_ok(ok, P0, ph, pt, pn, Q0, qf, ql, qn, lmax)
    return ok, 0


def quadratic_once(inst) -> np.ndarray:
    """Rule "once": whether each trip lies on a feasible mode-2 cycle (trip order)."""
    return _exact_serviceable(inst, core=_serviceable_core)


def quadratic_interval(inst, cap: int = 8) -> np.ndarray:
    """Rule "interval": whether each trip lies on a feasible mode-2 cycle (trip order)."""
    return _exact_serviceable_interval(inst, cap, core=_interval_core)
