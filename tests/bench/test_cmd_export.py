"""``rsbench export`` and ``rsbench import-solution`` end to end: outside solvers' answers become validated plans."""

from __future__ import annotations

import json

import pytest

from rsbench.cli import main
from rsbench.formulations.enumerate import enumerate_cycles
from rsbench.formulations.pool_file import load_pool
from rsbench.instances.generator import generate_sized
from rsbench.instances.io import save_instance
from rsbench.solvers.ilp import solve_pool
from tests.oracles.graph_files import mwis_weight, read_metis


@pytest.fixture(scope="module")
def inst_file(tmp_path_factory):
    """generate_sized(20, 5, seed=0): 1,398 mode-2 cycles (complete plans exist), 4 mode-1 cycles."""
    d = tmp_path_factory.mktemp("export")
    inst = generate_sized(20, 5, seed=0)
    path = d / "s20.json"
    save_instance(inst, path)
    return inst, path


def _highs_solve(model_path, solution_path):
    from rsbench.solvers._highs import new_highs

    h = new_highs()
    assert h.readModel(str(model_path)).name == "kOk"
    h.run()
    h.writeSolution(str(solution_path), 0)
    return h.getInfo().objective_function_value


def _scip_solve(model_path, solution_path):
    ps = pytest.importorskip("pyscipopt")
    m = ps.Model()
    m.hideOutput()
    m.readProblem(str(model_path))
    m.optimize()
    m.writeBestSol(str(solution_path))
    return m.getObjVal()


def _import(capsys, *args):
    code = main(["import-solution", *map(str, args), "--json"])
    return code, json.loads(capsys.readouterr().out.strip().splitlines()[-1])


def test_packing_mps_solved_by_highs_imports_to_the_optimal_plan(tmp_path, inst_file, capsys):
    inst, path = inst_file
    out = tmp_path / "p.mps"
    assert main(["export", str(path), "--model", "packing", "--out", str(out)]) == 0
    sidecar = tmp_path / "p.mps.pool.json"
    pf = load_pool(sidecar)
    pool = enumerate_cycles(inst.timetable, inst.params, mode=1)
    assert [pf.pool.key(j) for j in range(len(pf.pool))] == [pool.key(j) for j in range(len(pool))]
    best = solve_pool(pool, "packing").objective
    assert _highs_solve(out, tmp_path / "p.sol") == -best  # MPS minimises -weight
    code, rep = _import(capsys, sidecar, tmp_path / "p.sol", "--out", tmp_path / "plan.json")
    assert code == 0 and rep["valid"] and rep["weight"] == best
    assert json.loads((tmp_path / "plan.json").read_text())["format"] == "rsbench-plan"


@pytest.mark.parametrize("fmt", ["lp", "fixed-mps"])
def test_partitioning_solved_by_scip_imports_to_a_complete_optimal_plan(tmp_path, inst_file, capsys, fmt):
    inst, path = inst_file
    out = tmp_path / ("q.lp" if fmt == "lp" else "q.mps")  # SCIP picks its reader by the extension
    assert main(["export", str(path), "--mode", "2", "--model", "partitioning", "--format", fmt,
                 "--out", str(out)]) == 0
    pool = enumerate_cycles(inst.timetable, inst.params, mode=2)
    r = solve_pool(pool, "partitioning", "highs")
    n = inst.timetable.n_trips
    assert _scip_solve(out, tmp_path / "q.sol") == pytest.approx((n + 1) * r.objective + r.raw["trains"])
    code, rep = _import(capsys, str(out) + ".pool.json", tmp_path / "q.sol")
    assert code == 0 and rep["valid"] and rep["complete"]
    assert (rep["empty_km"], rep["trains"]) == (r.objective, r.raw["trains"])


