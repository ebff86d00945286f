"""MPS and LP files of the packing / partitioning models, read back by HiGHS and SCIP (not their writer)."""

from __future__ import annotations

import numpy as np
import pytest

from rsbench.formulations import export
from rsbench.formulations.export import lp_text, mps_text, write_model
from rsbench.formulations.setpartition import ilp_arrays
from rsbench.solvers.ilp import solve_pool
from tests.oracles.mwis_brute import brute_packing, brute_partitioning, random_pool

FORMATS = ["mps", "fixed-mps", "lp"]


def _read_highs(path, fixed=False):
    """HiGHS's reader: (lp, objective value after solving)."""
    from rsbench.solvers._highs import new_highs

    h = new_highs()
    if fixed:
        h.setOptionValue("mps_parser_type_free", False)  # HiGHS's strict fixed-column parser
    assert h.readModel(str(path)).name == "kOk"
    h.run()
    assert h.getModelStatus().name == "kOptimal"
    return h.getLp(), h.getInfo().objective_function_value


def _read_scip(path):
    ps = pytest.importorskip("pyscipopt")
    m = ps.Model()
    m.hideOutput()
    m.readProblem(str(path))
    m.optimize()
    assert m.getStatus() == "optimal"
    return m.getObjVal()


def _file_optimum(pool, kind, fmt):
    """What the file's optimum must be: the ILP objective, negated for packing in MPS (which minimises)."""
    r = solve_pool(pool, kind)
    sign = -1 if kind == "packing" and fmt != "lp" else 1
    return sign * r.raw["ilp_objective"]


@pytest.fixture(scope="module")
def pools():
    """Seeded random pools with an exact cover (empty legs in half of the cycles), with their brute-force optima."""
    out = []
    for s in range(4):
        pool = random_pool(8, 12 + s, seed=s, cover_all=True)
        out.append((pool, brute_packing(pool)[0], brute_partitioning(pool)))
    return out


@pytest.mark.parametrize("fmt", FORMATS)
@pytest.mark.parametrize("kind", ["packing", "partitioning"])
def test_highs_and_scip_read_the_same_optimum(tmp_path, pools, kind, fmt):
    for s, (pool, best_packing, best_partitioning) in enumerate(pools):
        if kind == "partitioning" and best_partitioning is None:
            continue
        path = tmp_path / f"m{s}.{'lp' if fmt == 'lp' else 'mps'}"
        info = write_model(path, pool, kind, fmt)
        want = _file_optimum(pool, kind, fmt)
        if kind == "packing":  # the ILP optimum itself is checked against brute force
            assert abs(want) == best_packing
        else:
            (km, trains), _ = best_partitioning
            assert want == (pool.n_trips + 1) * km + trains
        _, by_highs = _read_highs(path, fixed=fmt == "fixed-mps")
        assert by_highs == pytest.approx(want, abs=1e-6)
        assert _read_scip(path) == pytest.approx(want, abs=1e-6)
        assert info.n_cols == len(pool) and info.nnz == len(pool.trip_idx)


@pytest.mark.parametrize("fmt", FORMATS)
def test_the_file_is_the_model_column_by_column(tmp_path, fmt):
    """HiGHS's reading of the file equals ilp_arrays: costs, bounds, integrality, rows, names."""
    pool = random_pool(8, 14, seed=5, cover_all=True)
    for kind in ("packing", "partitioning"):
        path = tmp_path / f"{kind}.{'lp' if fmt == 'lp' else 'mps'}"
        write_model(path, pool, kind, fmt)
        lp, _ = _read_highs(path)
        a = ilp_arrays(pool, kind)
        sign = -1 if kind == "packing" and fmt != "lp" else 1
        names = list(lp.col_names_)
        order = [names.index(f"c{j}") for j in range(a.n_cols)]  # LP readers may number columns by appearance
        assert np.array_equal(np.asarray(lp.col_cost_)[order], sign * a.cost)
        assert np.all(np.asarray(lp.col_lower_) == 0) and np.all(np.asarray(lp.col_upper_) == 1)
        assert all(v.name == "kInteger" for v in lp.integrality_)
        rows = list(lp.row_names_)
        dense = lp.a_matrix_
        m = np.zeros((lp.num_row_, lp.num_col_))
        for c in range(lp.num_col_):
            for p in range(dense.start_[c], dense.start_[c + 1]):
                m[dense.index_[p], c] = dense.value_[p]
        want = pool.incidence().toarray().T
        for t in range(pool.n_trips):
            assert np.array_equal(m[rows.index(f"t{t}")][order], want[t])
        lo, hi = np.asarray(lp.row_lower_), np.asarray(lp.row_upper_)
        assert np.all(hi == 1) and (np.all(lo == 1) if kind == "partitioning" else np.all(np.isinf(lo)))


