"""Import a hub-to-hub timetable from a GTFS feed.

A GTFS feed lists, for every trip, its calls (``stop_times.txt``) in
``stop_sequence`` order. For a set of hub stations ``H`` (codes of the
built-in matrix, :func:`rsbench.instances.networks.hub_network`) and
consecutive service dates ``d_1 .. d_N``, the imported timetable is built as
follows.

1. **Hubs.** Every stop is mapped to at most one hub (see
   :func:`map_stops`): an explicit ``stop_map`` first, then the stop's
   ``parent_station`` (the child inherits the parent's hub), then the built-in
   EVA numbers :data:`HUB_EVA`, then the name rule: the stop name with its
   platform suffix removed (``"Berlin Hbf (tief)"``, ``"München Hbf Gl.5-10"``)
   equals the hub name after transliteration (``ö -> oe``, ``ß -> ss``),
   case folding and removal of everything that is not a letter or digit
   (``"Frankfurt (Main) Hbf" == "Frankfurt(Main)Hbf"``). Stations of the
   same city that are not the main station (``"Köln Messe/Deutz"``,
   ``"Frankfurt(M) Flughafen Fernbf"``) are *not* hubs.
2. **Service days.** Trip ``t`` runs on date ``d`` when its ``service_id`` is
   active on ``d`` by ``calendar.txt`` (weekday flags inside
   ``start_date .. end_date``) with the exceptions of ``calendar_dates.txt``
   (type 1 adds the date, type 2 removes it). At least one of the two files
   must exist.
3. **Legs.** For a trip running on ``d``, its calls are filtered to hub calls
   ``c_0, c_1, ..``; each consecutive pair ``(c_j, c_{j+1})`` at two
   different hubs ``a != b`` is one leg ``a -> b`` departing at the departure
   time of ``c_j`` and arriving at the arrival time of ``c_{j+1}``. Pairs at
   the same hub are dropped (counted as ``same_hub``).
4. **Times.** A GTFS time ``H:MM:SS`` counts from noon minus 12 h of the
   service date and may exceed ``24:00:00``. With ``d = d_1 + k`` days, the
   minute of the imported timetable is ``1440 k + s / 60`` for ``s`` seconds,
   rounded *down* for departures and *up* for arrivals (so rounding never
   creates a connection the feed does not have).
5. **Period.** The period is ``[0, 1440 N]``. Legs departing inside it but
   arriving after its end (``crosses_end``), departing at or after its end
   (``after_end``), or, for trips of the day before ``d_1`` (included by
   default, as their after-midnight legs run inside the period), departing
   before minute 0 and arriving after it (``starts_before``) are dropped and
   counted; legs of the previous day lying wholly before minute 0 are not part
   of the period and are not counted.
6. **km** of a leg ``a -> b`` is ``km[a, b]`` of the built-in matrix.
7. **Overnight stabling** (report only, to choose maintenance stations from
   the data): per service date and hub, the running trips whose last call
   (highest ``stop_sequence``) is at the hub at or after 21:00
   (``late_ends``) and those whose first call is there at or before 07:00
   (``early_starts``); where both are large, trains stand overnight.

Every malformed input raises :class:`~rsbench.instances.errors.InstanceError`
naming the file, the line (header = line 1; blank lines count; a quoted field
spanning several lines would shift later line numbers) and the column.
"""

from __future__ import annotations

import datetime as dt
import math
import re
import unicodedata
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterable, Mapping, Sequence

import numpy as np

from ._lazy import lazy_module
from .errors import InstanceError
from .model import MINUTES_PER_DAY, Instance, Params, Timetable
from .networks import HUB_NAMES, HUBS_13, hub_network

pd = lazy_module("pandas", extra="gtfs")

__all__ = [
    "HUB_EVA",
    "DROP_REASONS",
    "STABLING_LATE",
    "STABLING_EARLY",
    "ImportReport",
    "import_gtfs",
    "import_gtfs_entry",
    "ENTRY_KEYS",
    "map_stops",
    "normalize_station_name",
    "parse_dates",
    "parse_gtfs_times",
]

#: EVA numbers (the DB stop ids used as GTFS ``stop_id`` by DB feeds) of the
#: main station of each built-in hub, including platform-group stops that DB
#: lists separately ("Berlin Hbf (tief)", "München Hbf Gl.5-10").
HUB_EVA: dict[str, tuple[str, ...]] = {
    "KOE": ("8000207",),
    "MUC": ("8000261", "8098261", "8098262", "8098263"),
    "BER": ("8011160", "8098160"),
    "FRA": ("8000105", "8098105"),
    "HAM": ("8002549", "8098549"),
    "STG": ("8000096",),
    "HAN": ("8000152",),
    "LPZ": ("8010205",),
    "DRS": ("8010085",),
    "NUE": ("8000284",),
    "DUS": ("8000085",),
    "MAN": ("8000244",),
    "BRE": ("8000050",),
}