def test_other_solution_formats(tmp_path, inst_file, capsys):
    """Gurobi-style NAME VALUE, CPLEX XML and a 0/1 vector give the same plan; bad values are named."""
    inst, path = inst_file
    out = tmp_path / "p.lp"
    assert main(["export", str(path), "--model", "packing", "--format", "lp", "--out", str(out)]) == 0
    sidecar = str(out) + ".pool.json"
    pool = load_pool(sidecar).pool
    sel = solve_pool(pool, "packing").raw["selected"].tolist()
    best = int(pool.weight[sel].sum())
    (tmp_path / "g.sol").write_text("# Solution for model p\n# Objective value = %d\n" % best
                                    + "".join(f"c{j} {1 if j in sel else 0}\n" for j in range(len(pool))))
    xml = "".join(f'  <variable name="c{j}" index="{j}" value="{1 if j in sel else 0}"/>\n' for j in range(len(pool)))
    (tmp_path / "c.sol").write_text(f'<?xml version="1.0"?>\n<CPLEXSolution version="1.2">\n <variables>\n{xml}'
                                    " </variables>\n</CPLEXSolution>\n")
    (tmp_path / "v.sol").write_text("".join(f"{1 if j in sel else 0}\n" for j in range(len(pool))))
    (tmp_path / "nz.sol").write_text("".join(f"c{j} 1\n" for j in sel))  # only the nonzeros
    for name in ("g.sol", "c.sol", "v.sol", "nz.sol"):
        code, rep = _import(capsys, sidecar, tmp_path / name)
        assert code == 0 and rep["weight"] == best and rep["cycles_chosen"] == len(sel), name
    (tmp_path / "half.sol").write_text("c0 0.5\n")
    assert main(["import-solution", sidecar, str(tmp_path / "half.sol")]) == 2
    assert "c0 = 0.5; expected 0 or 1" in capsys.readouterr().err
    (tmp_path / "unknown.sol").write_text("x7 1\n")
    assert main(["import-solution", sidecar, str(tmp_path / "unknown.sol")]) == 2
    assert "'x7' is not a name of the exported file" in capsys.readouterr().err
    (tmp_path / "junk.sol").write_text("c0 1\nc1\n")
    assert main(["import-solution", sidecar, str(tmp_path / "junk.sol")]) == 2
    assert "junk.sol:2: expected 'NAME VALUE'" in capsys.readouterr().err
    # two cycles sharing a trip: an invalid plan, exit 1
    j0 = 0
    j1 = next(j for j in range(1, len(pool)) if set(pool.trips_of(j)) & set(pool.trips_of(j0)))
    (tmp_path / "clash.sol").write_text(f"c{j0} 1\nc{j1} 1\n")
    code, rep = _import(capsys, sidecar, tmp_path / "clash.sol")
    assert code == 1 and not rep["valid"] and any("in 2 places" in v for v in rep["violations"])


def test_metis_subgraph_answer_imports_through_the_sidecar(tmp_path, inst_file, capsys):
    inst, path = inst_file
    out = tmp_path / "s.graph"
    assert main(["export", str(path), "--mode", "2", "--graph", "subgraph", "--k", "12", "--seed", "3",
                 "--out", str(out)]) == 0
    g = read_metis(out)
    pf = load_pool(str(out) + ".pool.json")
    assert pf.source["indices"] is not None and len(pf.pool) == g.number_of_nodes()
    best = mwis_weight(g)
    import networkx as nx

    comp = nx.complement(g)
    for v, w in g.nodes(data="weight"):
        comp.nodes[v]["weight"] = w
    clique, _ = nx.max_weight_clique(comp, weight="weight")
    (tmp_path / "kamis.txt").write_text("".join(f"{1 if q in clique else 0}\n" for q in range(1, len(pf.pool) + 1)))
    code, rep = _import(capsys, str(out) + ".pool.json", tmp_path / "kamis.txt")
    assert code == 0 and rep["valid"] and rep["weight"] == best


def test_qubo_lp_answer_selects_by_zero_bits(tmp_path, inst_file, capsys):
    pytest.importorskip("qiskit_optimization")
    inst, path = inst_file
    out = tmp_path / "q.lp"
    assert main(["export", str(path), "--mode", "2", "--qubo", "--format", "lp", "--k", "8", "--out", str(out)]) == 0
    sidecar = str(out) + ".pool.json"
    obj = _scip_solve(out, tmp_path / "q.sol")
    code, rep = _import(capsys, sidecar, tmp_path / "q.sol")
    assert code == 0 and rep["valid"] and rep["weight"] == pytest.approx(-obj)


def test_stored_pool_gives_the_same_files(tmp_path, inst_file):
    inst, path = inst_file
    stored = tmp_path / "s.pool.json"
    assert main(["export", str(path), "--pool", "--mode", "2", "--out", str(stored)]) == 0
    a, b = tmp_path / "a.mps", tmp_path / "b.mps"
    assert main(["export", str(path), "--mode", "2", "--model", "partitioning", "--out", str(a)]) == 0
    assert main(["export", str(stored), "--model", "partitioning", "--out", str(b)]) == 0
    assert a.read_text() == b.read_text()


