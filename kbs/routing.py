"""Graph algorithms of routing, in numpy/scipy: the centre-line graph, edge costs under a
profile and policies, k shortest simple paths (Yen), all-pairs distances (the paper's Floyd
step) and the turn angles along a path.

The engine (``kbs/engine.py``) calls these from its rules and asserts only their results as
facts. Units: lengths and costs in metres (a penalised edge costs more metres than it is
long), angles in degrees, (-180, 180], positive right, measured on pixel ``(col, row)``
coordinates (``perception.model.turn_angle_deg``). Graph edges are undirected unless a
one-way policy closes one direction; each direction has its own cost array.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.sparse import csr_array
from scipy.sparse.csgraph import dijkstra, yen

from perception.model import PlanModel

# scipy's sparse graphs drop explicit zeros, so a zero-length edge (two nodes at one spot)
# gets this cost instead: nothing in a plan is this short.
_EPS_M = 1e-6


@dataclass
class Graph:
    """The centre-line graph of one plan as arrays: node ``i`` is ``ids[i]``; edge ``j``
    joins ``u[j]`` and ``v[j]`` with ``length[j]`` metres and ``clearance[j]`` metres of
    wall distance at its narrowest. ``px`` is the ``(n, 2)`` node pixel array."""

    ids: list[str]
    index: dict[str, int]
    edge_ids: list[str]
    u: np.ndarray
    v: np.ndarray
    length: np.ndarray
    clearance: np.ndarray
    px: np.ndarray
    incident: dict[int, list[int]] | None = None

    @property
    def n(self) -> int:
        return len(self.ids)

    def edges_at(self, node: int) -> list[int]:
        """Indices of the edges touching ``node`` (built on first use)."""
        if self.incident is None:
            inc: dict[int, list[int]] = {}
            for j, (a, b) in enumerate(zip(self.u.tolist(), self.v.tolist())):
                inc.setdefault(a, []).append(j)
                if b != a:
                    inc.setdefault(b, []).append(j)
            self.incident = inc
        return self.incident.get(node, [])


_CACHE: list[tuple[PlanModel, int, Graph]] = []


def graph_of(model: PlanModel) -> Graph:
    """The :class:`Graph` of ``model`` (cached for the last few models, as long as their
    edge and node counts are unchanged)."""
    key = len(model.nodes) * 1_000_003 + len(model.edges)
    for m, k, g in _CACHE:
        if m is model and k == key:
            return g
    ids = list(model.nodes)
    index = {nid: i for i, nid in enumerate(ids)}
    edges = list(model.edges.values())
    g = Graph(
        ids=ids, index=index, edge_ids=[e.id for e in edges],
        u=np.fromiter((index[e.u] for e in edges), dtype=np.int64, count=len(edges)),
        v=np.fromiter((index[e.v] for e in edges), dtype=np.int64, count=len(edges)),
        length=np.fromiter((e.length_m for e in edges), dtype=float, count=len(edges)),
        clearance=np.fromiter((e.min_clearance_m for e in edges), dtype=float, count=len(edges)),
        px=np.array([model.nodes[i].px for i in ids], dtype=float).reshape(-1, 2))
    _CACHE.insert(0, (model, key, g))
    del _CACHE[4:]
    return g


@dataclass
class Costs:
    """Cost in metres of walking each edge ``u -> v`` (``fwd``) and ``v -> u`` (``bwd``);
    ``inf`` closes that direction."""

    fwd: np.ndarray
    bwd: np.ndarray

    @classmethod
    def of(cls, graph: Graph) -> "Costs":
        w = np.maximum(graph.length, _EPS_M)
        return cls(w.copy(), w.copy())


def close_narrow(graph: Graph, model: PlanModel, costs: Costs, width_m: float) -> list[str]:
    """Close edges narrower than ``width_m`` (2 x min_clearance_m < width) and the doorway
    edges through doors narrower than it. Returns the ids of the edges closed."""
    if width_m <= 0:
        return []
    bad = 2.0 * graph.clearance < width_m
    for door in model.doors.values():
        if door.width_m < width_m and door.node in graph.index:
            for j in graph.edges_at(graph.index[door.node]):
                if model.edges[graph.edge_ids[j]].kind == "doorway":
                    bad[j] = True
    newly = bad & (np.isfinite(costs.fwd) | np.isfinite(costs.bwd))
    costs.fwd[bad] = np.inf
    costs.bwd[bad] = np.inf
    return [graph.edge_ids[j] for j in np.flatnonzero(newly)]


def _matches(obj, tag: str | None, where) -> bool:
    if tag is not None and tag not in obj.tags:
        return False
    for fname, want in where:
        have = getattr(obj, fname, None)
        if isinstance(have, (frozenset, set, tuple, list)):
            if want not in have:
                return False
        elif have != want:
            return False
    return True


def policy_edges(graph: Graph, model: PlanModel, policy) -> list[int]:
    """Indices of the edges a policy acts on: edges carrying its tag (and matching its
    ``where``), or for a door policy the doorway edges through the matching doors."""
    if policy.applies_to == "edge":
        return [j for j, eid in enumerate(graph.edge_ids)
                if _matches(model.edges[eid], policy.tag, policy.where)]
    out = []
    for door in model.doors.values():
        if door.node in graph.index and _matches(door, policy.tag, policy.where):
            out += [j for j in graph.edges_at(graph.index[door.node])
                    if model.edges[graph.edge_ids[j]].kind == "doorway"]
    return sorted(set(out))


def apply_policy(graph: Graph, model: PlanModel, costs: Costs, policy) -> list[str]:
    """Apply one policy (``kbs.rulebase.Policy``) to ``costs``; the ids of edges affected."""
    js = np.array(policy_edges(graph, model, policy), dtype=np.int64)
    if js.size == 0:
        return []
    if policy.action == "forbid":
        costs.fwd[js] = np.inf
        costs.bwd[js] = np.inf
    elif policy.action == "penalise":
        for arr in (costs.fwd, costs.bwd):
            arr[js] = arr[js] * policy.penalty_factor + policy.penalty_m
    elif policy.action == "one_way":
        (costs.bwd if policy.direction == "forward" else costs.fwd)[js] = np.inf
    return [graph.edge_ids[j] for j in js]


@dataclass
class Digraph:
    """A CSR digraph of the open edge directions; ``edge[k]`` is the plan edge behind CSR
    entry ``k`` (the cheapest where two edges join the same nodes)."""

    csr: csr_array
    edge: np.ndarray

    def edge_between(self, a: int, b: int) -> int:
        lo, hi = self.csr.indptr[a], self.csr.indptr[a + 1]
        k = lo + int(np.searchsorted(self.csr.indices[lo:hi], b))
        if k >= hi or self.csr.indices[k] != b:
            raise KeyError((a, b))
        return int(self.edge[k])


def digraph(graph: Graph, costs: Costs) -> Digraph:
    """Build the CSR digraph (int32 indices, as scipy's ``yen`` needs)."""
    j = np.arange(len(graph.edge_ids))
    src = np.concatenate([graph.u, graph.v])
    dst = np.concatenate([graph.v, graph.u])
    w = np.concatenate([costs.fwd, costs.bwd])
    eid = np.concatenate([j, j])
    keep = np.isfinite(w) & (src != dst)
    src, dst, w, eid = src[keep], dst[keep], w[keep], eid[keep]
    # one entry per (src, dst): the cheapest; csr would otherwise sum duplicates
    order = np.lexsort((w, dst, src))
    src, dst, w, eid = src[order], dst[order], w[order], eid[order]
    first = np.ones(len(src), dtype=bool)
    first[1:] = (src[1:] != src[:-1]) | (dst[1:] != dst[:-1])
    src, dst, w, eid = src[first], dst[first], w[first], eid[first]
    n = graph.n
    indptr = np.zeros(n + 1, dtype=np.int32)
    np.cumsum(np.bincount(src, minlength=n), out=indptr[1:])
    csr = csr_array((w, dst.astype(np.int32), indptr), shape=(n, n))
    return Digraph(csr, eid)


def _path_from_predecessors(pred: np.ndarray, s: int, t: int) -> list[int]:
    path = [t]
    while path[-1] != s:
        p = int(pred[path[-1]])
        if p < 0 or len(path) > len(pred):
            return []
        path.append(p)
    return path[::-1]


def k_shortest_paths(dg: Digraph, s: int, t: int, k: int) -> list[tuple[list[int], float]]:
    """Up to ``k`` shortest simple paths ``s -> t`` (node index lists) with their costs,
    cheapest first (scipy's Yen)."""
    if s == t:
        return [([s], 0.0)]
    dist, pred = yen(dg.csr, s, t, k, directed=True, return_predecessors=True)
    out = []
    for d, row in zip(dist, pred):
        if np.isfinite(d):
            p = _path_from_predecessors(row, s, t)
            if p:
                out.append((p, float(d)))
    return out


def path_edges(dg: Digraph, path: list[int]) -> list[int]:
    """The plan edge index walked between each two consecutive nodes of ``path``."""
    return [dg.edge_between(a, b) for a, b in zip(path[:-1], path[1:])]


def turn_angles(px: np.ndarray) -> np.ndarray:
    """Signed turn angle (degrees, (-180, 180], positive right) at each interior point of a
    pixel polyline ``px`` (n x 2, (col, row)); 0 where a segment has no length."""
    px = np.asarray(px, dtype=float)
    if len(px) < 3:
        return np.zeros(0)
    d1 = px[1:-1] - px[:-2]
    d2 = px[2:] - px[1:-1]
    cross = d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]
    dot = (d1 * d2).sum(axis=1)
    ang = np.degrees(np.arctan2(cross, dot))
    ang[ang <= -180.0] = 180.0
    degenerate = (np.hypot(*d1.T) == 0) | (np.hypot(*d2.T) == 0)
    ang[degenerate] = 0.0
    return ang


def distances(model: PlanModel, node_ids) -> dict[tuple[str, str], float]:
    """Shortest walking distance (metres) between every two of ``node_ids`` (the paper's
    Floyd step, by Dijkstra from each of them); unreachable pairs are ``math.inf``."""
    g = graph_of(model)
    ids = list(node_ids)
    idx = [g.index[i] for i in ids]
    dg = digraph(g, Costs.of(g))
    d = dijkstra(dg.csr, directed=True, indices=idx) if idx else np.zeros((0, g.n))
    out = {}
    for r, a in enumerate(ids):
        for c, b in enumerate(ids):
            v = float(d[r, idx[c]])
            out[(a, b)] = v if np.isfinite(v) else math.inf
    return out