#: Reasons a leg (or a call) is dropped, as keys of ``ImportReport.dropped``.
DROP_REASONS = {
    "same_hub": "consecutive hub calls at the same hub",
    "missing_time": "hub call without departure and arrival time",
    "non_positive_duration": "leg arrives at or before its departure",
    "crosses_end": "departs inside the period, arrives after its end",
    "after_end": "departs at or after the end of the period",
    "starts_before": "previous-day trip, departs before minute 0 and arrives after it",
}

#: overnight stabling: a train that ends its day at a hub at or after LATE and one that
#: starts its day there at or before EARLY (seconds of the service day)
STABLING_LATE = 21 * 3600
STABLING_EARLY = 7 * 3600

_TRANSLIT = str.maketrans({"ä": "ae", "ö": "oe", "ü": "ue", "ß": "ss", "Ä": "ae", "Ö": "oe", "Ü": "ue"})
# platform or level suffixes of a station name: "(tief)", "(S)", "Gl.5-10", "Gleis 1-4"
_SUFFIX = re.compile(
    r"(\s*\((tief|oben|unten|s|u|s-bahn|fernbahn|fern|gl\.?[^)]*|gleis[^)]*)\)"
    r"|\s+(gl|gleis|bstg|bahnsteig)\.?\s*[0-9a-z][0-9a-z\-/, ]*)\s*$",
    re.IGNORECASE,
)
_TIME = re.compile(r"^\s*(\d{1,3}):([0-5]\d):([0-5]\d)\s*$")
_GTFS_DATE = re.compile(r"^\d{8}$")


# names and stops -----------------------------------------------------------
def normalize_station_name(name: str) -> str:
    """Key for comparing station names: platform suffix removed, transliterated.

    The platform or level suffix (``" (tief)"``, ``" Gl.5-10"``) is removed,
    German umlauts and ``ß`` are transliterated, accents stripped,
    ``Hauptbahnhof`` shortened to ``hbf``, and everything but lowercase
    letters and digits dropped.

    Examples
    --------
    >>> normalize_station_name("Berlin Hbf (tief)")
    'berlinhbf'
    >>> normalize_station_name("München Hbf Gl.5-10") == normalize_station_name("Muenchen Hbf")
    True
    >>> normalize_station_name("Frankfurt (Main) Hauptbahnhof")
    'frankfurtmainhbf'
    >>> normalize_station_name("Köln Messe/Deutz Gl.11-12")
    'koelnmessedeutz'
    """
    s = str(name).strip()
    while True:
        t = _SUFFIX.sub("", s)
        if t == s:
            break
        s = t
    s = s.translate(_TRANSLIT)
    s = unicodedata.normalize("NFKD", s).encode("ascii", "ignore").decode("ascii").casefold()
    s = s.replace("hauptbahnhof", "hbf")
    return re.sub(r"[^0-9a-z]", "", s)


def map_stops(
    stops: pd.DataFrame,
    hubs: Sequence[str],
    stop_map: Mapping[str, str] | None = None,
    *,
    use_eva: bool = True,
    use_names: bool = True,
) -> dict[str, tuple[str, str]]:
    """Map GTFS stops to hubs.

    Parameters
    ----------
    stops : DataFrame
        ``stops.txt`` as strings, with ``stop_id``, ``stop_name`` and
        optionally ``parent_station``.
    hubs : sequence of str
        Hub codes to map to (others are ignored).
    stop_map : mapping, optional
        ``stop_id -> hub code`` overrides; a value not in ``hubs`` (for
        example ``""``) excludes the stop.
    use_eva, use_names : bool
        Whether the built-in EVA numbers and the name rule apply.

    Returns
    -------
    dict
        ``stop_id -> (hub code, rule)`` for every mapped stop, ``rule`` one of
        ``"stop_map"``, ``"parent_station"``, ``"eva"``, ``"name"``.

    Examples
    --------
    >>> stops = pd.DataFrame({"stop_id": ["1", "2", "3"],
    ...                       "stop_name": ["Berlin Hbf (tief)", "Köln Messe/Deutz", "Hamburg Hbf"]})
    >>> map_stops(stops, ["BER", "KOE"], use_eva=False)
    {'1': ('BER', 'name')}
    """
    hubs = tuple(hubs)
    stop_map = dict(stop_map or {})
    key_to_hub = {normalize_station_name(HUB_NAMES[h]): h for h in hubs}
    eva_to_hub = {e: h for h in hubs for e in HUB_EVA.get(h, ())} if use_eva else {}
    names = dict(zip(stops["stop_id"], stops["stop_name"]))
    parents = dict(zip(stops["stop_id"], stops["parent_station"])) if "parent_station" in stops else {}

    def own(sid: str):
        if sid in stop_map:
            code = stop_map[sid]
            return (code, "stop_map") if code in hubs else None
        if sid in eva_to_hub:
            return eva_to_hub[sid], "eva"
        if use_names and sid in names:
            h = key_to_hub.get(normalize_station_name(names[sid]))
            if h is not None:
                return h, "name"
        return None

    out: dict[str, tuple[str, str]] = {}
    for sid in stops["stop_id"]:
        parent = parents.get(sid, "")
        if sid not in stop_map and parent:
            got = own(parent)
            if got is not None:
                out[sid] = (got[0], "parent_station")
                continue
        got = own(sid)
        if got is not None:
            out[sid] = got
    return out


