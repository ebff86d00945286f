"""Instance files: JSON (the full instance) and CSV (trips only).

JSON instance format, version 1::

    {
      "format": "rsbench-instance",
      "version": 1,
      "name": "paper-190",
      "days": 2,
      "params": {"maintenance_station": "HAM", "maintenance_minutes": 120,
                 "l_max_km": 4000, "min_turnaround": 0, "threshold": 40,
                 "maintenance_rule": "interval",              # optional
                 "maintenance_stations": ["HAM", "FRA"]},     # optional
      "network": {"stations": [{"code": "KOE", "name": "Koeln Hbf"}, ...],
                  "km": [[0, 592, ...], ...],
                  "minutes": [[0, 277, ...], ...]},
      "trips": [{"id": "t0001", "origin": "KOE", "destination": "FRA",
                 "departure": 312, "arrival": 384, "km": 178}, ...],
      "meta": {"generator": {...}}
    }

``network`` may instead be ``{"builtin": ["KOE", "MUC", ...]}``, the built-in
hub matrix restricted to those codes. ``params`` fields are optional (paper
defaults); ``maintenance_rule`` (``"once"`` or ``"interval"``) and
``maintenance_stations`` (a list whose first entry is
``maintenance_station``; give either or both) are written only when they
differ from the defaults, so a file without them means rule ``"once"`` at
the one ``maintenance_station`` and files of such instances are unchanged;
the format version stays 1. ``meta`` is free-form provenance.

CSV trips format: a header ``id,origin,destination,departure,arrival,km``
and one trip per line, times in whole minutes from the start of day 1.

Every error names the file and the line (CSV, malformed JSON) or the field
(JSON) and says what was expected. Writing goes through a temporary file and
a rename, so a failed write never leaves a half-written file.
"""

from __future__ import annotations

import csv
import io
import json
import os
import re
from pathlib import Path
from typing import Any

from .errors import InstanceError
from .files import atomic_write_text, load_json, read_text
from .model import MAX_DAYS, Instance, Network, Params, Timetable, Trip
from .networks import hub_network

__all__ = [
    "load_instance_file",
    "FORMAT",
    "VERSION",
    "instance_to_json",
    "instance_from_json",
    "load_instance",
    "save_instance",
    "read_trips_csv",
    "write_trips_csv",
    "atomic_write_text",
]

FORMAT = "rsbench-instance"
VERSION = 1
TRIP_FIELDS = ("id", "origin", "destination", "departure", "arrival", "km")
#: the fields every file has (written always, in this order)
BASE_PARAM_FIELDS = ("maintenance_station", "maintenance_minutes", "l_max_km", "min_turnaround", "threshold")
#: every ``params`` field a file may have; the last two are optional and
#: written only when they differ from the defaults (rule ``"once"``, the one
#: station ``maintenance_station``), so files of "once" instances stay as
#: they were
PARAM_FIELDS = BASE_PARAM_FIELDS + ("maintenance_rule", "maintenance_stations")


# JSON ----------------------------------------------------------------------
def instance_to_json(inst: Instance) -> dict:
    tt = inst.timetable
    net = tt.network
    return {
        "format": FORMAT,
        "version": VERSION,
        "name": inst.name,
        "days": tt.days,
        "params": _params_to_json(inst.params),
        "network": {
            "stations": [{"code": c, "name": n} for c, n in zip(net.codes, net.names)],
            "km": net.km.tolist(),
            "minutes": net.minutes.tolist(),
        },
        "trips": [
            {
                "id": t.id,
                "origin": t.origin,
                "destination": t.destination,
                "departure": t.departure,
                "arrival": t.arrival,
                "km": t.km,
            }
            for t in tt.trips
        ],
        "meta": inst.meta,
    }


def _params_to_json(params: Params) -> dict:
    out = {f: getattr(params, f) for f in BASE_PARAM_FIELDS}
    if params.maintenance_rule != "once":
        out["maintenance_rule"] = params.maintenance_rule
    if len(params.maintenance_stations) > 1:
        out["maintenance_stations"] = list(params.maintenance_stations)
    return out


def _require(obj: dict, key: str, where: str) -> Any:
    if key not in obj:
        raise InstanceError(f"{where}: missing field {key!r}")
    return obj[key]


