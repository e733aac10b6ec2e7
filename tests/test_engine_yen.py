"""k shortest simple paths (scipy's Yen) equal a brute-force enumeration of all simple
paths, on small random graphs, directly and through the engine's candidates."""

from __future__ import annotations

import math

import numpy as np
import pytest

from helpers_graph import make_model
from kbs import routing
from kbs.engine import infer_route
from kbs.rulebase import load_rules


def random_model(seed: int, n: int = 7, p: float = 0.45):
    rng = np.random.default_rng(seed)
    pts = {f"N{i}": (float(x), float(y)) for i, (x, y) in enumerate(rng.uniform(0, 200, (n, 2)))}
    edges = []
    for i in range(n):
        for j in range(i + 1, n):
            if rng.random() < p or j == i + 1:      # a chain keeps it connected
                edges.append((f"N{i}", f"N{j}"))
    return make_model(pts, edges)


def brute_force(model, s, t):
    """Every simple path s -> t with its length, shortest first (depth-first search)."""
    adj = {}
    for e in model.edges.values():
        adj.setdefault(e.u, []).append((e.v, e.length_m))
        adj.setdefault(e.v, []).append((e.u, e.length_m))
    out = []

    def walk(node, path, length):
        if node == t:
            out.append((length, tuple(path)))
            return
        for nxt, w in adj.get(node, ()):
            if nxt not in path:
                path.append(nxt)
                walk(nxt, path, length + w)
                path.pop()

    walk(s, [s], 0.0)
    return sorted(out)


@pytest.mark.parametrize("seed", range(12))
@pytest.mark.parametrize("k", [1, 3, 5])
def test_yen_equals_brute_force(seed, k):
    m = random_model(seed)
    g = routing.graph_of(m)
    dg = routing.digraph(g, routing.Costs.of(g))
    want = brute_force(m, "N0", "N6")[:k]
    got = routing.k_shortest_paths(dg, g.index["N0"], g.index["N6"], k, contract=True)
    direct = routing.k_shortest_paths(dg, g.index["N0"], g.index["N6"], k, contract=False)
    assert [p for p, _ in got] == [p for p, _ in direct]
    assert [c for _, c in got] == pytest.approx([c for _, c in direct], abs=1e-9)
    assert len(got) == len(want)
    for (length, path), (nodes, cost) in zip(want, got):
        assert cost == pytest.approx(length, abs=1e-9)
        assert tuple(g.ids[i] for i in nodes) == path   # random lengths: no ties


@pytest.mark.parametrize("seed", range(4))
def test_engine_candidates_are_the_k_shortest(seed, tmp_path):
    m = random_model(seed)
    ans = infer_route(m, "N0", "N6", load_rules())
    want = brute_force(m, "N0", "N6")[:3]
    assert [c.nodes for c in ans.candidates] == [p for _, p in want]
    assert [c.length_m for c in ans.candidates] == pytest.approx([w for w, _ in want], abs=1e-3)
    assert sum(c.chosen for c in ans.candidates) == 1


def test_distances_are_all_pairs_shortest():
    m = random_model(3)
    ids = ["N0", "N2", "N5", "N6"]
    d = routing.distances(m, ids)
    for a in ids:
        for b in ids:
            bf = brute_force(m, a, b)
            assert d[(a, b)] == pytest.approx(bf[0][0] if a != b else 0.0, abs=1e-9)


def test_distances_from_some_sources_equal_those_rows_of_all_pairs():
    # what build keeps for plans with too many places for all pairs
    m = random_model(4)
    ids = ["N0", "N2", "N5", "N6"]
    full = routing.distances(m, ids)
    part = routing.distances(m, ids, sources=["N2"])
    assert set(part) == {("N2", b) for b in ids}
    assert all(part[k] == full[k] for k in part)


def test_unreachable_distance_is_inf():
    m = make_model({"A": (0, 0), "B": (10, 0), "C": (50, 50), "D": (60, 50)},
                   [("A", "B"), ("C", "D")])
    d = routing.distances(m, ["A", "C"])
    assert d[("A", "C")] == math.inf and d[("A", "A")] == 0.0


def brute_force_directed(dg, s, t):
    """Every simple path s -> t of a CSR digraph with its cost, cheapest first."""
    csr = dg.csr
    out = []

    def walk(node, path, cost):
        if node == t:
            out.append((cost, tuple(path)))
            return
        for k in range(csr.indptr[node], csr.indptr[node + 1]):
            nxt = int(csr.indices[k])
            if nxt not in path:
                path.append(nxt)
                walk(nxt, path, cost + float(csr.data[k]))
                path.pop()

    walk(s, [s], 0.0)
    return sorted(out)


def sparse_model(seed: int):
    """A sparse graph: a ring with chords, chains of two-way nodes (some parallel), dead-end
    branches and one-way edges: what the contraction before Yen must get right."""
    rng = np.random.default_rng(100 + seed)
    n = 10
    pts = {f"N{i}": tuple(rng.uniform(0, 300, 2)) for i in range(n)}
    edges = [(f"N{i}", f"N{(i + 1) % n}") for i in range(n)]            # ring
    for _ in range(2):
        a, b = rng.choice(n, 2, replace=False)
        edges.append((f"N{a}", f"N{b}"))                                # chords
    for c in range(3):                                                  # chains, some parallel
        a, b = rng.choice(n, 2, replace=False) if c else (0, 5)
        prev = f"N{a}"
        for j in range(int(rng.integers(1, 4))):
            nid = f"C{c}_{j}"
            pts[nid] = tuple(rng.uniform(0, 300, 2))
            edges.append((prev, nid))
            prev = nid
        edges.append((prev, f"N{b}"))
    for leaf in range(4):                                               # dead ends
        nid = f"L{leaf}"
        pts[nid] = tuple(rng.uniform(0, 300, 2))
        edges.append((f"N{int(rng.integers(n))}", nid))
    edges = [e + ({"tags": ["one-way"]},) if i % 5 == 2 else e for i, e in enumerate(edges)]
    return make_model(pts, edges)


@pytest.mark.parametrize("seed", range(15))
@pytest.mark.parametrize("k", [3, 8])
def test_yen_on_the_contracted_core_equals_brute_force(seed, k):
    from kbs.rulebase import load_rules

    m = sparse_model(seed)
    g = routing.graph_of(m)
    costs = routing.Costs.of(g)
    for pol in load_rules().policies:
        if pol.action == "one_way":
            routing.apply_policy(g, m, costs, pol)
    dg = routing.digraph(g, costs)
    for s_id, t_id in (("N0", "N5"), ("N3", "L0"), ("C1_0", "N7")):
        if t_id not in g.index or s_id not in g.index:
            continue
        s, t = g.index[s_id], g.index[t_id]
        want = brute_force_directed(dg, s, t)[:k]
        for contract in (True, False):
            got = routing.k_shortest_paths(dg, s, t, k, contract=contract)
            assert [c for c, _ in want] == pytest.approx([c for _, c in got], abs=1e-9)
            assert [p for _, p in want] == [tuple(p) for p, _ in got]