# dates and times -------------------------------------------------------------
def parse_dates(dates: Iterable[str | dt.date] | str) -> tuple[dt.date, ...]:
    """Parse service dates (``YYYY-MM-DD`` or ``YYYYMMDD``); they must be consecutive.

    Any number of dates; an item ``FIRST..LAST`` stands for every date from
    ``FIRST`` to ``LAST``.

    Examples
    --------
    >>> parse_dates("2019-05-14,20190515")
    (datetime.date(2019, 5, 14), datetime.date(2019, 5, 15))
    >>> len(parse_dates("2019-05-14..2019-05-20"))
    7
    >>> parse_dates("2019-05-14,2019-05-16")
    Traceback (most recent call last):
    ...
    rsbench.instances.errors.InstanceError: dates: expected consecutive days in ascending order, got 2019-05-14 then 2019-05-16
    """
    if isinstance(dates, str):
        dates = [d for d in dates.split(",") if d.strip()]

    def one(s: str) -> dt.date:
        try:
            if re.fullmatch(r"\d{4}-\d{2}-\d{2}", s):
                return dt.date.fromisoformat(s)
            if _GTFS_DATE.fullmatch(s):
                return dt.datetime.strptime(s, "%Y%m%d").date()
        except ValueError:
            pass
        raise InstanceError(f"dates: expected YYYY-MM-DD or YYYYMMDD, got {s!r}")

    out: list[dt.date] = []
    for d in dates:
        if isinstance(d, dt.datetime):
            d = d.date()
        if isinstance(d, dt.date):
            out.append(d)
            continue
        s = str(d).strip()
        if ".." in s:
            first, _, last = s.partition("..")
            a, b = one(first.strip()), one(last.strip())
            if b < a:
                raise InstanceError(f"dates: range {s!r} ends before it starts")
            out.extend(a + dt.timedelta(days=k) for k in range((b - a).days + 1))
        else:
            out.append(one(s))
    if not out:
        raise InstanceError("dates: expected at least one date")
    for a, b in zip(out, out[1:]):
        if (b - a).days != 1:
            raise InstanceError(f"dates: expected consecutive days in ascending order, got {a} then {b}")
    return tuple(out)


def parse_gtfs_times(values: pd.Series, where: str, column: str) -> np.ndarray:
    """Seconds after the service day's start of GTFS times ``H:MM:SS``.

    Empty values give ``-1``. Hours may exceed 23 (GTFS trips past
    midnight). ``values`` must be indexed by data row (0 = line 2 of the file);
    a malformed value raises naming ``where`` (the file), the line and
    ``column``.

    Examples
    --------
    >>> parse_gtfs_times(pd.Series(["07:02:00", "25:10:30", ""]), "stop_times.txt", "arrival_time").tolist()
    [25320, 90630, -1]
    >>> parse_gtfs_times(pd.Series(["25:7x:00"]), "stop_times.txt", "arrival_time")
    Traceback (most recent call last):
    ...
    rsbench.instances.errors.InstanceError: stop_times.txt:2: arrival_time: expected a time H:MM:SS, got '25:7x:00'
    """
    s = values.astype(str)
    empty = s.str.strip() == ""
    parts = s.str.extract(_TIME)
    bad = parts[0].isna() & ~empty
    if bad.any():
        i = bad.idxmax()
        raise InstanceError(f"{where}:{i + 2}: {column}: expected a time H:MM:SS, got {values[i]!r}")
    h = pd.to_numeric(parts[0]).fillna(0).to_numpy(np.int64)
    m = pd.to_numeric(parts[1]).fillna(0).to_numpy(np.int64)
    sec = pd.to_numeric(parts[2]).fillna(0).to_numpy(np.int64)
    out = h * 3600 + m * 60 + sec
    out[empty.to_numpy()] = -1
    return out


# feed files -------------------------------------------------------------------
def _read_table(feed: Path, name: str, required: Sequence[str], optional: Sequence[str] = (), *, must_exist=True):
    path = feed / name
    if not path.is_file():
        if must_exist:
            raise InstanceError(f"{path}: missing file; a GTFS feed needs {name}")
        return None
    try:
        df = pd.read_csv(
            path,
            dtype=str,
            keep_default_na=False,
            encoding="utf-8-sig",
            skip_blank_lines=False,
        )
    except pd.errors.EmptyDataError:
        raise InstanceError(f"{path}:1: empty file; expected a header with {', '.join(required)}") from None
    except (pd.errors.ParserError, UnicodeDecodeError) as exc:
        raise InstanceError(f"{path}: malformed CSV: {str(exc).strip()}") from None
    df.columns = [str(c).strip() for c in df.columns]
    missing = [c for c in required if c not in df.columns]
    if missing:
        raise InstanceError(
            f"{path}:1: missing column {missing[0]!r}; {name} needs {', '.join(required)}"
        )
    keep = [c for c in list(required) + list(optional) if c in df.columns]
    df = df[keep]
    blank = (df.apply(lambda col: col.str.strip()) == "").all(axis=1)
    df = df[~blank.to_numpy()]
    for c in keep:
        df[c] = df[c].str.strip()
    return df


