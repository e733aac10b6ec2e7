"""Graph algorithms of routing, in numpy/scipy: the centre-line graph, edge costs under a
profile and policies, k shortest simple paths (Yen), all-pairs distances (the paper's Floyd
step) and the turn angles along a path.

The engine (``kbs/engine.py``) calls these from its rules and asserts only their results as
facts. Units: lengths and costs in metres (a penalised edge costs more metres than it is
long), angles in degrees, (-180, 180], positive right, measured on pixel ``(col, row)``
coordinates (``cognitive_map.turn_angle_deg``). Graph edges are undirected unless a
one-way policy closes one direction; each direction has its own cost array.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.sparse import csr_array
from scipy.sparse.csgraph import connected_components, dijkstra, yen

from cognitive_map import PlanModel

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
    incident: tuple | None = None
    memo: dict = field(default_factory=dict)   # per-plan results, e.g. a policy's edges

    @property
    def n(self) -> int:
        return len(self.ids)

    def edges_at(self, node: int) -> list[int]:
        """Indices of the edges touching ``node`` (an incidence CSR, built on first use)."""
        if self.incident is None:
            ends = np.concatenate([self.u, self.v])
            eids = np.concatenate([np.arange(len(self.u)), np.arange(len(self.v))])
            keep = np.r_[np.ones(len(self.u), bool), self.v != self.u]   # self-loops once
            ends, eids = ends[keep], eids[keep]
            order = np.argsort(ends, kind="stable")
            ptr = np.zeros(self.n + 1, dtype=np.int64)
            np.cumsum(np.bincount(ends, minlength=self.n), out=ptr[1:])
            self.incident = (ptr, eids[order])
        ptr, eids = self.incident
        return eids[ptr[node]:ptr[node + 1]].tolist()

    def other_end(self, j: int, node: int) -> int:
        return int(self.v[j]) if int(self.u[j]) == node else int(self.u[j])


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


def parts(graph: Graph) -> np.ndarray:
    """The part of the plan each node is in (``(n,)`` labels, node ``i`` is
    ``graph.ids[i]``): nodes joined by any edges share one, whatever a profile or policy
    closes (a room drawn with no door is a part of its own)."""
    n = graph.n
    adj = csr_array((np.ones(len(graph.u)), (graph.u, graph.v)), shape=(n, n))
    return connected_components(adj, directed=False)[1]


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

    def copy(self) -> "Costs":
        """Writable copies of both arrays (a rule changes its own copy, never a fact's)."""
        return Costs(self.fwd.copy(), self.bwd.copy())

    def frozen(self) -> "Costs":
        """These costs made read-only: what a fact carries is never changed after."""
        self.fwd.setflags(write=False)
        self.bwd.setflags(write=False)
        return self


def close_narrow(graph: Graph, model: PlanModel, costs: Costs, width_m: float) -> list[str]:
    """Close edges narrower than ``width_m``: corridor and room edges by their clearance
    (2 x min_clearance_m < width), doorway edges by their door's clear width (the doorway's
    narrowest point; the edge's clearance inside the room says little about it), or by
    their clearance when no door is attached. Returns the ids of the edges closed."""
    if width_m <= 0:
        return []
    bad = 2.0 * graph.clearance < width_m
    for door in model.doors.values():
        i = graph.index.get(door.node)
        if i is None:
            continue
        for j in graph.edges_at(i):
            if model.edges[graph.edge_ids[j]].kind != "doorway":
                continue
            inside = model.nodes[graph.ids[graph.other_end(j, i)]].space
            if inside is None or inside in door.spaces:      # the doorway through this door
                bad[j] = door.width_m < width_m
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
    key = ("policy", policy.applies_to, policy.tag, policy.where)
    if key not in graph.memo:
        graph.memo[key] = _policy_edges(graph, model, policy)
    return graph.memo[key]


def _policy_edges(graph: Graph, model: PlanModel, policy) -> list[int]:
    if policy.applies_to == "edge":
        if policy.tag is not None:       # only tagged edges can match: look at those alone
            if "tagged" not in graph.memo:
                graph.memo["tagged"] = [j for j, eid in enumerate(graph.edge_ids)
                                        if model.edges[eid].tags]
            pool = graph.memo["tagged"]
        else:
            pool = range(len(graph.edge_ids))
        return [j for j in pool if _matches(model.edges[graph.edge_ids[j]], policy.tag,
                                            policy.where)]
    return doorway_edges(graph, model, (d for d in model.doors.values()
                                        if _matches(d, policy.tag, policy.where)))


def doorway_edges(graph: Graph, model: PlanModel, doors) -> list[int]:
    """Indices of the doorway edges through ``doors`` (what a rule on doors acts on: the
    way through them), sorted; doors off the graph have none."""
    out: set[int] = set()
    for door in doors:
        i = graph.index.get(door.node)
        if i is not None:
            out.update(j for j in graph.edges_at(i)
                       if model.edges[graph.edge_ids[j]].kind == "doorway")
    return sorted(out)


def change_costs(costs: Costs, js: np.ndarray, action: str, factor: float = 1.0,
                 penalty_m: float = 0.0) -> None:
    """Change the costs of edges ``js`` (indices) in place, both directions: ``forbid``
    closes them, ``penalise`` makes them ``cost * factor + penalty_m`` metres, ``prefer``
    ``cost * factor`` but never free (scipy drops zero costs). The one place a policy
    (routing.toml) or an expert rule (expert.toml) changes what an edge costs."""
    for arr in (costs.fwd, costs.bwd):
        if action == "forbid":
            arr[js] = np.inf
        elif action == "penalise":
            arr[js] = arr[js] * factor + penalty_m
        elif action == "prefer":
            arr[js] = np.maximum(arr[js] * factor, _EPS_M)
        else:
            raise ValueError(f"unknown cost action {action!r}")


def apply_policy(graph: Graph, model: PlanModel, costs: Costs, policy) -> list[str]:
    """Apply one policy (``kbs.rulebase.Policy``) to ``costs``; the ids of edges affected."""
    js = np.array(policy_edges(graph, model, policy), dtype=np.int64)
    if js.size == 0:
        return []
    if policy.action == "one_way":
        (costs.bwd if policy.direction == "forward" else costs.fwd)[js] = np.inf
    else:
        change_costs(costs, js, policy.action, policy.penalty_factor, policy.penalty_m)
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
    """The CSR digraph of the open edge directions (int32 indices, as scipy's ``yen``
    needs); the last few are kept per plan, keyed by the costs."""
    import hashlib

    key = ("digraph", hashlib.blake2b(costs.fwd.tobytes() + costs.bwd.tobytes(),
                                      digest_size=16).digest())
    got = graph.memo.get(key)
    if got is None:
        got = _digraph(graph, costs)
        for old in [k for k in graph.memo if k[0] == "digraph"][3:]:
            del graph.memo[old]
        graph.memo[key] = got
    return got


def _digraph(graph: Graph, costs: Costs) -> Digraph:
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
    s, t = int(s), int(t)
    path = [t]
    while path[-1] != s:
        p = int(pred[path[-1]])
        if p < 0 or len(path) > len(pred):
            return []
        path.append(p)
    return path[::-1]


# Below this many nodes Yen runs on the graph itself: contracting costs more than it saves.
CONTRACT_ABOVE = 3000


def _yen_paths(csr, s: int, t: int, k: int) -> list[tuple[list[int], float]]:
    """scipy's Yen on ``csr``: up to ``k`` simple paths ``s -> t`` with their costs."""
    dist, pred = yen(csr, s, t, k, directed=True, return_predecessors=True)
    out = []
    for d, row in zip(dist, pred):
        if np.isfinite(d):
            p = _path_from_predecessors(row, s, t)
            if p:
                out.append((p, float(d)))
    return out


def k_shortest_paths(dg: Digraph, s: int, t: int, k: int,
                     contract: bool | None = None) -> list[tuple[list[int], float]]:
    """Up to ``k`` shortest simple paths ``s -> t`` (node index lists) with their costs,
    cheapest first: scipy's Yen, on large graphs on their core (:func:`core_graph`) and
    expanded back (``contract`` None: when the graph has more than CONTRACT_ABOVE nodes)."""
    if s == t:
        return [([s], 0.0)]
    if contract is None:
        contract = dg.csr.shape[0] > CONTRACT_ABOVE
    if not contract:
        return _yen_paths(dg.csr, s, t, k)
    core = core_graph(dg, s, t)
    cs, ct = core.index.get(s), core.index.get(t)
    if cs is None or ct is None:
        return []
    out = []
    for p, d in _yen_paths(core.csr, cs, ct, k):
        nodes = [s]
        for x, y in zip(p[:-1], p[1:]):
            nodes += core.expand(core.nodes[x], core.nodes[y])[1:]
        out.append((nodes, d))
    return out


@dataclass
class Core:
    """The part of a graph simple paths ``s -> t`` can use, contracted: dead-end branches
    (rooms, stubs) pruned and every chain of two-way nodes replaced by one edge, so Yen runs
    on a graph of junctions. ``nodes[c]`` is the plan node index of core node ``c``.
    :meth:`expand` gives the plan nodes walked between two adjacent core nodes."""

    csr: csr_array
    nodes: np.ndarray
    index: dict[int, int]
    label: np.ndarray              # chain id of each two-way node, -1 elsewhere
    chains: dict[tuple[int, int], int]
    sym: csr_array                 # undirected structure of the graph

    def expand(self, a: int, b: int) -> list[int]:
        c = self.chains.get((min(a, b), max(a, b)))
        if c is None:
            return [a, b]
        ptr, idx = self.sym.indptr, self.sym.indices
        path, prev, cur = [a], a, None
        for y in idx[ptr[a]:ptr[a + 1]].tolist():
            if self.label[y] == c:
                cur = y
                break
        while cur is not None and cur != b:
            path.append(cur)
            nxt = None
            for y in idx[ptr[cur]:ptr[cur + 1]].tolist():
                if y != prev and (self.label[y] == c or y == b):
                    nxt = y
                    break
            prev, cur = cur, nxt
        path.append(b)
        return path


def core_graph(dg: Digraph, s: int, t: int) -> Core:
    """Contract ``dg`` for simple paths ``s -> t`` (vectorised with scipy.sparse).

    A simple s-t path never enters a dead-end branch, and it runs any chain of two-way nodes
    from end to end; so dead ends are pruned (repeatedly dropping nodes with one neighbour)
    and each chain becomes one edge whose cost is the chain's. Nodes touching an edge with
    different costs each way (one-way) stay, so chain costs are the same both ways. A chain
    parallel to an edge or another chain between the same two nodes (the two ways round a
    loop) is split at one of its nodes until every pair of core nodes has one edge.
    """
    from scipy.sparse.csgraph import connected_components

    W = dg.csr
    n = W.shape[0]
    WT = W.T.tocsr()
    S = (W + WT).tocsr()
    S.data[:] = 1.0
    S.setdiag(0)
    S.eliminate_zeros()
    asym = (W - WT).tocsr()
    asym.eliminate_zeros()
    fixed = np.zeros(n, dtype=bool)
    fixed[np.diff(asym.indptr) > 0] = True
    fixed[[s, t]] = True
    deg = np.diff(S.indptr).astype(np.int64)
    alive = np.ones(n, dtype=bool)
    while True:                                   # prune dead ends
        leaves = alive & (deg <= 1) & ~np.isin(np.arange(n), (s, t))
        if not leaves.any():
            break
        alive &= ~leaves
        deg -= (S @ leaves.astype(float)).astype(np.int64)
        deg[~alive] = 0
    two = alive & (deg == 2) & ~fixed
    while True:
        ids = np.flatnonzero(two)
        label = np.full(n, -1, dtype=np.int64)
        if len(ids):
            sub = S[ids][:, ids]
            _, lab = connected_components(sub, directed=False)
            label[ids] = lab
        core = alive & ~two
        # attachments: (two-way node, core neighbour)
        A = S[two][:, core].tocoo() if len(ids) else None
        core_ids = np.flatnonzero(core)
        pairs = {}
        if A is not None and A.nnz:
            xs, ys = ids[A.row], core_ids[A.col]
            comps = label[xs]
            order = np.argsort(comps, kind="stable")
            comps, ys = comps[order], ys[order]
            starts = np.flatnonzero(np.r_[True, comps[1:] != comps[:-1]])
            counts = np.diff(np.r_[starts, len(comps)])
            for st, cnt in zip(starts.tolist(), counts.tolist()):
                if cnt == 2:
                    a, b = int(ys[st]), int(ys[st + 1])
                    pairs[int(comps[st])] = (min(a, b), max(a, b))
        direct = S[core][:, core].tocoo()
        taken = {(int(core_ids[i]), int(core_ids[j])) for i, j in zip(direct.row, direct.col)
                 if core_ids[i] < core_ids[j]}
        split = []
        for c, (a, b) in pairs.items():
            if a == b or (a, b) in taken:
                split.append(c)
            else:
                taken.add((a, b))
        if not split:
            break
        first = {}
        for x in ids.tolist():                    # promote one node of each clashing chain
            c = int(label[x])
            if c in split and c not in first:
                first[c] = x
        two[list(first.values())] = False
    core_ids = np.flatnonzero(alive & ~two)
    index = {int(x): i for i, x in enumerate(core_ids.tolist())}
    # chain costs: its inner edges (each counted twice in the directed W) and its two ends
    Wc = W.tocoo()
    lu, lv = label[Wc.row], label[Wc.col]
    inner = (lu >= 0) & (lu == lv)
    m_lab = int(label.max()) + 1 if (label >= 0).any() else 0
    cost = np.bincount(lu[inner], weights=Wc.data[inner], minlength=m_lab) / 2.0
    ends = (lu >= 0) & (lv < 0) & alive[Wc.col]
    cost += np.bincount(lu[ends], weights=Wc.data[ends], minlength=m_lab)
    src, dst, w = [], [], []
    chains = {}
    for c, (a, b) in pairs.items():
        chains[(a, b)] = c
        for u, v in ((a, b), (b, a)):
            src.append(index[u])
            dst.append(index[v])
            w.append(max(float(cost[c]), _EPS_M))
    both = alive[Wc.row] & alive[Wc.col] & ~two[Wc.row] & ~two[Wc.col]
    src += [index[int(x)] for x in Wc.row[both]]
    dst += [index[int(x)] for x in Wc.col[both]]
    w += Wc.data[both].tolist()
    m = len(core_ids)
    src_a, dst_a, w_a = np.array(src, dtype=np.int64), np.array(dst, dtype=np.int64), np.array(w)
    order = np.lexsort((dst_a, src_a))
    indptr = np.zeros(m + 1, dtype=np.int32)
    np.cumsum(np.bincount(src_a, minlength=m), out=indptr[1:])
    csr = csr_array((w_a[order], dst_a[order].astype(np.int32), indptr), shape=(m, m))
    return Core(csr, core_ids, index, label, chains, S)


def path_edges(dg: Digraph, path: list[int]) -> list[int]:
    """The plan edge index walked between each two consecutive nodes of ``path``."""
    return [dg.edge_between(a, b) for a, b in zip(path[:-1], path[1:])]


def turn_angles(px: np.ndarray, seg_m=None, merge_within_m: float = 0.0,
                anchor=None) -> np.ndarray:
    """Signed turn angle (degrees, (-180, 180], positive right) at each interior point of a
    pixel polyline ``px`` (n x 2, (col, row)); 0 where a segment has no length.

    With ``seg_m`` (the n-1 segment lengths in metres) and ``merge_within_m`` > 0, points
    closer than that along the polyline form one place (its mean position): the turn is
    measured between places and given to the place's point of highest ``anchor`` priority
    (first on ties: e.g. the walk's end, then junctions and turnings), its other points 0.
    So a junction that perception split into two nodes a few centimetres apart is one turn
    (or none), not a spurious pair, and a door a few centimetres before a corner does not
    take the corner's turn.
    """
    px = np.asarray(px, dtype=float)
    if len(px) < 3:
        return np.zeros(0)
    if seg_m is not None and merge_within_m > 0 and len(seg_m) == len(px) - 1:
        seg = np.asarray(seg_m, dtype=float)
        if (seg < merge_within_m).any():
            groups, start, acc = [], 0, 0.0
            for i in range(1, len(px)):
                acc += seg[i - 1]
                if acc >= merge_within_m:
                    groups.append((start, i))
                    start, acc = i, 0.0
            groups.append((start, len(px)))
            starts = np.array([a for a, _ in groups])
            sizes = np.array([b - a for a, b in groups], dtype=float)
            pos = np.add.reduceat(px, starts, axis=0) / sizes[:, None]
            inner = _turns(pos) if len(pos) >= 3 else np.zeros(0)
            out = np.zeros(len(px) - 2)
            for (a, b), ang in zip(groups[1:-1], inner):
                at = a
                if anchor is not None:
                    at = a + int(np.argmax(np.asarray(anchor[a:b], dtype=float)))
                if 1 <= at <= len(px) - 2:
                    out[at - 1] = ang
            return out
    return _turns(px)


def _turns(px: np.ndarray) -> np.ndarray:
    d1 = px[1:-1] - px[:-2]
    d2 = px[2:] - px[1:-1]
    cross = d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]
    dot = (d1 * d2).sum(axis=1)
    ang = np.degrees(np.arctan2(cross, dot))
    ang[ang <= -180.0] = 180.0
    degenerate = (np.hypot(*d1.T) == 0) | (np.hypot(*d2.T) == 0)
    ang[degenerate] = 0.0
    return ang


