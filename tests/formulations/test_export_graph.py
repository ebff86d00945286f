"""METIS / DIMACS graphs and QUBO files, read back by independent parsers to the same MWIS optimum."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from rsbench.formulations.conflict import ConflictGraph
from rsbench.formulations.export_graph import (
    GraphTooLargeError,
    conflict_edge_count,
    dimacs_text,
    metis_text,
    pool_graph,
    positive_part,
    qubo_lp_text,
    qubo_text,
)
from rsbench.formulations.qubo import default_lambda, energy
from rsbench.formulations.subgraph import Subgraph
from tests.oracles.graph_files import mwis_weight, qubo_minimum, read_dimacs, read_metis, read_qubo
from tests.oracles.mwis_brute import brute_mwis_subgraph, brute_packing, random_pool


def _edges_by_definition(pool):
    """Pairs of cycles that share a trip, from the plain trip sets."""
    sets = [set(pool.trips_of(j).tolist()) for j in range(len(pool))]
    return {(a, b) for a, b in itertools.combinations(range(len(pool)), 2) if sets[a] & sets[b]}


@pytest.mark.parametrize("seed", range(4))
def test_whole_pool_graph_files_give_the_packing_optimum(tmp_path, seed):
    pool = random_pool(8, 10 + seed, seed=seed)
    sub = pool_graph(pool)
    assert {tuple(e) for e in sub.edges.tolist()} == _edges_by_definition(pool)
    assert conflict_edge_count(pool) == len(sub.edges)
    pos = positive_part(sub)
    for fmt, write, read in (("metis", metis_text, read_metis), ("dimacs", dimacs_text, read_dimacs)):
        path = tmp_path / f"g.{fmt}"
        path.write_text(write(pos, ("a comment",)))
        g = read(path)
        assert g.number_of_nodes() == pos.k and g.number_of_edges() == len(pos.edges)
        # node q of the file is cycle pos.nodes[q - 1]; its weight is the cycle's
        assert [g.nodes[q]["weight"] for q in range(1, pos.k + 1)] == pool.weight[pos.nodes].tolist()
        assert mwis_weight(g) == brute_packing(pool)[0]  # MWIS of the file == packing ILP optimum


def test_nonpositive_nodes_are_left_out_and_the_optimum_is_unchanged():
    w = np.array([5, -3, 0, 4, 2])
    sub = Subgraph(w, np.array([[0, 1], [1, 2], [2, 3], [0, 3], [3, 4]]), np.array([10, 11, 12, 13, 14]))
    pos = positive_part(sub)
    assert pos.nodes.tolist() == [10, 13, 14] and pos.edges.tolist() == [[0, 1], [1, 2]]
    assert brute_mwis_subgraph(pos.weights, pos.edges) == brute_mwis_subgraph(w, sub.edges) == 7
    with pytest.raises(ValueError, match="positive weights only"):
        metis_text(sub)


def test_the_edge_cap_refuses_before_building(monkeypatch):
    pool = random_pool(6, 14, seed=2)
    m = conflict_edge_count(pool)
    from rsbench.formulations.pool import CyclePool

    def no_edges(self):
        raise AssertionError("an edge was built before the cap was checked")

    monkeypatch.setattr(CyclePool, "trip_to_cycles", no_edges)  # the edge builder's first step
    with pytest.raises(GraphTooLargeError, match=f"has {m:,} edges, above the cap of {m - 1:,}"):
        pool_graph(pool, max_edges=m - 1)
    monkeypatch.undo()
    assert len(pool_graph(pool, max_edges=m).edges) == m


def test_metis_lines_are_sorted_and_one_based(tmp_path):
    sub = Subgraph(np.array([3, 4, 3]), np.array([[0, 1], [1, 2]]))
    assert metis_text(sub).splitlines() == ["3 2 10", "3 2", "4 1 3", "3 2"]
    assert dimacs_text(sub).splitlines() == ["p edge 3 2", "n 1 3", "n 2 4", "n 3 3", "e 1 2", "e 2 3"]


def _dnc_subgraph(pool, k, seed, select="full-trips"):
    from rsbench.solvers.dnc import dnc_mwis
    from rsbench.formulations.subgraph import SubgraphSolution

    seen = []

    def record(sub, rng):
        seen.append(sub)
        return SubgraphSolution(np.zeros(0, dtype=np.int64))

    dnc_mwis(ConflictGraph(pool), k=k, select=select, solver=record, seed=seed)
    return seen[0]


def test_qubo_file_reads_back_to_minus_the_mwis(tmp_path):
    from rsbench.cmd_export import first_subgraph

    rng = np.random.default_rng(0)
    for s in range(5):
        pool = random_pool(8, 14, seed=s)
        sub = first_subgraph(pool, 10, "full-trips", s)
        assert sub.nodes.tolist() == _dnc_subgraph(pool, 10, s).nodes.tolist()  # what dnc hands out first
        for select in ("random", "weight-degree"):  # also where the selection draws from the seeded RNG
            assert (first_subgraph(pool, 6, select, s).nodes.tolist()
                    == _dnc_subgraph(pool, 6, s, select).nodes.tolist())
        path = tmp_path / "s.qubo"
        path.write_text(qubo_text(sub, comments=("x",)))
        header, q = read_qubo(path)
        assert header["n"] == sub.k and header["lambda"] == default_lambda(sub.weights)
        assert qubo_minimum(header, q) == -brute_mwis_subgraph(sub.weights, sub.edges)
        for _ in range(20):  # the file's energy is the paper's H in x form, point by point
            x = rng.random(sub.k) < 0.4
            e = header["offset"] + sum(v for (i, j), v in q.items() if x[i] and x[j])
            assert e == energy(sub, x)


def test_qubo_lp_reads_back_in_scip_to_minus_the_mwis(tmp_path):
    pytest.importorskip("qiskit_optimization")
    ps = pytest.importorskip("pyscipopt")
    for s in range(3):
        pool = random_pool(8, 12, seed=s)
        sub = pool_graph(pool)  # the whole small pool as one "subgraph"
        path = tmp_path / "q.lp"
        path.write_text(qubo_lp_text(sub))
        m = ps.Model()
        m.hideOutput()
        m.readProblem(str(path))
        m.optimize()
        assert m.getStatus() == "optimal"
        assert m.getObjVal() == pytest.approx(-brute_mwis_subgraph(sub.weights, sub.edges))
        # b = 0 selects: the optimal bits are an independent set of the optimal weight
        b = {v.name: round(m.getVal(v)) for v in m.getVars()}
        chosen = [i for i in range(sub.k) if b[f"b{i}"] == 0]
        mask = np.zeros(sub.k, dtype=bool)
        mask[chosen] = True
        assert sub.is_independent(mask) and sub.weight_of(chosen) == brute_mwis_subgraph(sub.weights, sub.edges)