def _gtfs_dates(df: pd.DataFrame, path: Path, column: str) -> pd.Series:
    s = df[column]
    ok = s.str.fullmatch(r"\d{8}")
    parsed = pd.to_datetime(s.where(ok), format="%Y%m%d", errors="coerce")
    bad = parsed.isna()
    if bad.any():
        i = bad.idxmax()
        raise InstanceError(f"{path}:{i + 2}: {column}: expected a date YYYYMMDD, got {s[i]!r}")
    return parsed.dt.date


def _flags(df: pd.DataFrame, path: Path, column: str, allowed: Sequence[str]) -> pd.Series:
    bad = ~df[column].isin(allowed)
    if bad.any():
        i = bad.idxmax()
        raise InstanceError(
            f"{path}:{i + 2}: {column}: expected one of {', '.join(allowed)}, got {df[column][i]!r}"
        )
    return df[column].astype(int)


_WEEKDAYS = ("monday", "tuesday", "wednesday", "thursday", "friday", "saturday", "sunday")


def _active_services(feed: Path, dates: Sequence[dt.date]) -> tuple[dict[dt.date, set[str]], list[str]]:
    """``date -> service ids active on it`` and the calendar files read."""
    cal = _read_table(feed, "calendar.txt", ("service_id", *_WEEKDAYS, "start_date", "end_date"), must_exist=False)
    cdt = _read_table(feed, "calendar_dates.txt", ("service_id", "date", "exception_type"), must_exist=False)
    if cal is None and cdt is None:
        raise InstanceError(f"{feed}: missing file; a GTFS feed needs calendar.txt or calendar_dates.txt")
    active = {d: set() for d in dates}
    files = []
    if cal is not None:
        files.append("calendar.txt")
        path = feed / "calendar.txt"
        start = _gtfs_dates(cal, path, "start_date")
        end = _gtfs_dates(cal, path, "end_date")
        flags = {w: _flags(cal, path, w, ("0", "1")) for w in _WEEKDAYS}
        for d in dates:
            on = (start <= d) & (end >= d) & (flags[_WEEKDAYS[d.weekday()]] == 1)
            active[d].update(cal["service_id"][on])
    if cdt is not None:
        files.append("calendar_dates.txt")
        path = feed / "calendar_dates.txt"
        day = _gtfs_dates(cdt, path, "date")
        kind = _flags(cdt, path, "exception_type", ("1", "2"))
        for d in dates:
            here = day == d
            active[d].update(cdt["service_id"][here & (kind == 1)])
            active[d].difference_update(cdt["service_id"][here & (kind == 2)])
    return active, files