def _whole(v, where: str, lo: int | None = None, hi: int | None = None) -> int:
    if isinstance(v, bool) or not isinstance(v, int):
        raise InstanceError(f"{where}: expected a whole number, got {v!r}")
    if hi is not None and not lo <= v <= hi:
        raise InstanceError(f"{where}: expected a whole number in {lo}..{hi}, got {v}")
    if lo is not None and v < lo:
        raise InstanceError(f"{where}: expected a whole number >= {lo}, got {v}")
    return v


def _network_from_json(obj, where: str) -> Network:
    if not isinstance(obj, dict):
        raise InstanceError(f"{where}: expected an object")
    if "builtin" in obj:
        codes = obj["builtin"]
        if not isinstance(codes, list) or not all(isinstance(c, str) for c in codes):
            raise InstanceError(f"{where}.builtin: expected a list of station codes")
        try:
            return hub_network(tuple(codes))
        except InstanceError as exc:
            raise InstanceError(f"{where}.builtin: {exc}") from None
    stations = _require(obj, "stations", where)
    if not isinstance(stations, list):
        raise InstanceError(f"{where}.stations: expected a list")
    codes, names = [], []
    for i, s in enumerate(stations):
        if isinstance(s, str):
            codes.append(s)
            names.append(s)
        elif isinstance(s, dict) and isinstance(s.get("code"), str):
            codes.append(s["code"])
            names.append(str(s.get("name", s["code"])))
        else:
            raise InstanceError(f"{where}.stations[{i}]: expected a code or {{\"code\": ..., \"name\": ...}}")
    k = len(codes)
    mats = {}
    for key in ("km", "minutes"):
        m = _require(obj, key, where)
        if not isinstance(m, list) or len(m) != k:
            raise InstanceError(f"{where}.{key}: expected a {k} x {k} matrix")
        for a, row in enumerate(m):
            if not isinstance(row, list) or len(row) != k:
                raise InstanceError(f"{where}.{key}[{a}]: expected a row of {k} whole numbers")
            for b, v in enumerate(row):
                _whole(v, f"{where}.{key}[{a}][{b}]", 0)
        mats[key] = m
    try:
        return Network(tuple(codes), mats["km"], mats["minutes"], tuple(names))
    except InstanceError as exc:
        raise InstanceError(f"{where}: {exc}") from None


def _trip_from_json(t, where: str) -> Trip:
    if type(t) is dict:  # the common case in one pass; anything else is named below
        tid, o, d = t.get("id"), t.get("origin"), t.get("destination")
        dep, arr, km = t.get("departure"), t.get("arrival"), t.get("km")
        if (type(tid) is str and tid and tid == tid.strip() and type(o) is str and type(d) is str
                and type(dep) is int and type(arr) is int and type(km) is int and min(dep, arr, km) >= 0):
            return Trip(tid, o, d, dep, arr, km)
    if not isinstance(t, dict):
        raise InstanceError(f"{where}: expected an object")
    tid = _require(t, "id", where)
    if not isinstance(tid, (str, int)) or isinstance(tid, bool) or str(tid) == "":
        raise InstanceError(f"{where}.id: expected a non-empty string")
    tid = str(tid)
    if tid != tid.strip():  # a CSV round trip trims cells: " t005" would become "t005"
        raise InstanceError(f"{where}.id: expected no leading or trailing whitespace, got {tid!r}")
    where = f"{where} (id {tid!r})"
    vals = {}
    for key in ("origin", "destination"):
        v = _require(t, key, where)
        if not isinstance(v, str):
            raise InstanceError(f"{where}.{key}: expected a station code, got {v!r}")
        vals[key] = v
    for key in ("departure", "arrival", "km"):
        vals[key] = _whole(_require(t, key, where), f"{where}.{key}", 0)
    return Trip(tid, vals["origin"], vals["destination"], vals["departure"], vals["arrival"], vals["km"])


def _timetable(net: Network, trips: list[Trip], days: int, where: str, locate) -> Timetable:
    """Build the timetable; re-raise errors with the location of the bad trip."""
    try:
        return Timetable.from_trips(net, trips, days)
    except InstanceError as exc:
        msg = str(exc)
        found = re.match(r"trip .*? \(#(\d+)\)", msg)
        if found and int(found.group(1)) < len(trips):
            raise InstanceError(f"{locate(int(found.group(1)))}: {msg}") from None
        for i, t in enumerate(trips):
            if f"trip {t.id!r}" in msg:
                raise InstanceError(f"{locate(i)}: {msg}") from None
        raise InstanceError(f"{where}: {msg}") from None


