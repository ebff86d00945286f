"""GTFS feeds of our own for the importer's tests, written into a folder at test time (not real data).

``mini``: a hand-made 8-trip feed. Service dates 2019-05-14 (Tue) and 2019-05-15 (Wed); the expected legs are
listed in the test. T2/T6 run past 24:00:00, T3 crosses the end of a
2-day period, T4 has two consecutive calls at Berlin Hbf (platform stop
BERX mapped through parent_station), T5 runs on Saturdays only, T7's
stop_times lines are out of order and start at stop_sequence 3, T8 has a
hub call without times. The blank line in stop_times.txt is deliberate.

The others are ``mini`` broken in one place each (:data:`BROKEN`):
``bad_missing_file`` has no stop_times.txt; ``bad_missing_column`` no
departure_time column; ``bad_time`` the time ``27:7x:00`` (stop_times.txt
line 18, departure_time); ``bad_date`` the date ``2019-05-15`` in
calendar_dates.txt (line 3); ``bad_sequence`` the stop_sequence ``four``
(stop_times.txt line 22); ``no_calendar`` neither calendar.txt nor
calendar_dates.txt. The real feed is read from ``../shared/data`` only.
"""

from __future__ import annotations

import atexit
import shutil
import tempfile
from pathlib import Path

__all__ = ["MINI", "BROKEN", "write_feeds", "feeds_dir"]

#: file name -> text of the mini feed
MINI = {
    "calendar.txt": """\
service_id,monday,tuesday,wednesday,thursday,friday,saturday,sunday,start_date,end_date
wd,1,1,1,1,1,0,0,20190101,20191231
wd_no15,1,1,1,1,1,0,0,20190101,20191231
sat,0,0,0,0,0,1,0,20190101,20191231
""",
    "calendar_dates.txt": """\
service_id,date,exception_type
wd_no15,20190515,2
only15,20190515,1
""",
    "routes.txt": """\
route_id,route_short_name,route_long_name,route_type
r1,,ICE 1,2
r2,,ICE 2,2
r3,IC 3,,2
r4,,,2
""",
    "stop_times.txt": """\
trip_id,arrival_time,departure_time,stop_id,stop_sequence
T1,08:00:00,08:00:00,KHBF,0
T1,08:05:00,08:06:00,DEUTZ,1
T1,09:10:00,09:15:00,FHBF,2
T1,13:00:00,13:00:00,HHBF,3
T2,22:30:00,22:30:00,BERT,0
T2,24:20:00,24:20:00,HHBF,1
T3,22:00:00,22:00:00,MHBF,0
T3,25:30:00,25:35:00,FHBF,1
T3,26:40:00,26:40:00,KHBF,2
T4,06:00:00,06:00:00,BERX,0
T4,06:05:00,06:10:30,BERP,1
T4,07:45:10,07:45:10,HHBF,2

T5,10:00:00,10:00:00,KHBF,0
T5,11:10:00,11:10:00,FHBF,1
T6,23:00:00,23:00:00,HHBF,0
T6,26:55:00,27:00:00,KHBF,1
T6,28:30:00,28:30:00,FHBF,2
T7,10:00:00,10:00:00,HHBF,5
T7,07:00:00,07:00:00,KHBF,3
T7,08:30:00,08:32:00,HANN,4
T8,12:00:00,12:00:00,KHBF,0
T8,,,FHBF,1
T8,16:00:00,16:00:00,MHBF,2
""",
    "stops.txt": """\
stop_id,stop_name,stop_lat,stop_lon,parent_station
KHBF,Köln Hbf,50.943,6.958,
DEUTZ,Köln Messe/Deutz,50.940,6.975,
FHBF,Frankfurt (Main) Hbf,50.107,8.663,
FLUG,Frankfurt(M) Flughafen Fernbf,50.053,8.570,
BERP,Berlin Hbf,52.525,13.369,
BERT,Berlin Hbf (tief),52.525,13.369,BERP
BERX,Gleis 7,52.525,13.369,BERP
MHBF,München Hbf Gl.5-10,48.140,11.555,
HHBF,Hamburg Hauptbahnhof,53.552,10.006,
HANN,Hannover Hbf,52.376,9.741,
""",
    "trips.txt": """\
route_id,service_id,trip_id,trip_headsign
r1,wd,T1,Hamburg
r2,wd_no15,T2,Hamburg
r3,only15,T3,Koeln
r4,wd,T4,Hamburg
r1,sat,T5,Frankfurt
r2,wd,T6,Frankfurt
r1,wd,T7,Hamburg
r2,wd,T8,Muenchen
""",
}


def _replace_line(name: str, line: int, text: str):
    def edit(files: dict) -> None:
        lines = files[name].split("\n")
        lines[line - 1] = text
        files[name] = "\n".join(lines)
    return edit


def _drop(*names: str):
    def edit(files: dict) -> None:
        for n in names:
            del files[n]
    return edit


def _drop_departure_time(files: dict) -> None:
    rows = [ln.split(",") for ln in files["stop_times.txt"].split("\n")]
    files["stop_times.txt"] = "\n".join(",".join(r[:2] + r[3:]) if len(r) > 1 else r[0] for r in rows)


#: feed name -> how it breaks the mini feed
BROKEN = {
    "bad_missing_file": _drop("stop_times.txt"),
    "bad_missing_column": _drop_departure_time,
    "bad_time": _replace_line("stop_times.txt", 18, "T6,26:55:00,27:7x:00,KHBF,1"),
    "bad_date": _replace_line("calendar_dates.txt", 3, "only15,2019-05-15,1"),
    "bad_sequence": _replace_line("stop_times.txt", 22, "T7,08:30:00,08:32:00,HANN,four"),
    "no_calendar": _drop("calendar.txt", "calendar_dates.txt"),
}


def write_feeds(root: str | Path) -> Path:
    """Write ``mini`` and every feed of :data:`BROKEN` as folders under ``root``; returns ``root``."""
    root = Path(root)
    for name, edit in {"mini": None, **BROKEN}.items():
        files = dict(MINI)
        if edit is not None:
            edit(files)
        (root / name).mkdir(parents=True, exist_ok=True)
        for fname, text in files.items():
            (root / name / fname).write_text(text, encoding="utf-8")
    return root


_DIR: Path | None = None


def feeds_dir() -> Path:
    """The feeds, written once per process into a temporary folder (removed at exit)."""
    global _DIR
    if _DIR is None:
        _DIR = write_feeds(tempfile.mkdtemp(prefix="rsbench-gtfs-"))
        atexit.register(shutil.rmtree, _DIR, True)
    return _DIR