def test_fixed_mps_fields_are_at_their_columns():
    pool = random_pool(8, 14, seed=1, cover_all=True)
    text = mps_text(pool, "packing", fixed=True)
    section = None
    for line in text.splitlines():
        if not line.startswith(" "):
            section = line.split()[0]
            continue
        if section == "COLUMNS" and "MARKER" not in line:
            assert line[0:4].strip() == "" and line[4:12].strip().startswith("c")  # field 2: columns 5-12
            assert line[14:22].strip() in {"obj"} | {f"t{t}" for t in range(8)}  # field 3: 15-22
            assert line[24:36].strip().lstrip("-").isdigit()  # field 4: 25-36
            if len(line) > 36:
                assert line[36:39] == "   " and line[39:47].strip().startswith("t") and line[49:61].strip() == "1"
        if section == "BOUNDS":
            assert line[1:3] == "UP" and line[4:12].strip() == "BND" and line[24:36].strip() == "1"


def test_mps_minimises_and_says_so_for_packing():
    pool = random_pool(6, 8, seed=0, cover_all=True)
    text = mps_text(pool, "packing")
    assert "OBJSENSE" not in text and "minimisation of -weight" in text
    assert lp_text(pool, "packing").splitlines()[1] == "Maximize"
    assert lp_text(pool, "partitioning").splitlines()[1] == "Minimize"


def test_lp_lines_are_short(tmp_path):
    pool = random_pool(4, 200, seed=3, max_len=2)  # every trip in about 100 cycles
    text = lp_text(pool, "packing")
    assert max(len(line) for line in text.splitlines()) <= 255
    path = tmp_path / "long.lp"
    path.write_text(text)
    best = solve_pool(pool, "packing").objective
    assert _read_scip(path) == pytest.approx(best) and _read_highs(path)[1] == pytest.approx(best)


def test_bad_exports_are_refused_and_leave_the_old_file(tmp_path, monkeypatch):
    path = tmp_path / "m.mps"
    path.write_text("old")
    pool = random_pool(6, 8, seed=0, cover_all=True)
    with pytest.raises(ValueError, match="pool: no cycle to write"):
        write_model(path, pool.select([]), "packing")
    partial = pool.select([j for j in range(len(pool)) if 0 not in pool.trips_of(j)])
    with pytest.raises(ValueError, match=r"partitioning: trip 't\w+' is in no cycle of the pool"):
        write_model(path, partial, "partitioning")
    with pytest.raises(ValueError, match="format: expected one of mps, fixed-mps, lp"):
        write_model(path, pool, "packing", "cplex")
    monkeypatch.setattr(export, "FIXED_MPS_MAX_COLUMNS", 3)
    with pytest.raises(ValueError, match="fixed-mps: 8 columns need names longer than 8 characters"):
        write_model(path, pool, "packing", "fixed-mps")
    assert path.read_text() == "old"
    # packing leaves out the rows of trips in no cycle; the optimum is unchanged
    write_model(path, partial, "packing", "mps")
    assert " L  t0" not in path.read_text() and _read_highs(path)[1] == -solve_pool(partial).objective


def test_real_pools_round_trip(tmp_path):
    """Generated instances: mode-1 packing and mode-2 partitioning, every format, both readers."""
    from rsbench.formulations.enumerate import enumerate_cycles
    from rsbench.instances.generator import generate_sized

    for n, k, mode, kind in ((24, 3, 1, "packing"), (20, 5, 2, "partitioning")):  # 1,398 mode-2 cycles
        inst = generate_sized(n, k, seed=0, days=1 if mode == 1 else 2)
        pool = enumerate_cycles(inst.timetable, inst.params, mode=mode)
        r = solve_pool(pool, kind)
        assert r.status.value == "optimal"
        for fmt in FORMATS:
            path = tmp_path / f"{kind}.{'lp' if fmt == 'lp' else 'mps'}"
            write_model(path, pool, kind, fmt)
            want = _file_optimum(pool, kind, fmt)
            assert _read_highs(path, fixed=fmt == "fixed-mps")[1] == pytest.approx(want)
            assert _read_scip(path) == pytest.approx(want)
