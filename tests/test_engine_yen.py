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
    got = routing.k_shortest_paths(dg, g.index["N0"], g.index["N6"], k)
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


def test_unreachable_distance_is_inf():
    m = make_model({"A": (0, 0), "B": (10, 0), "C": (50, 50), "D": (60, 50)},
                   [("A", "B"), ("C", "D")])
    d = routing.distances(m, ["A", "C"])
    assert d[("A", "C")] == math.inf and d[("A", "A")] == 0.0