def instance_from_json(obj, source: str = "<json>") -> Instance:
    """Parse an instance object; errors are prefixed with ``source``."""
    if not isinstance(obj, dict):
        raise InstanceError(f"{source}: expected a JSON object at the top level")
    fmt = obj.get("format")
    if fmt != FORMAT:
        raise InstanceError(f"{source}: format: expected {FORMAT!r}, got {fmt!r}")
    ver = obj.get("version")
    if type(ver) is not int or ver != VERSION:  # 1.0 and true equal 1 in Python
        raise InstanceError(f"{source}: version: expected {VERSION}, got {ver!r}")
    name = obj.get("name", Path(source).stem)
    if not isinstance(name, str):
        raise InstanceError(f"{source}: name: expected a string")
    days = _whole(_require(obj, "days", source), f"{source}: days", 1, MAX_DAYS)
    pobj = obj.get("params", {})
    if not isinstance(pobj, dict):
        raise InstanceError(f"{source}: params: expected an object")
    unknown = set(pobj) - set(PARAM_FIELDS)
    if unknown:
        raise InstanceError(
            f"{source}: params: unknown field {sorted(unknown)[0]!r}; valid: {', '.join(PARAM_FIELDS)}"
        )
    for key, value in pobj.items():
        if value is None:
            raise InstanceError(f"{source}: params.{key}: expected a value, got null (leave the field out for its default)")
    try:
        params = Params(**pobj)
    except (InstanceError, TypeError) as exc:
        raise InstanceError(f"{source}: {exc}") from None
    net = _network_from_json(_require(obj, "network", source), f"{source}: network")
    tlist = _require(obj, "trips", source)
    if not isinstance(tlist, list):
        raise InstanceError(f"{source}: trips: expected a list")
    if not tlist:
        raise InstanceError(f"{source}: trips: expected at least one trip, got an empty timetable")
    trips = [_trip_from_json(t, f"{source}: trips[{i}]") for i, t in enumerate(tlist)]
    tt = _timetable(net, trips, days, source, lambda i: f"{source}: trips[{i}]")
    meta = obj.get("meta", {})
    if not isinstance(meta, dict):
        raise InstanceError(f"{source}: meta: expected an object")
    try:
        return Instance(name, tt, params, meta)
    except InstanceError as exc:
        raise InstanceError(f"{source}: {exc}") from None


def load_instance(path: str | os.PathLike) -> Instance:
    """Read a JSON instance file."""
    path = Path(path)
    # at most 16 digits, as in a CSV cell, so every number fits the int64 arrays; meta is free-form
    obj = load_json(path, error=InstanceError, max_digits=16, skip=("meta",))
    return instance_from_json(obj, str(path))


def save_instance(inst: Instance, path: str | os.PathLike) -> None:
    """Write a JSON instance file atomically."""
    obj = instance_to_json(inst)
    # one trip per line keeps files diffable and small
    head = {k: v for k, v in obj.items() if k != "trips"}
    text = json.dumps(head, indent=1)[:-2]
    trips = ",\n  ".join(json.dumps(t) for t in obj["trips"])
    text += f',\n "trips": [\n  {trips}\n ]\n}}\n'
    atomic_write_text(path, text)


# CSV -------------------------------------------------------------------------
#: a whole number in a CSV cell: ASCII digits only (no sign, ``_`` or other scripts' digits), at most 16
_CSV_WHOLE = re.compile(r"[0-9]{1,16}")


def _csv_whole(text: str, where: str) -> int:
    if not _CSV_WHOLE.fullmatch(text):
        if re.fullmatch(r"-[0-9]+", text):
            raise InstanceError(f"{where}: expected a whole number >= 0, got {text}")
        raise InstanceError(f"{where}: expected a whole number, got {text!r} (ASCII digits 0-9, at most 16)")
    return int(text)


