"""The scale-ladder report: its table, the fitted exponent, the pending interval rows, bad rows refused."""

from __future__ import annotations

import pytest

from rsbench import scale_report as sr


def _records():
    recs = []
    for n in (400, 800, 1600):
        recs.append({"row": f"gen-{n}", "method": "colgen", "trips": n, "status": "optimal", "seconds": 0.001 * n**1.5,
                     "empty_km": n, "trains": n // 5, "valid": True, "bound": n, "gap": 0.0, "columns": 10 * n,
                     "lp_bound": n - 0.5, "peak_rss_mib": 100.0})
        recs.append({"row": f"gen-{n}", "method": "greedy", "trips": n, "status": "feasible", "seconds": 2.0,
                     "empty_km": 2 * n, "trains": n // 4})
    recs.append({"row": "db-5hub-7d-interval", "method": "colgen", "trips": 2237, "status": "limit", "seconds": 600.0,
                 "empty_km": 9000, "trains": 300, "valid": True, "bound": 8000, "gap": 0.1, "columns": 10,
                 "lp_bound": None, "peak_rss_mib": 100.0})
    return recs


def test_exponent_of_a_power_law():
    assert sr._exponent([r for r in _records() if r["method"] == "colgen" and r["status"] == "optimal"]) == \
        pytest.approx(1.5)


def test_markdown_has_every_row_the_pending_ones_and_the_command():
    md = sr._markdown(_records(), "make report-scale", "1.00 1.00 1.00")
    for n in (400, 800, 1600):
        assert f"| gen-{n} | {n:,} |" in md
    assert "| db-5hub-7d-interval | 2,237 |" in md and "9,000 / 300" in md and "10.00 %" in md
    assert all(p in md for p in sr.PENDING) and "make report-scale" in md and "exponent" in md
    assert "not run" in md and "`not run`: no pipeline record" in md  # dnc was not run in these records
    cg = [r for r in _records() if r["method"] == "colgen"]
    every = cg + [{"row": r["row"], "method": m, "status": "feasible", "empty_km": 1, "trains": 1, "seconds": 1}
                  for r in cg for m in ("greedy", "dnc")]
    assert "not run" not in sr._markdown(every, "make report-scale", "1.00 1.00 1.00")


def test_unknown_rows_are_refused(capsys, tmp_path):
    with pytest.raises(SystemExit):
        sr.main(["--out", str(tmp_path), "--rows", "gen-400,nope"])
    assert "nope" in capsys.readouterr().err


@pytest.mark.slow
def test_week_rows_are_the_readme_instances():
    """The 3-day row: DB 2019 between the 5 hubs from 2019-05-14, rule "interval" at HAM and MUC."""
    if not sr.FEED.is_dir():
        pytest.skip(f"no feed at {sr.FEED}")
    inst = sr._instance("db-5hub-3d-interval", sr.FEED)
    assert inst.timetable.days == 3
    assert inst.params.maintenance_rule == "interval"
    assert inst.params.maintenance_stations == ("HAM", "MUC")
    assert set(inst.network.codes) == {"KOE", "MUC", "BER", "FRA", "HAM"}


def test_fit_line_names_its_rows_and_flags_seconds_that_do_not_grow():
    recs = [r for r in _records() if r["method"] == "colgen" and r["row"].startswith("gen-")]
    md = sr._markdown(recs, "cmd", "1.00")
    assert "exponent" in md and "400 trips in 8.0 s" in md and "not monotone" not in md
    recs[0] = dict(recs[0], seconds=100.0)  # gen-400 slower than gen-800
    assert "not monotone" in sr._markdown(recs, "cmd", "1.00")


def _fake_child(startup: float, run: float) -> list[str]:
    import sys

    code = (f"import time; time.sleep({startup}); print({sr.READY!r}, flush=True); time.sleep({run}); "
            "print('{\"row\": \"gen-100\", \"status\": \"optimal\"}', flush=True)")
    return [sys.executable, "-c", code]


def test_a_rows_timeout_does_not_count_its_start(monkeypatch):
    monkeypatch.setattr(sr, "RUN_GRACE_S", 1.0)
    # 2 s of imports and compilation before the clock, 0.1 s of run: inside a 1 s run limit
    rec = sr._child("gen-100", None, "colgen", 0.0, cmd=_fake_child(2.0, 0.1))
    assert rec == {"row": "gen-100", "status": "optimal"}
    rec = sr._child("gen-100", None, "colgen", 0.0, cmd=_fake_child(0.1, 5.0))
    assert rec["status"] == "timeout" and rec["termination"] == "timeout in the run" and rec["seconds"] < 4.0
    monkeypatch.setattr(sr, "STARTUP_S", 0.5)
    rec = sr._child("gen-100", None, "colgen", 0.0, cmd=_fake_child(5.0, 0.1))
    assert rec["status"] == "timeout" and "before the run" in rec["termination"]