# the report -----------------------------------------------------------------
@dataclass
class ImportReport:
    """What :func:`import_gtfs` read, kept and dropped.

    Attributes
    ----------
    feed : str
        The feed folder.
    hubs : tuple of str
    dates : tuple of str
        ISO dates; ``dates[0]`` is day 1.
    calendar_files : list of str
        The calendar files the service days came from.
    stops : dict
        ``stop_id -> {"name", "hub", "rule"}`` of every stop mapped to a hub.
    trips_by_date : dict
        ``date -> number of trips running`` (including the previous day
        when it is read).
    legs_by_date : dict
        ``date -> legs among the hubs`` of that service date, before the
        period filter (the count comparable with per-weekday statistics).
    pairs_by_date : dict
        ``date -> {"A-B": legs}`` per unordered hub pair (``A`` before ``B``
        in ``hubs`` order), before the period filter.
    dropped : dict
        ``reason -> count`` for the reasons of :data:`DROP_REASONS`.
    dropped_legs : list of dict
        The legs dropped at the period boundary (``id``, ``reason``,
        ``departure``, ``arrival`` in period minutes).
    n_legs : int
        Legs in the imported timetable.
    pairs : dict
        ``"A-B" -> legs`` in the imported timetable.
    previous_day : str or None
        The previous service date read for after-midnight legs, if any.
    previous_day_legs : int
        Legs of the previous service date kept because they run inside the period.
    stabling : dict
        ``date -> {hub: {"late_ends", "early_starts"}}`` (module docstring,
        rule 7), hubs by decreasing ``min(late_ends, early_starts)``.
    """

    feed: str
    hubs: tuple[str, ...]
    dates: tuple[str, ...]
    calendar_files: list[str] = field(default_factory=list)
    stops: dict = field(default_factory=dict)
    trips_by_date: dict = field(default_factory=dict)
    legs_by_date: dict = field(default_factory=dict)
    pairs_by_date: dict = field(default_factory=dict)
    dropped: dict = field(default_factory=lambda: {r: 0 for r in DROP_REASONS})
    dropped_legs: list = field(default_factory=list)
    n_legs: int = 0
    pairs: dict = field(default_factory=dict)
    previous_day: str | None = None
    previous_day_legs: int = 0
    stabling: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        """A JSON-ready copy."""
        return {
            "feed": self.feed,
            "hubs": list(self.hubs),
            "dates": list(self.dates),
            "calendar_files": list(self.calendar_files),
            "stops": dict(self.stops),
            "trips_by_date": dict(self.trips_by_date),
            "legs_by_date": dict(self.legs_by_date),
            "pairs_by_date": {d: dict(p) for d, p in self.pairs_by_date.items()},
            "dropped": dict(self.dropped),
            "dropped_legs": list(self.dropped_legs),
            "n_legs": self.n_legs,
            "pairs": dict(self.pairs),
            "previous_day": self.previous_day,
            "previous_day_legs": self.previous_day_legs,
            "stabling": {d: {h: dict(c) for h, c in v.items()} for d, v in self.stabling.items()},
        }

    def summary(self) -> str:
        """Human-readable lines for the command line."""
        lines = [
            f"feed {self.feed}: hubs {','.join(self.hubs)}, dates {','.join(self.dates)}"
            f" (service days from {', '.join(self.calendar_files)})",
            "stops mapped to hubs: "
            + "; ".join(f"{sid} {s['name']!r} -> {s['hub']} ({s['rule']})" for sid, s in self.stops.items()),
            "trips running: " + ", ".join(f"{d} {n}" for d, n in self.trips_by_date.items()),
            "legs per service date: " + ", ".join(f"{d} {n}" for d, n in self.legs_by_date.items()),
        ]
        if self.previous_day:
            lines.append(f"kept from the previous day {self.previous_day}: {self.previous_day_legs} legs inside the period")
        drops = [f"{r} {n} ({DROP_REASONS[r]})" for r, n in self.dropped.items() if n]
        lines.append("dropped: " + ("; ".join(drops) if drops else "none"))
        lines.append(
            f"imported {self.n_legs} legs: " + ", ".join(f"{p} {n}" for p, n in self.pairs.items())
        )
        for d, by_hub in self.stabling.items():
            lines.append(
                f"overnight stabling {d} (trains ending at a hub at or after 21:00 / starting there at or before "
                "07:00): " + ", ".join(f"{h} {c['late_ends']}/{c['early_starts']}" for h, c in by_hub.items())
            )
        return "\n".join(lines)


def _day_ends(calls: pd.DataFrame) -> pd.DataFrame:
    """Per trip its first and last call (by ``stop_sequence``): hub (or None) and time in seconds."""
    by_seq = calls.sort_values(["trip_id", "seq"], kind="stable")
    first = by_seq.groupby("trip_id", sort=False).head(1).set_index("trip_id")
    last = by_seq.groupby("trip_id", sort=False).tail(1).set_index("trip_id")
    return pd.DataFrame(
        {"first_hub": first["hub"], "first_dep": first["dep"], "last_hub": last["hub"], "last_arr": last["arr"]}
    )


def _stabling(ends: pd.DataFrame, running: set, hubs: Sequence[str]) -> dict:
    """``{hub: {"late_ends", "early_starts"}}`` of the trips ``running`` (module docstring, rule 7)."""
    here = ends[ends.index.isin(running)]
    late = Counter(here["last_hub"][(here["last_arr"] >= STABLING_LATE) & here["last_hub"].notna()])
    early = Counter(
        here["first_hub"][(here["first_dep"] >= 0) & (here["first_dep"] <= STABLING_EARLY) & here["first_hub"].notna()]
    )
    counts = {h: {"late_ends": int(late.get(h, 0)), "early_starts": int(early.get(h, 0))} for h in hubs}
    return dict(sorted(counts.items(), key=lambda kv: (-min(kv[1].values()), -sum(kv[1].values()), kv[0])))


# the import -------------------------------------------------------------------
def _hub_codes(hubs) -> tuple[str, ...]:
    if isinstance(hubs, str):
        hubs = [h for h in hubs.split(",") if h.strip()]
    codes = tuple(str(h).strip().upper() for h in hubs)
    for h in codes:
        if h not in HUBS_13:
            raise InstanceError(f"hubs: unknown hub {h!r}; expected codes of the built-in matrix: {', '.join(HUBS_13)}")
    if len(set(codes)) != len(codes):
        dup = next(h for h in codes if codes.count(h) > 1)
        raise InstanceError(f"hubs: duplicate hub {dup!r}")
    if len(codes) < 2:
        raise InstanceError(f"hubs: expected at least 2 hubs, got {len(codes)}")
    return codes


def _pair_key(a: str, b: str, order: dict[str, int]) -> str:
    return f"{a}-{b}" if order[a] <= order[b] else f"{b}-{a}"


