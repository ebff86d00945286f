"""Slow, obvious reference for the GTFS leg extraction (``rsbench.instances.gtfs``).

Plain ``csv`` module and Python loops, no pandas: read the calendar, decide
which trips run on each date, walk each running trip's stop_times in
stop_sequence order, keep the timed hub calls and pair consecutive ones. The
stop-to-hub mapping is an input (the fast module's own mapping is tested
separately).
"""

from __future__ import annotations

import csv
import datetime as dt
from collections import Counter
from pathlib import Path

__all__ = ["reference_legs", "reference_stabling"]

_DAYS = ("monday", "tuesday", "wednesday", "thursday", "friday", "saturday", "sunday")


def _rows(path: Path) -> list[dict]:
    if not path.exists():
        return []
    with path.open(encoding="utf-8-sig", newline="") as fh:
        return [{k.strip(): (v or "").strip() for k, v in r.items()} for r in csv.DictReader(fh)]


def _secs(t: str) -> int | None:
    if not t:
        return None
    h, m, s = t.split(":")
    return int(h) * 3600 + int(m) * 60 + int(s)


def _date(s: str) -> dt.date:
    return dt.date(int(s[:4]), int(s[4:6]), int(s[6:]))


def _feed(feed: Path):
    """``(trips rows, {trip_id: its stop_times rows}, runs(service_id, date) -> bool)``."""
    cal = _rows(feed / "calendar.txt")
    cdt = _rows(feed / "calendar_dates.txt")
    trips = _rows(feed / "trips.txt")
    by_trip: dict[str, list[dict]] = {}
    for r in _rows(feed / "stop_times.txt"):
        if r["trip_id"]:
            by_trip.setdefault(r["trip_id"], []).append(r)

    cal_by: dict[str, list[dict]] = {}
    for c in cal:
        cal_by.setdefault(c["service_id"], []).append(c)
    cdt_by: dict[str, list[dict]] = {}
    for c in cdt:
        cdt_by.setdefault(c["service_id"], []).append(c)

    def runs(service: str, d: dt.date) -> bool:
        on = False
        for c in cal_by.get(service, ()):
            if _date(c["start_date"]) <= d <= _date(c["end_date"]):
                on = on or c[_DAYS[d.weekday()]] == "1"
        for c in cdt_by.get(service, ()):
            if _date(c["date"]) == d:
                on = c["exception_type"] == "1"
        return on

    return trips, by_trip, runs


def reference_stabling(feed, stop_hub: dict[str, str], dates: list[dt.date], late=21 * 3600, early=7 * 3600):
    """``{date: {hub: (late_ends, early_starts)}}``: running trips whose last call is at the hub at or
    after ``late`` seconds, and whose first call is there at or before ``early`` (hubs without any absent)."""
    trips, by_trip, runs = _feed(Path(feed))
    out = {}
    for d in dates:
        counts: dict[str, list[int]] = {}
        for t in trips:
            calls = by_trip.get(t["trip_id"], [])
            if not runs(t["service_id"], d) or not calls:
                continue
            calls = sorted(calls, key=lambda r: int(r["stop_sequence"]))
            first, last = calls[0], calls[-1]
            t_last = _secs(last["arrival_time"])
            if t_last is None:
                t_last = _secs(last["departure_time"])
            t_first = _secs(first["departure_time"])
            if t_first is None:
                t_first = _secs(first["arrival_time"])
            if last["stop_id"] in stop_hub and t_last is not None and t_last >= late:
                counts.setdefault(stop_hub[last["stop_id"]], [0, 0])[0] += 1
            if first["stop_id"] in stop_hub and t_first is not None and t_first <= early:
                counts.setdefault(stop_hub[first["stop_id"]], [0, 0])[1] += 1
        out[d.isoformat()] = {h: tuple(v) for h, v in counts.items()}
    return out


def reference_legs(feed, stop_hub: dict[str, str], dates: list[dt.date], include_previous_day=True):
    """Legs ``(departure, arrival, origin, destination)`` kept, and drop counts.

    Returns ``(sorted list of kept legs, Counter of drop reasons, {date: legs of that
    service date before the period filter})``.
    """
    feed = Path(feed)
    trips, by_trip, runs = _feed(feed)

    period = 1440 * len(dates)
    read = ([dates[0] - dt.timedelta(days=1)] if include_previous_day else []) + list(dates)
    kept, drops, per_date = [], Counter(), {}
    for d in read:
        off = (d - dates[0]).days
        n_date = 0
        for t in trips:
            if not runs(t["service_id"], d):
                continue
            calls = sorted(by_trip.get(t["trip_id"], []), key=lambda r: int(r["stop_sequence"]))
            hub_calls = []
            for c in calls:
                if c["stop_id"] not in stop_hub:
                    continue
                a_s, d_s = _secs(c["arrival_time"]), _secs(c["departure_time"])
                if a_s is None and d_s is None:
                    if off >= 0:
                        drops["missing_time"] += 1
                    continue
                arr = a_s if a_s is not None else d_s
                dep = d_s if d_s is not None else a_s
                hub_calls.append((stop_hub[c["stop_id"]], arr, dep))
            for (a, _, dep_s), (b, arr_s, _) in zip(hub_calls, hub_calls[1:]):
                if a == b:
                    if off >= 0:
                        drops["same_hub"] += 1
                    continue
                if off >= 0:
                    n_date += 1
                dep = 1440 * off + dep_s // 60
                arr = 1440 * off + -(-arr_s // 60)
                if arr <= dep:
                    drops["non_positive_duration"] += 1
                elif dep < 0 < arr:
                    drops["starts_before"] += 1
                elif arr <= 0:
                    pass
                elif dep >= period:
                    drops["after_end"] += 1
                elif arr > period:
                    drops["crosses_end"] += 1
                else:
                    kept.append((dep, arr, a, b))
        if off >= 0:
            per_date[d.isoformat()] = n_date
    return sorted(kept), drops, per_date
