"""Value objects of a rolling stock planning instance.

All objects are frozen and validated once, at construction. Times are whole
minutes from the start of day 1 (minute 0), distances whole kilometres.
Arrays are numpy arrays marked read-only.

Semantics (binding, see DESIGN.md "The problem, precisely"):

- a :class:`Network` gives, for every ordered pair of stations, the rail
  distance ``km[a, b]`` and the travel time ``minutes[a, b]`` (zero on the
  diagonal, positive elsewhere);
- a :class:`Timetable` holds trips over ``days`` days; every trip departs and
  arrives inside the planning period ``[0, days * 1440]``;
- :class:`Params` are the planning parameters (paper defaults), including
  the maintenance rule (``"once"`` or ``"interval"``) and the maintenance
  stations.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Iterable, Sequence

import numpy as np

from .errors import InstanceError

__all__ = [
    "MINUTES_PER_DAY",
    "MAX_DAYS",
    "MAX_PERIOD",
    "MAX_KM",
    "MAX_L_MAX_KM",
    "MAX_THRESHOLD",
    "MAINTENANCE_RULES",
    "Network",
    "Trip",
    "Timetable",
    "Params",
    "Instance",
]

MINUTES_PER_DAY = 1440

# Ranges of the numeric fields, checked at construction (so on every load). The
# kernels hold times and km in int64 and use 2**40 as "unreachable"
# (formulations/_enumerate_core.py): with these caps every sum of km along a
# cycle of at most 10**6 legs stays below it, and every time below 2**23.

#: the longest planning period in days (ten years); a timetable has ``1 <= days <= MAX_DAYS``
MAX_DAYS = 3660
#: minutes of the longest period, ``MAX_DAYS * 1440``; the bound of every time field
MAX_PERIOD = MAX_DAYS * MINUTES_PER_DAY
#: the most km of one trip or one empty leg (``network.km``, ``trips[i].km``: ``1 .. MAX_KM``)
MAX_KM = 100_000
#: the largest distance limit ``params.l_max_km`` (``1 .. MAX_L_MAX_KM``)
MAX_L_MAX_KM = 10_000_000
#: the largest mode-switch threshold ``params.threshold`` (``0 .. MAX_THRESHOLD``, a number of trips)
MAX_THRESHOLD = 10_000_000


def _frozen_array(values, dtype, name: str, shape=None) -> np.ndarray:
    arr = np.asarray(values)
    if arr.dtype.kind == "f":
        if not np.all(np.isfinite(arr)) or not np.all(arr == np.round(arr)):
            raise InstanceError(f"{name}: expected whole numbers, got non-integer values")
    elif arr.size and arr.dtype.kind not in "iub":
        raise InstanceError(f"{name}: expected integers, got dtype {arr.dtype}")
    arr = np.array(arr, dtype=dtype)
    if shape is not None and arr.shape != shape:
        raise InstanceError(f"{name}: expected shape {shape}, got {arr.shape}")
    arr.setflags(write=False)
    return arr


def _is_int(x) -> bool:
    return isinstance(x, (int, np.integer)) and not isinstance(x, (bool, np.bool_))


@dataclass(frozen=True, eq=False)
class Network:
    """Stations with rail km and travel minutes for every ordered pair.

    Parameters
    ----------
    codes : sequence of str
        Short unique station codes (``"HAM"``), the keys used in files.
    km, minutes : (K, K) integer arrays
        ``km[a, b]`` and ``minutes[a, b]`` for the empty trip from a to b;
        zero on the diagonal, positive off it.
    names : sequence of str, optional
        Human-readable names; default the codes.

    Examples
    --------
    >>> net = Network(("A", "B"), [[0, 100], [100, 0]], [[0, 60], [60, 0]])
    >>> net.index("B"), int(net.km[0, 1])
    (1, 100)
    >>> Network(("A", "A"), [[0, 1], [1, 0]], [[0, 1], [1, 0]])
    Traceback (most recent call last):
    ...
    rsbench.instances.errors.InstanceError: network.codes: duplicate station code 'A'
    """

    codes: tuple[str, ...]
    km: np.ndarray
    minutes: np.ndarray
    names: tuple[str, ...] = ()

    def __post_init__(self):
        codes = tuple(str(c) for c in self.codes)
        if not codes:
            raise InstanceError("network.codes: expected at least one station")
        seen = set()
        for c in codes:
            if not c or c.strip() != c:
                raise InstanceError(f"network.codes: invalid station code {c!r}")
            if c in seen:
                raise InstanceError(f"network.codes: duplicate station code {c!r}")
            seen.add(c)
        k = len(codes)
        km = _frozen_array(self.km, np.int64, "network.km", (k, k))
        mins = _frozen_array(self.minutes, np.int64, "network.minutes", (k, k))
        for name, arr in (("km", km), ("minutes", mins)):
            if np.any(np.diag(arr) != 0):
                raise InstanceError(f"network.{name}: expected 0 on the diagonal")
            off = ~np.eye(k, dtype=bool)
            top = MAX_KM if name == "km" else MAX_PERIOD
            if np.any(arr[off] <= 0) or np.any(arr > top):
                a, b = np.argwhere(((arr <= 0) & off) | (arr > top))[0]
                raise InstanceError(
                    f"network.{name}[{codes[a]}][{codes[b]}]: expected a whole number in 1..{top}, got {arr[a, b]}"
                )
        names = tuple(str(n) for n in self.names) if self.names else codes
        if len(names) != k:
            raise InstanceError(f"network.names: expected {k} names, got {len(names)}")
        object.__setattr__(self, "codes", codes)
        object.__setattr__(self, "names", names)
        object.__setattr__(self, "km", km)
        object.__setattr__(self, "minutes", mins)
        object.__setattr__(self, "_index", {c: i for i, c in enumerate(codes)})

    @property
    def n_stations(self) -> int:
        return len(self.codes)

    def index(self, code: str) -> int:
        """Index of station ``code``; raises InstanceError naming the valid codes."""
        try:
            return self._index[code]
        except KeyError:
            raise InstanceError(
                f"unknown station {code!r}; expected one of {', '.join(self.codes)}"
            ) from None

    def __contains__(self, code: str) -> bool:
        return code in self._index

    def subset(self, codes: Sequence[str]) -> "Network":
        """The network restricted to ``codes``, in that order."""
        idx = [self.index(c) for c in codes]
        return Network(
            tuple(codes),
            self.km[np.ix_(idx, idx)],
            self.minutes[np.ix_(idx, idx)],
            tuple(self.names[i] for i in idx),
        )

    def __eq__(self, other):
        return (
            isinstance(other, Network)
            and self.codes == other.codes
            and self.names == other.names
            and np.array_equal(self.km, other.km)
            and np.array_equal(self.minutes, other.minutes)
        )

    def __hash__(self):
        return hash((self.codes, self.km.tobytes(), self.minutes.tobytes()))


@dataclass(frozen=True)
class Trip:
    """One scheduled trip, as read from a file (station codes, not indices)."""

    id: str
    origin: str
    destination: str
    departure: int
    arrival: int
    km: int

    @property
    def minutes(self) -> int:
        return self.arrival - self.departure


@dataclass(frozen=True, eq=False)
class Timetable:
    """Trips over a planning period of ``days`` days on a network.

    Trips are stored as parallel arrays in the order given; ``trip i`` means
    index ``i`` into them. Construction checks every field of every trip and
    names the trip id (and the position) of the first bad one.

    Examples
    --------
    >>> net = Network(("A", "B"), [[0, 100], [100, 0]], [[0, 60], [60, 0]])
    >>> tt = Timetable.from_trips(net, [Trip("t1", "A", "B", 10, 70, 100)], days=1)
    >>> tt.n_trips, tt.period
    (1, 1440)
    >>> Timetable.from_trips(net, [Trip("t1", "A", "A", 10, 70, 100)], days=1)
    Traceback (most recent call last):
    ...
    rsbench.instances.errors.InstanceError: trip 't1' (#0): origin equals destination 'A'
    """

    network: Network
    ids: tuple[str, ...]
    origin: np.ndarray
    destination: np.ndarray
    departure: np.ndarray
    arrival: np.ndarray
    km: np.ndarray
    days: int

    def __post_init__(self):
        if not _is_int(self.days) or not 1 <= self.days <= MAX_DAYS:
            raise InstanceError(f"timetable.days: expected a whole number in 1..{MAX_DAYS}, got {self.days!r}")
        ids = tuple(str(i) for i in self.ids)
        n = len(ids)
        if n == 0:
            raise InstanceError("timetable.trips: expected at least one trip, got an empty timetable")
        arrays = {}
        for name in ("origin", "destination", "departure", "arrival", "km"):
            arrays[name] = _frozen_array(getattr(self, name), np.int64, f"timetable.{name}", (n,))
        seen: dict[str, int] = {}
        period = self.days * MINUTES_PER_DAY
        k = self.network.n_stations
        o, d = arrays["origin"], arrays["destination"]
        dep, arr, km = arrays["departure"], arrays["arrival"], arrays["km"]
        bad = (o < 0) | (o >= k) | (d < 0) | (d >= k) | (o == d) | (km <= 0) | (km > MAX_KM)
        bad |= (dep < 0) | (dep > period) | (arr <= dep) | (arr > period)
        if not bad.any():
            seen = dict(zip(ids, range(n)))
            if len(seen) == n and "" not in seen:
                ids_ok = True
            else:
                seen, ids_ok = {}, False
        else:
            ids_ok = False
        for i, tid in enumerate(() if ids_ok else ids):  # the first bad trip, named as it comes
            where = f"trip {tid!r} (#{i})"
            if not tid:
                raise InstanceError(f"trip #{i}: empty trip id")
            if tid in seen:
                raise InstanceError(f"{where}: duplicate trip id (first at #{seen[tid]})")
            seen[tid] = i
            if not (0 <= o[i] < k) or not (0 <= d[i] < k):
                raise InstanceError(f"{where}: station index out of range 0..{k - 1}")
            if o[i] == d[i]:
                raise InstanceError(f"{where}: origin equals destination {self.network.codes[o[i]]!r}")
            if not 0 < km[i] <= MAX_KM:
                raise InstanceError(f"{where}: km: expected a whole number in 1..{MAX_KM}, got {km[i]}")
            if dep[i] < 0 or dep[i] > period:
                raise InstanceError(f"{where}: departure {dep[i]} outside the period 0..{period}")
            if arr[i] <= dep[i]:
                raise InstanceError(f"{where}: arrival {arr[i]} is not after departure {dep[i]}")
            if arr[i] > period:
                raise InstanceError(f"{where}: arrival {arr[i]} outside the period 0..{period}")
        object.__setattr__(self, "ids", ids)
        for name, a in arrays.items():
            object.__setattr__(self, name, a)
        object.__setattr__(self, "_id_index", seen)

    # construction -----------------------------------------------------------
    @classmethod
    def from_trips(cls, network: Network, trips: Iterable[Trip], days: int) -> "Timetable":
        trips = list(trips)
        values = {fld: [getattr(t, fld) for t in trips] for fld in ("departure", "arrival", "km")}
        if not all(set(map(type, v)) <= {int} for v in values.values()):  # else name the first bad one
            for i, t in enumerate(trips):
                for fld in ("departure", "arrival", "km"):
                    v = getattr(t, fld)
                    if not _is_int(v):
                        raise InstanceError(f"trip {t.id!r} (#{i}): {fld}: expected a whole number, got {v!r}")
        index = network._index
        origin = [index.get(t.origin) for t in trips]
        dest = [index.get(t.destination) for t in trips]
        if None in origin or None in dest:
            origin, dest = [], []
        for i, t in enumerate(trips if not origin else ()):
            for fld, out in (("origin", origin), ("destination", dest)):
                code = getattr(t, fld)
                if code not in network:
                    raise InstanceError(
                        f"trip {t.id!r} (#{i}): {fld}: unknown station {code!r}; expected one of {', '.join(network.codes)}"
                    )
                out.append(network.index(code))
        return cls(
            network,
            tuple(t.id for t in trips),
            np.array(origin, dtype=np.int64),
            np.array(dest, dtype=np.int64),
            np.array(values["departure"], dtype=np.int64),
            np.array(values["arrival"], dtype=np.int64),
            np.array(values["km"], dtype=np.int64),
            days,
        )

    # access -----------------------------------------------------------------
    @property
    def n_trips(self) -> int:
        return len(self.ids)

    @property
    def period(self) -> int:
        """Length of the planning period in minutes, ``days * 1440``."""
        return self.days * MINUTES_PER_DAY

    def trip(self, i: int) -> Trip:
        c = self.network.codes
        return Trip(
            self.ids[i],
            c[self.origin[i]],
            c[self.destination[i]],
            int(self.departure[i]),
            int(self.arrival[i]),
            int(self.km[i]),
        )

    @property
    def trips(self) -> list[Trip]:
        return [self.trip(i) for i in range(self.n_trips)]

    def index_of(self, trip_id: str) -> int:
        try:
            return self._id_index[trip_id]
        except KeyError:
            raise InstanceError(f"unknown trip id {trip_id!r}") from None

    def subset(self, indices: Sequence[int]) -> "Timetable":
        """The timetable of the trips at ``indices`` (same network, same days)."""
        idx = np.asarray(indices, dtype=np.int64)
        return Timetable(
            self.network,
            tuple(self.ids[i] for i in idx),
            self.origin[idx],
            self.destination[idx],
            self.departure[idx],
            self.arrival[idx],
            self.km[idx],
            self.days,
        )

    def __eq__(self, other):
        return (
            isinstance(other, Timetable)
            and self.network == other.network
            and self.ids == other.ids
            and self.days == other.days
            and all(
                np.array_equal(getattr(self, f), getattr(other, f))
                for f in ("origin", "destination", "departure", "arrival", "km")
            )
        )

    def __hash__(self):
        return hash((self.ids, self.days, self.departure.tobytes()))


#: the maintenance rules (README "Problem semantics")
MAINTENANCE_RULES = ("once", "interval")
#: the paper's maintenance station
DEFAULT_MAINTENANCE_STATION = "HAM"


@dataclass(frozen=True)
class Params:
    """Planning parameters; defaults are the paper's.

    Attributes
    ----------
    maintenance_station : str
        The first (for one station: the only) maintenance station, paper:
        Hamburg. Always ``maintenance_stations[0]``.
    maintenance_minutes : int
        Minimum length of a maintenance stop (paper: 120).
    l_max_km : int
        Distance limit in km (full + empty; paper: 4000): of the whole cycle
        under the rule ``"once"``, between consecutive maintenance stops
        under ``"interval"``.
    min_turnaround : int
        Minimum minutes between an arrival and the next scheduled departure
        of the same train (paper: 0).
    threshold : int
        Mode-switch threshold T: the outer loop enumerates with empty trips
        once fewer than T trips are unserviced (paper: 40).
    maintenance_rule : {"once", "interval"}
        ``"once"`` (the paper's): exactly one maintenance stop per cycle
        and ``full + empty km <= l_max_km``. ``"interval"``: one or more
        maintenance stops and at most ``l_max_km`` km between consecutive
        ones, counted cyclically (README "Problem semantics").
    maintenance_stations : tuple of str
        Stations where maintenance may happen; default
        ``(maintenance_station,)``.

    Notes
    -----
    ``maintenance_station`` and ``maintenance_stations`` describe one
    thing: give either, or both with ``maintenance_station ==
    maintenance_stations[0]``. :meth:`replace` keeps them consistent (a new
    ``maintenance_station`` alone replaces the list by that one station; a
    new list alone sets ``maintenance_station`` to its first entry).

    Examples
    --------
    >>> Params().maintenance_stations
    ('HAM',)
    >>> p = Params(maintenance_stations=["HAM", "MUC"], maintenance_rule="interval")
    >>> p.maintenance_station, p.maintenance_stations
    ('HAM', ('HAM', 'MUC'))
    >>> p.replace(maintenance_station="KOE").maintenance_stations
    ('KOE',)
    >>> Params(maintenance_rule="weekly")
    Traceback (most recent call last):
    ...
    rsbench.instances.errors.InstanceError: params.maintenance_rule: expected one of 'once', 'interval', got 'weekly'
    """

    maintenance_station: str | None = None
    maintenance_minutes: int = 120
    l_max_km: int = 4000
    min_turnaround: int = 0
    threshold: int = 40
    maintenance_rule: str = "once"
    maintenance_stations: tuple[str, ...] | None = None

    def __post_init__(self):
        station, stations = self.maintenance_station, self.maintenance_stations
        if station is not None and (not isinstance(station, str) or not station):
            raise InstanceError(f"params.maintenance_station: expected a station code, got {station!r}")
        if stations is not None:
            if isinstance(stations, str) or not isinstance(stations, (tuple, list)):
                raise InstanceError(
                    f"params.maintenance_stations: expected a list of station codes, got {stations!r}"
                )
            stations = tuple(stations)
            if not stations:
                raise InstanceError("params.maintenance_stations: expected at least one station code, got none")
            for c in stations:
                if not isinstance(c, str) or not c:
                    raise InstanceError(f"params.maintenance_stations: expected station codes, got {c!r}")
            dup = [c for i, c in enumerate(stations) if c in stations[:i]]
            if dup:
                raise InstanceError(f"params.maintenance_stations: duplicate station {dup[0]!r}")
            if station is not None and station != stations[0]:
                raise InstanceError(
                    f"params.maintenance_station: {station!r} differs from the first of maintenance_stations "
                    f"({', '.join(stations)}); expected {stations[0]!r} or only one of the two fields"
                )
            station = stations[0]
        else:
            station = DEFAULT_MAINTENANCE_STATION if station is None else station
            stations = (station,)
        object.__setattr__(self, "maintenance_station", station)
        object.__setattr__(self, "maintenance_stations", stations)
        for name, lo, hi in (("maintenance_minutes", 0, MAX_PERIOD), ("l_max_km", 1, MAX_L_MAX_KM),
                             ("min_turnaround", 0, MAX_PERIOD), ("threshold", 0, MAX_THRESHOLD)):
            v = getattr(self, name)
            if not _is_int(v) or not lo <= v <= hi:
                raise InstanceError(f"params.{name}: expected a whole number in {lo}..{hi}, got {v!r}")
        if self.maintenance_rule not in MAINTENANCE_RULES:
            raise InstanceError(
                f"params.maintenance_rule: expected one of {', '.join(map(repr, MAINTENANCE_RULES))}, "
                f"got {self.maintenance_rule!r}"
            )

    def replace(self, **changes) -> "Params":
        """A copy with ``changes``; see the class Notes for the two station fields."""
        if "maintenance_station" in changes and "maintenance_stations" not in changes:
            changes["maintenance_stations"] = None
        elif "maintenance_stations" in changes and "maintenance_station" not in changes:
            changes["maintenance_station"] = None
        return dataclasses.replace(self, **changes)


@dataclass(frozen=True)
class Instance:
    """A named timetable with its planning parameters.

    ``meta`` carries provenance (generator preset, seed, source file) and is
    kept in files but plays no part in the problem.
    """

    name: str
    timetable: Timetable
    params: Params = field(default_factory=Params)
    meta: dict = field(default_factory=dict, compare=False)

    def __post_init__(self):
        net = self.timetable.network
        field_name = "maintenance_stations" if len(self.params.maintenance_stations) > 1 else "maintenance_station"
        for code in self.params.maintenance_stations:
            if code not in net:
                raise InstanceError(
                    f"params.{field_name}: unknown station {code!r}; expected one of {', '.join(net.codes)}"
                )

    @property
    def network(self) -> Network:
        return self.timetable.network

    @property
    def maintenance_index(self) -> int:
        """Index of ``params.maintenance_station`` (the first maintenance station)."""
        return self.network.index(self.params.maintenance_station)

    @property
    def maintenance_indices(self) -> tuple[int, ...]:
        """Indices of every maintenance station, in ``params.maintenance_stations`` order."""
        return tuple(self.network.index(c) for c in self.params.maintenance_stations)

    def replace(self, **changes) -> "Instance":
        return dataclasses.replace(self, **changes)