def import_gtfs(
    feed_dir,
    hubs: Sequence[str] | str,
    dates: Sequence[str | dt.date] | str,
    params: Params | None = None,
    name: str | None = None,
    *,
    stop_map: Mapping[str, str] | None = None,
    use_eva: bool = True,
    use_names: bool = True,
    include_previous_day: bool = True,
) -> tuple[Instance, ImportReport]:
    """Build an Instance from the hub-to-hub legs of a GTFS feed.

    See the module docstring for the exact rules.

    Parameters
    ----------
    feed_dir : path
        Folder with ``stops.txt``, ``trips.txt``, ``stop_times.txt`` and
        ``calendar.txt`` and/or ``calendar_dates.txt``; ``routes.txt``
        (optional) names the trains in the trip ids.
    hubs : sequence of str or comma-separated str
        Codes of the built-in hub matrix, e.g. ``"KOE,MUC,BER,FRA,HAM"``.
    dates : sequence or comma-separated str
        Consecutive service dates; the first is day 1.
    params : Params, optional
        Planning parameters (default: the paper's).
    name : str, optional
        Instance name (default ``gtfs-<feed folder>-<first date>-<N>d``).
    stop_map : mapping, optional
        ``stop_id -> hub code`` overrides of the stop mapping.
    use_eva, use_names : bool
        Whether the built-in EVA numbers and the name rule map stops.
    include_previous_day : bool
        Also read the trips of the day before the first date and keep their
        legs that lie wholly inside the period (after-midnight legs).

    Returns
    -------
    (Instance, ImportReport)
        Trip ids are ``MMDD-<train>-<from>-<to>`` (``MMDD`` the service date,
        ``<train>`` the route's long or short name without spaces, else the
        GTFS trip id), with ``~<trip_id>.<stop_sequence>`` appended to ids
        that would otherwise repeat. Trips are sorted by departure, arrival,
        origin, destination, id.

    Raises
    ------
    InstanceError
        For a missing file or column, a malformed value (naming file, line
        and column), dates on which no trip runs, or no leg among the hubs.
    """
    feed = Path(feed_dir)
    if not feed.is_dir():
        raise InstanceError(f"{feed}: not a folder; expected a GTFS feed folder")
    hub_codes = _hub_codes(hubs)
    days = parse_dates(dates)
    params = params if params is not None else Params()
    order = {h: i for i, h in enumerate(hub_codes)}

    stops = _read_table(feed, "stops.txt", ("stop_id", "stop_name"), ("parent_station",))
    trips = _read_table(feed, "trips.txt", ("route_id", "service_id", "trip_id"))
    routes = _read_table(feed, "routes.txt", ("route_id",), ("route_long_name", "route_short_name"), must_exist=False)
    st_path = feed / "stop_times.txt"
    st = _read_table(
        feed, "stop_times.txt", ("trip_id", "arrival_time", "departure_time", "stop_id", "stop_sequence")
    )
    dup = trips["trip_id"].duplicated()
    if dup.any():
        i = dup.idxmax()
        raise InstanceError(f"{feed / 'trips.txt'}:{i + 2}: trip_id: duplicate trip id {trips['trip_id'][i]!r}")
    dup = stops["stop_id"].duplicated()
    if dup.any():
        i = dup.idxmax()
        raise InstanceError(f"{feed / 'stops.txt'}:{i + 2}: stop_id: duplicate stop id {stops['stop_id'][i]!r}")
    for col, known, where in (("trip_id", trips["trip_id"], "trips.txt"), ("stop_id", stops["stop_id"], "stops.txt")):
        unknown = ~st[col].isin(known)
        if unknown.any():
            i = unknown.idxmax()
            raise InstanceError(f"{st_path}:{i + 2}: {col}: {st[col][i]!r} is not in {where}")

    # service days (plus the previous day for after-midnight legs)
    prev = days[0] - dt.timedelta(days=1)
    read_days = ((prev,) if include_previous_day else ()) + days
    active, cal_files = _active_services(feed, read_days)
    running: dict[dt.date, set[str]] = {}
    for d in read_days:
        running[d] = set(trips["trip_id"][trips["service_id"].isin(active[d])])
    empty = [d for d in days if not running[d]]
    if empty:
        raise InstanceError(
            f"{feed}: no trips run on {', '.join(map(str, empty))} "
            f"(service days from {' and '.join(cal_files)}; check the dates and the feed's validity period)"
        )

    # hub calls, all of them parsed and checked
    mapping = map_stops(stops, hub_codes, stop_map, use_eva=use_eva, use_names=use_names)
    seq_ok = st["stop_sequence"].str.fullmatch(r"\d+")
    if not seq_ok.all():
        i = (~seq_ok).idxmax()
        raise InstanceError(
            f"{st_path}:{i + 2}: stop_sequence: expected a whole number >= 0, got {st['stop_sequence'][i]!r}"
        )
    arr_s = parse_gtfs_times(st["arrival_time"], str(st_path), "arrival_time")
    dep_s = parse_gtfs_times(st["departure_time"], str(st_path), "departure_time")
    key = st[["trip_id", "stop_sequence"]].assign(seq=st["stop_sequence"].astype(np.int64))
    dupk = key.duplicated(["trip_id", "seq"])
    if dupk.any():
        i = dupk.idxmax()
        raise InstanceError(
            f"{st_path}:{i + 2}: stop_sequence: trip {st['trip_id'][i]!r} has stop_sequence {st['stop_sequence'][i]} twice"
        )
    calls = pd.DataFrame(
        {
            "trip_id": st["trip_id"].to_numpy(),
            "seq": key["seq"].to_numpy(),
            "hub": st["stop_id"].map(lambda s: mapping[s][0] if s in mapping else None).to_numpy(),
            "arr": np.where(arr_s >= 0, arr_s, dep_s),
            "dep": np.where(dep_s >= 0, dep_s, arr_s),
        }
    )
    all_running = set().union(*running.values())
    ends = _day_ends(calls[calls["trip_id"].isin(all_running)])
    calls = calls[calls["hub"].notna() & calls["trip_id"].isin(all_running)]
    calls = calls.sort_values(["trip_id", "seq"], kind="stable").reset_index(drop=True)
    no_time = calls["arr"] < 0
    n_missing_time = Counter(calls["trip_id"][no_time])
    calls = calls[~no_time].reset_index(drop=True)

    # legs: consecutive hub calls of a trip
    nxt = calls.shift(-1)
    same_trip = (calls["trip_id"] == nxt["trip_id"]).to_numpy()
    same_hub = same_trip & (calls["hub"] == nxt["hub"]).to_numpy()
    is_leg = same_trip & ~same_hub
    legs = pd.DataFrame(
        {
            "trip_id": calls["trip_id"][is_leg].to_numpy(),
            "seq": calls["seq"][is_leg].to_numpy(),
            "o": calls["hub"][is_leg].to_numpy(),
            "d": nxt["hub"][is_leg].to_numpy(),
            "dep_s": calls["dep"][is_leg].to_numpy(np.int64),
            "arr_s": nxt["arr"][is_leg].to_numpy(np.int64),
        }
    )
    same_hub_by_trip = Counter(calls["trip_id"][same_hub])

    train = dict(zip(trips["trip_id"], trips["route_id"]))
    if routes is not None:
        rname = {}
        for r in routes.itertuples(index=False):
            label = getattr(r, "route_long_name", "") or getattr(r, "route_short_name", "")
            rname[r.route_id] = label
        train = {t: rname.get(r, "") for t, r in train.items()}
    else:
        train = {t: "" for t in train}

    report = ImportReport(str(feed), hub_codes, tuple(d.isoformat() for d in days), cal_files)
    report.stops = {
        sid: {"name": str(stops["stop_name"][stops["stop_id"] == sid].iloc[0]), "hub": h, "rule": rule}
        for sid, (h, rule) in sorted(mapping.items(), key=lambda kv: (order[kv[1][0]], kv[0]))
    }
    period = len(days) * MINUTES_PER_DAY
    rows = []
    for k, d in enumerate(read_days):
        offset = (d - days[0]).days
        here = legs[legs["trip_id"].isin(running[d])]
        report.trips_by_date[d.isoformat()] = len(running[d])
        is_prev = offset < 0
        for tid in running[d]:
            if not is_prev:
                report.dropped["missing_time"] += n_missing_time.get(tid, 0)
                report.dropped["same_hub"] += same_hub_by_trip.get(tid, 0)
        if not is_prev:
            report.stabling[d.isoformat()] = _stabling(ends, running[d], hub_codes)
            report.legs_by_date[d.isoformat()] = len(here)
            pc = Counter(_pair_key(o, dd, order) for o, dd in zip(here["o"], here["d"]))
            report.pairs_by_date[d.isoformat()] = dict(sorted(pc.items(), key=lambda kv: (-kv[1], kv[0])))
        for r in here.itertuples(index=False):
            dep = offset * MINUTES_PER_DAY + r.dep_s // 60
            arr = offset * MINUTES_PER_DAY + math.ceil(r.arr_s / 60)
            label = re.sub(r"\s+", "", train.get(r.trip_id, "")) or str(r.trip_id)
            base = f"{d:%m%d}-{label}-{r.o}-{r.d}"
            rows.append((base, r.trip_id, int(r.seq), r.o, r.d, int(dep), int(arr), is_prev))
        if is_prev:
            report.previous_day = d.isoformat()

    # unique ids
    counts = Counter(r[0] for r in rows)
    net = hub_network(hub_codes)
    kept = []
    for base, tid, seq, o, d_, dep, arr, is_prev in rows:
        tid_out = base if counts[base] == 1 else f"{base}~{tid}.{seq}"
        reason = None
        if arr <= dep:
            reason = "non_positive_duration"
        elif dep < 0:
            if arr <= 0:
                continue  # wholly before the period: not part of it
            reason = "starts_before"
        elif dep >= period:
            reason = "after_end"
        elif arr > period:
            reason = "crosses_end"
        if reason is not None:
            report.dropped[reason] += 1
            report.dropped_legs.append({"id": tid_out, "reason": reason, "departure": dep, "arrival": arr})
            continue
        if is_prev:
            report.previous_day_legs += 1
        kept.append((dep, arr, order[o], order[d_], tid_out, o, d_))
    if not include_previous_day:
        report.previous_day = None
    if not kept:
        raise InstanceError(
            f"{feed}: no legs among the hubs {','.join(hub_codes)} inside the period of {', '.join(report.dates)}"
        )
    kept.sort()
    ids = tuple(k[4] for k in kept)
    oi = np.array([k[2] for k in kept], dtype=np.int64)
    di = np.array([k[3] for k in kept], dtype=np.int64)
    tt = Timetable(
        net,
        ids,
        oi,
        di,
        np.array([k[0] for k in kept], dtype=np.int64),
        np.array([k[1] for k in kept], dtype=np.int64),
        net.km[oi, di],
        len(days),
    )
    report.n_legs = tt.n_trips
    pc = Counter(_pair_key(k[5], k[6], order) for k in kept)
    report.pairs = dict(sorted(pc.items(), key=lambda kv: (-kv[1], kv[0])))
    if name is None:
        name = f"gtfs-{feed.name}-{days[0]:%Y%m%d}-{len(days)}d"
    meta = {
        "source": "gtfs",
        "gtfs": {
            "feed": str(feed),
            "hubs": list(hub_codes),
            "dates": list(report.dates),
            "include_previous_day": include_previous_day,
            "stop_map": dict(stop_map or {}),
        },
        "import_report": {k: v for k, v in report.to_dict().items() if k not in ("feed", "hubs", "dates")},
    }
    inst = Instance(name, tt, params, meta)
    return inst, report


