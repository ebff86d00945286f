"""The cycle pool: every enumerated cycle, stored as flat arrays.

A pool of ``n`` cycles over a timetable of ``N`` trips holds

- ``trip_ptr`` (n+1,), ``trip_idx`` (nnz,): CSR rows of the trip indices of
  each cycle, in driving order (the trip-to-cycle incidence);
- ``leg_ptr`` (n+1,), ``leg_code`` (nlegs,): every leg in driving order, a
  scheduled trip as its index ``t >= 0`` and an empty trip from station ``a``
  to station ``b`` as ``-1 - (a * K + b)`` (``K`` stations);
- per cycle: ``start`` station index, ``maint_stop`` (the stop index where
  maintenance is done, see :mod:`rsbench.formulations.plan`; the first one
  when there are several), ``full_km``, ``empty_km``, ``n_full`` (number of
  scheduled trips) and ``weight = 2 * full_km - empty_km``;
- optionally ``stop_ptr`` (n+1,), ``stop_idx``: CSR rows of every
  maintenance stop of each cycle, ascending (pools of the maintenance rule
  ``"interval"``); ``None`` means one stop per cycle, ``maint_stop``.

The incidence is everything the conflict graph needs: two cycles conflict
when they share a trip, so the graph is never stored.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from ..instances.model import Timetable
from .plan import Cycle, EmptyLeg, Plan

__all__ = ["CyclePool", "encode_empty", "decode_empty"]


def encode_empty(a: int, b: int, n_stations: int) -> int:
    """Leg code of the empty trip from station ``a`` to ``b``."""
    return -1 - (a * n_stations + b)


def decode_empty(code: int, n_stations: int) -> tuple[int, int]:
    """Inverse of :func:`encode_empty`."""
    v = -1 - int(code)
    return divmod(v, n_stations)


_INT_FIELDS = ("start", "maint_stop", "full_km", "empty_km", "n_full", "weight")


@dataclass(frozen=True, eq=False)
class CyclePool:
    """Cycles of one timetable in CSR form. See the module docstring."""

    timetable: Timetable
    mode: int
    trip_ptr: np.ndarray
    trip_idx: np.ndarray
    leg_ptr: np.ndarray
    leg_code: np.ndarray
    start: np.ndarray
    maint_stop: np.ndarray
    full_km: np.ndarray
    empty_km: np.ndarray
    n_full: np.ndarray
    weight: np.ndarray
    stop_ptr: np.ndarray | None = None
    stop_idx: np.ndarray | None = None

    def __post_init__(self):
        n = len(self.start)
        if len(self.trip_ptr) != n + 1 or len(self.leg_ptr) != n + 1:
            raise ValueError("CyclePool: pointer arrays must have n_cycles + 1 entries")
        for name in _INT_FIELDS:
            if len(getattr(self, name)) != n:
                raise ValueError(f"CyclePool.{name}: expected {n} entries")
        if (self.stop_ptr is None) != (self.stop_idx is None):
            raise ValueError("CyclePool: stop_ptr and stop_idx go together")
        if self.stop_ptr is not None:
            if len(self.stop_ptr) != n + 1:
                raise ValueError("CyclePool.stop_ptr: expected n_cycles + 1 entries")
            self.stop_ptr.setflags(write=False)
            self.stop_idx.setflags(write=False)
        for name in ("trip_ptr", "trip_idx", "leg_ptr", "leg_code", *_INT_FIELDS):
            getattr(self, name).setflags(write=False)

    # size -------------------------------------------------------------------
    def __len__(self) -> int:
        return len(self.start)

    @property
    def n_cycles(self) -> int:
        return len(self.start)

    @property
    def n_trips(self) -> int:
        return self.timetable.n_trips

    @property
    def nbytes(self) -> int:
        extra = 0 if self.stop_ptr is None else self.stop_ptr.nbytes + self.stop_idx.nbytes
        return extra + sum(
            getattr(self, f).nbytes for f in ("trip_ptr", "trip_idx", "leg_ptr", "leg_code", *_INT_FIELDS)
        )

    # rows -------------------------------------------------------------------
    def trips_of(self, i: int) -> np.ndarray:
        return self.trip_idx[self.trip_ptr[i] : self.trip_ptr[i + 1]]

    def legs_of(self, i: int) -> np.ndarray:
        return self.leg_code[self.leg_ptr[i] : self.leg_ptr[i + 1]]

    def stops_of(self, i: int) -> tuple[int, ...]:
        """Every maintenance stop of cycle ``i``, ascending."""
        if self.stop_ptr is None:
            return (int(self.maint_stop[i]),)
        return tuple(int(x) for x in self.stop_idx[self.stop_ptr[i] : self.stop_ptr[i + 1]])

    def cycle(self, i: int) -> Cycle:
        """Cycle ``i`` in plan form (trip ids and station codes)."""
        tt = self.timetable
        codes = tt.network.codes
        k = len(codes)
        legs = []
        for c in self.legs_of(i):
            if c >= 0:
                legs.append(tt.ids[c])
            else:
                a, b = decode_empty(c, k)
                legs.append(EmptyLeg(codes[a], codes[b]))
        return Cycle(codes[self.start[i]], tuple(legs), maintenance_stops=self.stops_of(i))

    def to_plan(self, indices) -> Plan:
        """The plan made of the cycles at ``indices``."""
        return Plan(tuple(self.cycle(int(i)) for i in indices))

    def key(self, i: int) -> tuple:
        """Identity of a cycle: its start and its leg sequence (DESIGN.md)."""
        return (int(self.start[i]), tuple(int(c) for c in self.legs_of(i)))

    # incidence --------------------------------------------------------------
    def incidence(self) -> sp.csr_matrix:
        """Cycle-by-trip 0/1 matrix (n_cycles x n_trips), CSR."""
        data = np.ones(len(self.trip_idx), dtype=np.int8)
        return sp.csr_matrix(
            (data, self.trip_idx.astype(np.int64), self.trip_ptr.astype(np.int64)),
            shape=(self.n_cycles, self.n_trips),
        )

    def trip_to_cycles(self) -> tuple[np.ndarray, np.ndarray]:
        """CSR of the transpose: ``(ptr, cycles)`` with the cycles of each trip."""
        order = np.argsort(self.trip_idx, kind="stable")
        rows = np.repeat(np.arange(self.n_cycles, dtype=np.int64), np.diff(self.trip_ptr))
        counts = np.bincount(self.trip_idx, minlength=self.n_trips)
        ptr = np.zeros(self.n_trips + 1, dtype=np.int64)
        np.cumsum(counts, out=ptr[1:])
        return ptr, rows[order]

    # building ---------------------------------------------------------------
    def select(self, indices) -> "CyclePool":
        """A pool of the cycles at ``indices`` (same timetable), in that order."""
        idx = np.asarray(indices, dtype=np.int64)
        tp, ti = _gather_csr(self.trip_ptr, self.trip_idx, idx)
        lp, lc = _gather_csr(self.leg_ptr, self.leg_code, idx)
        sp_, si = (None, None) if self.stop_ptr is None else _gather_csr(self.stop_ptr, self.stop_idx, idx)
        return CyclePool(
            self.timetable,
            self.mode,
            tp,
            ti,
            lp,
            lc,
            *(np.array(getattr(self, f)[idx]) for f in _INT_FIELDS),
            sp_,
            si,
        )

    @classmethod
    def from_cycles(cls, timetable: Timetable, mode: int, rows) -> "CyclePool":
        """Build a pool from ``(start, leg_codes, maint_stop)`` rows.

        ``maint_stop`` is a stop index or a sequence of them (ascending; the
        pool then keeps them all in ``stop_ptr`` / ``stop_idx``). Distances
        are computed from the timetable and network; meant for tests and
        small pools (the enumerator fills the arrays directly).
        """
        rows = list(rows)
        k = timetable.network.n_stations
        km = timetable.network.km
        starts, maints, full, empty, nfull = [], [], [], [], []
        trip_ptr, trip_idx, leg_ptr, leg_code = [0], [], [0], []
        stop_ptr, stop_idx = [0], []
        for start, legs, ms in rows:
            stops = [int(x) for x in ms] if np.ndim(ms) else [int(ms)]
            stop_idx.extend(stops)
            stop_ptr.append(len(stop_idx))
            ms = stops[0]
            f = e = nf = 0
            for c in legs:
                c = int(c)
                leg_code.append(c)
                if c >= 0:
                    trip_idx.append(c)
                    f += int(timetable.km[c])
                    nf += 1
                else:
                    a, b = decode_empty(c, k)
                    e += int(km[a, b])
            trip_ptr.append(len(trip_idx))
            leg_ptr.append(len(leg_code))
            starts.append(start)
            maints.append(ms)
            full.append(f)
            empty.append(e)
            nfull.append(nf)
        full_a = np.array(full, dtype=np.int64)
        empty_a = np.array(empty, dtype=np.int64)
        return cls(
            timetable,
            mode,
            np.array(trip_ptr, dtype=np.int64),
            np.array(trip_idx, dtype=np.int32),
            np.array(leg_ptr, dtype=np.int64),
            np.array(leg_code, dtype=np.int32),
            np.array(starts, dtype=np.int16),
            np.array(maints, dtype=np.int16),
            full_a,
            empty_a,
            np.array(nfull, dtype=np.int32),
            2 * full_a - empty_a,
            *(
                (np.array(stop_ptr, dtype=np.int64), np.array(stop_idx, dtype=np.int16))
                if len(stop_idx) > len(rows)
                else (None, None)
            ),
        )


def _gather_csr(ptr: np.ndarray, data: np.ndarray, rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    lengths = ptr[rows + 1] - ptr[rows]
    new_ptr = np.zeros(len(rows) + 1, dtype=np.int64)
    np.cumsum(lengths, out=new_ptr[1:])
    if len(rows) == 0:
        return new_ptr, data[:0].copy()
    starts = np.repeat(ptr[rows] - new_ptr[:-1], lengths)
    pos = np.arange(new_ptr[-1], dtype=np.int64) + starts
    return new_ptr, data[pos].copy()