def read_trips_csv(path: str | os.PathLike, network: Network, days: int) -> Timetable:
    """Read trips from CSV (see module docstring); errors name file and line."""
    path = Path(path)
    text = read_text(path, error=InstanceError, bom=True)  # Excel writes a byte-order mark
    reader = csv.reader(io.StringIO(text))
    try:
        header = next(reader)
    except StopIteration:
        raise InstanceError(f"{path}:1: empty file; expected the header {','.join(TRIP_FIELDS)}") from None
    header = [h.strip() for h in header]
    missing = [f for f in TRIP_FIELDS if f not in header]
    if missing:
        raise InstanceError(f"{path}:1: header lacks column {missing[0]!r}; expected {','.join(TRIP_FIELDS)}")
    col = {f: header.index(f) for f in TRIP_FIELDS}
    trips: list[Trip] = []
    lines: list[int] = []
    for row in reader:
        line = reader.line_num
        if not row or all(not c.strip() for c in row):
            continue
        if len(row) != len(header):
            raise InstanceError(f"{path}:{line}: expected {len(header)} fields, got {len(row)}")
        vals = {f: row[col[f]].strip() for f in TRIP_FIELDS}
        for f in ("departure", "arrival", "km"):
            vals[f] = _csv_whole(vals[f], f"{path}:{line}: {f}")
        for f in ("origin", "destination"):
            if vals[f] not in network:
                raise InstanceError(
                    f"{path}:{line}: {f}: unknown station {vals[f]!r}; expected one of {', '.join(network.codes)}"
                )
        trips.append(Trip(vals["id"], vals["origin"], vals["destination"], vals["departure"], vals["arrival"], vals["km"]))
        lines.append(line)
    if not trips:
        raise InstanceError(f"{path}: no trips; expected at least one line after the header")
    return _timetable(network, trips, days, str(path), lambda i: f"{path}:{lines[i]}")


def write_trips_csv(tt: Timetable, path: str | os.PathLike) -> None:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(TRIP_FIELDS)
    for t in tt.trips:
        w.writerow([t.id, t.origin, t.destination, t.departure, t.arrival, t.km])
    atomic_write_text(path, buf.getvalue())


def load_instance_file(path: str | os.PathLike, stations=None, days: int | None = None, *,
                       check: bool = True) -> Instance:
    """An instance from a JSON instance file or a trips CSV, checked for unserviceable trips.

    A ``.csv`` file is a trips CSV (:func:`read_trips_csv`) on the built-in
    hubs ``stations`` (codes, or one comma-separated string) over ``days``
    days, with the paper's parameters (maintenance at ``HAM`` when it is one
    of the stations, else at the first); a JSON file carries its own network
    and days, so ``stations`` and ``days`` must not be given. With ``check``,
    an instance with a trip that no feasible cycle can service is refused,
    naming the trips (:func:`rsbench.instances.checks.unserviceable_trips`).

    Raises
    ------
    InstanceError
        Naming the file, line or field and what was expected.
    """
    from pathlib import Path

    from .checks import unserviceable_trips
    from .model import Params
    from .networks import hub_network

    path = Path(path)
    if path.suffix.lower() == ".csv":
        if not stations or days is None:
            raise InstanceError(f"{path}: a trips CSV needs the stations (--stations CODES) and the days (--days D)")
        if isinstance(days, bool) or not isinstance(days, int) or days < 1:
            raise InstanceError(f"days: expected a whole number >= 1, got {days!r}")
        if isinstance(stations, str):
            stations = stations.split(",")
        codes = tuple(c.strip().upper() for c in stations if c.strip())
        try:
            net = hub_network(codes)
        except (ValueError, KeyError) as exc:
            raise InstanceError(f"stations: {exc}") from None
        tt = read_trips_csv(path, net, days)
        params = Params(maintenance_station="HAM" if "HAM" in codes else codes[0])
        inst = Instance(path.stem, tt, params, {"source": str(path)})
    else:
        if stations or days is not None:
            raise InstanceError(f"{path}: stations and days are only for a trips CSV "
                                "(a JSON instance carries its network and days)")
        inst = load_instance(path)
    if check:
        bad = unserviceable_trips(inst)
        if bad:
            raise InstanceError(
                f"{path}: trips: {len(bad)} trip(s) that no feasible cycle can service: {', '.join(bad)}; "
                f"expected every trip to fit in some cycle (period, maintenance and l_max_km)"
            )
    return inst