#: keys of a ``{gtfs = {...}}`` instance entry (see :func:`import_gtfs_entry`)
ENTRY_KEYS = (
    "feed", "hubs", "dates", "name", "include_previous_day", "stop_map",
    "maintenance_station", "maintenance_stations", "maintenance_rule", "l_max_km",
)


def import_gtfs_entry(entry: Mapping, base=".") -> tuple[Instance, ImportReport]:
    """Import from a config entry such as a sweep's ``{gtfs = {...}}`` table.

    Parameters
    ----------
    entry : mapping
        ``feed`` (a path, relative to ``base``) and ``dates`` are required;
        ``hubs`` (default the paper's 5), ``name``, ``include_previous_day``,
        ``stop_map`` and the parameters ``maintenance_station``,
        ``maintenance_stations``, ``maintenance_rule`` and ``l_max_km`` are
        optional. ``hubs``, ``dates`` and ``maintenance_stations`` may be
        lists or comma-separated strings.
    base : path
        Folder that a relative ``feed`` is resolved against (a config's folder).

    Raises
    ------
    InstanceError
        For an unknown or missing key (named as ``gtfs.<key>``), or whatever
        :func:`import_gtfs` raises.

    Examples
    --------
    >>> import_gtfs_entry({"feed": "x", "date": "2019-05-14"})
    Traceback (most recent call last):
    ...
    rsbench.instances.errors.InstanceError: gtfs.date: unknown key; valid: feed, hubs, dates, name, include_previous_day, stop_map, maintenance_station, maintenance_stations, maintenance_rule, l_max_km
    """
    if not isinstance(entry, Mapping):
        raise InstanceError(f"gtfs: expected a table of {', '.join(ENTRY_KEYS)}, got {entry!r}")
    for key in entry:
        if key not in ENTRY_KEYS:
            raise InstanceError(f"gtfs.{key}: unknown key; valid: {', '.join(ENTRY_KEYS)}")
    for key in ("feed", "dates"):
        if key not in entry:
            raise InstanceError(f"gtfs.{key}: missing key")
    feed = Path(base) / str(entry["feed"])
    prev = entry.get("include_previous_day", True)
    if not isinstance(prev, bool):
        raise InstanceError(f"gtfs.include_previous_day: expected true or false, got {prev!r}")
    stop_map = entry.get("stop_map", {})
    if not isinstance(stop_map, Mapping):
        raise InstanceError(f"gtfs.stop_map: expected a table stop_id = hub code, got {stop_map!r}")
    changes = {k: entry[k] for k in ("maintenance_station", "maintenance_stations", "maintenance_rule", "l_max_km")
               if k in entry}
    if isinstance(changes.get("maintenance_stations"), str):
        changes["maintenance_stations"] = [c.strip() for c in changes["maintenance_stations"].split(",") if c.strip()]
    try:
        params = Params(**changes) if changes else None
    except InstanceError as exc:
        raise InstanceError(f"gtfs.{str(exc).removeprefix('params.')}") from None
    return import_gtfs(
        feed,
        entry.get("hubs", ",".join(HUBS_13[:5])),
        entry["dates"],
        params=params,
        name=entry.get("name"),
        stop_map={str(k): str(v) for k, v in stop_map.items()},
        include_previous_day=prev,
    )
