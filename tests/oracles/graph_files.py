"""Independent readers of the exported graph and QUBO files (written from the format specifications).

They share no code with :mod:`rsbench.formulations.export_graph`: plain
string splitting, networkx graphs, dict-of-coefficients QUBOs.
"""

from __future__ import annotations

import itertools
import json

import networkx as nx


def read_metis(path) -> nx.Graph:
    """METIS with node weights (``fmt`` 10); nodes 1..n, attribute ``weight``."""
    lines = [ln for ln in open(path).read().splitlines() if not ln.startswith("%")]
    n, m, fmt = lines[0].split()
    if fmt != "10":
        raise ValueError(f"expected fmt 10 (node weights), got {fmt}")
    n, m = int(n), int(m)
    body = lines[1:]
    if len(body) != n:
        raise ValueError(f"expected {n} node lines, got {len(body)}")
    g = nx.Graph()
    for q, ln in enumerate(body, 1):
        g.add_node(q, weight=int(ln.split()[0]))
    for q, ln in enumerate(body, 1):
        for v in ln.split()[1:]:
            v = int(v)
            if not 1 <= v <= n or v == q:
                raise ValueError(f"node {q}: bad neighbour {v}")
            if not any(int(u) == q for u in body[v - 1].split()[1:]):
                raise ValueError(f"edge {q}-{v} listed on one side only")
            g.add_edge(q, v)
    if g.number_of_edges() != m:
        raise ValueError(f"header says {m} edges, lines give {g.number_of_edges()}")
    return g


def read_dimacs(path) -> nx.Graph:
    """DIMACS ``p edge`` with ``n ID VALUE`` weights and ``e`` lines."""
    g = nx.Graph()
    n = m = None
    for ln in open(path).read().splitlines():
        parts = ln.split()
        if not parts or parts[0] == "c":
            continue
        if parts[0] == "p":
            assert parts[1] == "edge"
            n, m = int(parts[2]), int(parts[3])
            g.add_nodes_from(range(1, n + 1), weight=None)
        elif parts[0] == "n":
            g.nodes[int(parts[1])]["weight"] = int(parts[2])
        elif parts[0] == "e":
            g.add_edge(int(parts[1]), int(parts[2]))
        else:
            raise ValueError(f"unknown line {ln!r}")
    if g.number_of_nodes() != n or g.number_of_edges() != m:
        raise ValueError("node or edge count differs from the p line")
    if any(w is None for _, w in g.nodes(data="weight")):
        raise ValueError("a node without an n line")
    return g


def mwis_weight(g: nx.Graph) -> int:
    """Maximum weight of an independent set, by networkx's max-weight clique of the complement."""
    if g.number_of_nodes() == 0:
        return 0
    comp = nx.complement(g)
    for v, w in g.nodes(data="weight"):
        comp.nodes[v]["weight"] = w
    return nx.max_weight_clique(comp, weight="weight")[1]


def read_qubo(path) -> tuple[dict, dict[tuple[int, int], float]]:
    """The sparse QUBO: its JSON header and ``{(i, j): Q_ij}`` (i <= j)."""
    lines = open(path).read().splitlines()
    if not lines[0].startswith("# "):
        raise ValueError("expected the '# {json}' header on line 1")
    header = json.loads(lines[0][2:])
    q = {}
    for ln in lines[1:]:
        i, j, v = ln.split()
        i, j = int(i), int(j)
        if i > j or (i, j) in q:
            raise ValueError(f"not an upper-triangle entry listed once: {ln!r}")
        q[i, j] = float(v)
    if len(q) != header["nnz"]:
        raise ValueError("nnz differs from the header")
    return header, q


def qubo_minimum(header: dict, q: dict) -> float:
    """``min_x sum Q_ij x_i x_j + offset`` over all 2^n binary x (n <= 20)."""
    n = header["n"]
    if n > 20:
        raise ValueError("brute force over more than 2^20 points")
    best = None
    for x in itertools.product((0, 1), repeat=n):
        e = header["offset"] + sum(v for (i, j), v in q.items() if x[i] and x[j])
        best = e if best is None or e < best else best
    return best