def distances(model: PlanModel, node_ids, sources=None) -> dict[tuple[str, str], float]:
    """Shortest walking distance (metres) from each of ``sources`` (default: ``node_ids``
    themselves, the paper's Floyd step) to each of ``node_ids``, by Dijkstra from every
    source; unreachable pairs are ``math.inf``."""
    g = graph_of(model)
    ids = list(node_ids)
    srcs = ids if sources is None else list(sources)
    idx = np.array([g.index[i] for i in ids], dtype=np.int64)
    src_idx = np.array([g.index[i] for i in srcs], dtype=np.int64)
    dg = digraph(g, Costs.of(g))
    out = {}
    # Dijkstra from a block of sources at a time: a (block x nodes) array, not (n x nodes)
    block = max(1, min(len(srcs), 2_000_000 // max(g.n, 1)))
    for lo in range(0, len(srcs), block):
        d = dijkstra(dg.csr, directed=True, indices=src_idx[lo:lo + block])[:, idx]
        for r, row in enumerate(d.tolist()):
            a = srcs[lo + r]
            for b, v in zip(ids, row):
                out[(a, b)] = v
    return out


# Edge kinds that are no "other way" at a junction: a room's own doorway and the edges
# inside a room lead into one room, not on to somewhere a walker chooses between.
_NO_WAY_KINDS = ("doorway", "room")
# Edge kinds between levels (lifts, stairs: issue of multi-level buildings) and node kinds
# of lifts: a walk on one level ends there, so it is always a decision point.
LEVEL_EDGE_KINDS = ("lift", "stairs", "escalator", "ramp")
LEVEL_NODE_KINDS = ("lift", "stairs", "escalator")
_PLACE_KINDS = ("room", "door", "entrance") + LEVEL_NODE_KINDS


def decision_points(graph: Graph, model: PlanModel, path: list[int], *, stub_max_m: float,
                    bypass_max_m: float, braids: set | None = None) -> dict[int, str]:
    """Route positions (indices into ``path``, a list of node indices) where a walker makes
    a choice: ``"door"`` at a door passed through (``kbs.doors.doors_passed_through``: from
    one space into another, neither the origin room's door nor the target's), ``"junction"``
    where another walkable way leaves; at either end of a route
    edge between levels (a lift, stairs; any edge kind not known to be a corridor, doorway
    or room edge) that edge's kind, at a node of a lift kind the node's kind.

    A side branch is another way unless it is a stub of the centre line (it dead-ends
    within ``stub_max_m`` metres at no place: no room, door, entrance, lift) or the other
    side of an obstacle (it rejoins the route within ``bypass_max_m`` metres round no
    room: a loop round a room's centre is a second corridor round a block of rooms, not
    seating or a kiosk; lab_a_scan's link between two corridors, 2.6 m, left the lower
    corridor's junction no choice, and its left turn was summed away). ``braids``, when
    given, is filled with the route positions that have such a side branch round an
    obstacle (a strand of the centre line round seating), whatever else they are. A stub may be
    as long as the space is wide at the junction (twice the node's clearance): the medial
    axis of a hall reaches into its corners that far. Doorway and
    room edges are never other ways: a door beside a corridor is passed, not chosen.
    """
    on_route = set(path)
    doors = {d.node for d in model.doors.values() if d.node is not None}
    rooms = _room_centres(model)
    out: dict[int, str] = {}
    kinds = [model.edges[e].kind for e in graph.edge_ids]
    for i in range(len(path)):
        n = path[i]
        if model.nodes[graph.ids[n]].kind in LEVEL_NODE_KINDS:
            out[i] = model.nodes[graph.ids[n]].kind
            continue
        near = {path[i - 1] if i > 0 else -1, path[i + 1] if i + 1 < len(path) else -1}
        for j in graph.edges_at(n):
            o = graph.other_end(j, n)
            if o in near:
                if kinds[j] not in ("corridor",) + _NO_WAY_KINDS and i not in out:
                    out[i] = kinds[j] or "level change"
                continue
            if kinds[j] in _NO_WAY_KINDS or kinds[j] in LEVEL_EDGE_KINDS or o == n:
                continue
            stub = max(stub_max_m, 2.0 * float(model.nodes[graph.ids[n]].clearance_m))
            if i in out and braids is None:
                continue
            way = _is_way(graph, model, kinds, n, j, on_route, doors, stub, bypass_max_m,
                          path=path, rooms=rooms)
            if way and i not in out:
                out[i] = "junction"
            elif way is None and braids is not None:
                braids.add(i)
    # a door passed through (from one space into another: kbs.doors.doors_passed_through)
    # is a decision point of its own (issue 11: "a junction, a door, a lift"), whatever
    # else the place is: its step says the door, and no bend joins it from beyond the door
    from kbs.doors import doors_passed_through

    for i in doors_passed_through(model, [graph.ids[n] for n in path]):
        out[i] = "door"
    # the route's own ends are the start and the arrival, not decisions on the way
    out.pop(0, None)
    out.pop(len(path) - 1, None)
    return out


def _room_centres(model: PlanModel) -> dict:
    """Pixel centres (nodes) of the plan's rooms by level (None on one plan): (k x 2)."""
    level = (lambda nid: nid.split("/", 1)[0]) if getattr(model, "levels", None) else \
        (lambda nid: None)
    out: dict = {}
    for sp in model.spaces.values():
        node = model.nodes.get(sp.node) if sp.kind == "room" and sp.node else None
        if node is not None:
            out.setdefault(level(node.id), []).append(node.px)
    return {k: np.asarray(v, dtype=float) for k, v in out.items()}


def _holds_any(ring: np.ndarray, pts: np.ndarray) -> bool:
    """Does the closed polygon ``ring`` (m x 2 pixels) hold any of ``pts`` (k x 2)? Even-odd
    rule: a point on the boundary may count either way."""
    if len(ring) < 3 or not len(pts):
        return False
    x, y = pts[:, 0][:, None], pts[:, 1][:, None]
    x0, y0 = ring[:, 0][None, :], ring[:, 1][None, :]
    x1, y1 = np.roll(ring[:, 0], -1)[None, :], np.roll(ring[:, 1], -1)[None, :]
    cross = (y0 > y) != (y1 > y)
    with np.errstate(divide="ignore", invalid="ignore"):
        xs = x0 + (y - y0) * (x1 - x0) / (y1 - y0)
    return bool(((cross & (x < xs)).sum(axis=1) % 2 == 1).any())


def _round_rooms(graph: Graph, model: PlanModel, came: dict, cur: int, y: int, n: int,
                 path, rooms) -> bool:
    """Does the loop out of route node ``n`` along the branch (``came``: each node's
    predecessor, back to ``n``) to ``cur``, onto the route at ``y`` and back along the
    route to ``n`` hold a room's centre?"""
    if path is None or not rooms:
        return False
    level = graph.ids[n].split("/", 1)[0] if getattr(model, "levels", None) else None
    pts = rooms.get(level)
    if pts is None:
        return False
    branch = [cur]
    while branch[-1] != n:
        branch.append(came[branch[-1]])
    a, b = path.index(n), path.index(y)
    back = path[b:a + 1] if b <= a else path[a:b + 1][::-1]
    ring = [graph.px[k] for k in branch[::-1]] + [graph.px[k] for k in back]
    return _holds_any(np.asarray(ring, dtype=float), pts)


def _is_way(graph: Graph, model: PlanModel, kinds, n: int, j: int, on_route: set, doors: set,
            stub_max_m: float, bypass_max_m: float, path=None, rooms=None) -> bool | None:
    """Does edge ``j`` leaving route node ``n`` start another way (see decision_points)?

    The branch's region is searched (Dijkstra, not through route nodes) to ``bypass_max_m``:
    when it gets back onto the route within that walk it is the other side of an obstacle
    (a braid of centre lines round seating in a hall: no way); else it is another way when
    it reaches farther, or when, a dead end, it reaches beyond ``stub_max_m`` or holds a
    place (a room, door, entrance, lift). None (no way, falsy) for the other side of an
    obstacle, False for a stub."""
    import heapq

    o = graph.other_end(j, n)
    if o in on_route:
        return True if float(graph.length[j]) > bypass_max_m else None
    best = {o: float(graph.length[j])}
    came = {o: n}
    heap = [(best[o], o)]
    far, place = 0.0, False
    while heap:
        d, cur = heapq.heappop(heap)
        if d > best.get(cur, math.inf):
            continue
        if d > bypass_max_m:
            return True
        far = max(far, d)
        node = model.nodes[graph.ids[cur]]
        place = place or node.kind in _PLACE_KINDS or graph.ids[cur] in doors
        for k in graph.edges_at(cur):
            if kinds[k] in _NO_WAY_KINDS:
                continue
            y = graph.other_end(k, cur)
            if y in on_route:
                if not (cur == o and y == n and k == j) and d + float(graph.length[k]) <= bypass_max_m:
                    if _round_rooms(graph, model, came, cur, y, n, path, rooms):
                        return True  # a second corridor round a block of rooms
                    return None      # back on the route soon: the other side of an obstacle
                continue
            nd = d + float(graph.length[k])
            if nd < best.get(y, math.inf):
                best[y] = nd
                came[y] = cur
                heapq.heappush(heap, (nd, y))
    return far > stub_max_m or place