def test_bad_flags_exit_2_naming_the_flag(tmp_path, inst_file, capsys):
    inst, path = inst_file
    out = str(tmp_path / "x")
    cases = [
        ([], "exactly one of --model, --graph, --qubo, --pool"),
        (["--model", "packing", "--qubo"], "got --model, --qubo"),
        (["--model", "packing", "--format", "metis"], "--format: 'metis' is not a format of --model"),
        (["--graph", "mwis", "--format", "mps"], "--format: 'mps' is not a format of --graph"),
        (["--pool", "--format", "lp"], "--format: --pool writes the pool file"),
        (["--model", "packing", "--k", "5"], "--k: only with --graph subgraph or --qubo"),
        (["--graph", "mwis", "--seed", "1"], "--seed: only with --graph subgraph or --qubo"),
        (["--qubo", "--k", "0"], "--k: expected a whole number >= 1"),
        (["--graph", "subgraph", "--max-edges", "9"], "--max-edges: only with --graph mwis"),
        (["--model", "packing", "--lam", "3"], "--lam: only with --qubo"),
        (["--qubo", "--lam", "-1"], "--lam: expected a positive penalty"),
        (["--model", "packing", "--max-cycles", "0"], "--max-cycles: expected a whole number >= 1"),
        (["--model", "partitioning"], "partitioning: trip"),  # mode 1 leaves trips uncovered
        (["--mode", "2", "--graph", "mwis", "--max-edges", "10"], "above the cap of 10 (--max-edges)"),
    ]
    for extra, message in cases:
        assert main(["export", str(path), *extra, "--out", out]) == 2, extra
        assert message in capsys.readouterr().err, extra
    assert not (tmp_path / "x").exists()
    stored = tmp_path / "s.pool.json"
    assert main(["export", str(path), "--pool", "--out", str(stored)]) == 0
    assert main(["export", str(stored), "--mode", "2", "--model", "packing", "--out", out]) == 2
    assert "--mode: the source is a pool file" in capsys.readouterr().err
    assert main(["export", str(path), "--model", "packing", "--out", str(path)]) == 2
    assert "--out: would overwrite the source file" in capsys.readouterr().err


def test_enumeration_budget_exits_1_and_writes_nothing(tmp_path, inst_file, capsys):
    inst, path = inst_file
    out = tmp_path / "x.mps"
    assert main(["export", str(path), "--mode", "2", "--max-cycles", "10", "--model", "packing",
                 "--out", str(out)]) == 1
    assert "budget of 10 cycles" in capsys.readouterr().err and not out.exists()


def test_a_tampered_pool_file_is_refused_naming_the_cycle(tmp_path, inst_file, capsys):
    inst, path = inst_file
    stored = tmp_path / "s.pool.json"
    assert main(["export", str(path), "--pool", "--mode", "2", "--out", str(stored)]) == 0
    obj = json.loads(stored.read_text())
    good = json.dumps(obj)
    obj["cycles"][3]["legs"][0] = "no-such-trip"
    stored.write_text(json.dumps(obj))
    assert main(["export", str(stored), "--model", "packing", "--out", str(tmp_path / "x.mps")]) == 2
    assert "cycles[3].legs[0]: unknown trip 'no-such-trip'" in capsys.readouterr().err
    obj = json.loads(good)
    legs = obj["cycles"][5]["legs"]
    obj["cycles"][5]["legs"] = legs[::-1] if len(legs) > 1 else legs + legs  # no longer a feasible cycle
    stored.write_text(json.dumps(obj))
    assert main(["export", str(stored), "--model", "packing", "--out", str(tmp_path / "x.mps")]) == 2
    assert "cycles[5]: not a feasible cycle" in capsys.readouterr().err
    obj = json.loads(good)
    obj["cycles"].append(obj["cycles"][0])
    stored.write_text(json.dumps(obj))
    assert main(["export", str(stored), "--model", "packing", "--out", str(tmp_path / "x.mps")]) == 2
    assert "a cycle is listed twice" in capsys.readouterr().err
    assert not (tmp_path / "x.mps").exists()
