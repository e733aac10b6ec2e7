"""The exact corridor graph of a synthetic building and the routes through it.

Built from the abstract building (never from the image): nodes are centre-line vertices,
corridor crossings, entrances and the projections of doors onto their corridor's centre line;
edges join consecutive nodes along each corridor, weighted by their length in metres.
Routes are shortest paths (Dijkstra, pure Python: a floor of thousands of rooms has only
thousands of nodes). Positions are building metres; the truth module converts to pixels.
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass, field

from perception.synth.building import Building, Vec, norm, sub

KEY_DIGITS = 5


def key(p: Vec) -> tuple[float, float]:
    return (round(p[0], KEY_DIGITS) + 0.0, round(p[1], KEY_DIGITS) + 0.0)


@dataclass
class Graph:
    pos: dict[tuple, Vec] = field(default_factory=dict)
    adj: dict[tuple, dict[tuple, float]] = field(default_factory=dict)
    corridors: dict[tuple, set[str]] = field(default_factory=dict)   # node -> corridor ids
    doors: dict[tuple, list[str]] = field(default_factory=dict)      # node -> door ids
    door_node: dict[str, tuple] = field(default_factory=dict)        # door id -> node
    door_offset: dict[str, float] = field(default_factory=dict)      # along its corridor, m
    vertex_order: dict[tuple, tuple[str, int]] = field(default_factory=dict)
    # door centre node -> door id, for a door between two corridors (a suite's front door):
    # the walk goes corridor -> its projection -> the door centre -> its foot on the other
    through: dict[tuple, str] = field(default_factory=dict)

    def node(self, p: Vec, corridor: str) -> tuple:
        k = key(p)
        self.pos.setdefault(k, p)
        self.adj.setdefault(k, {})
        self.corridors.setdefault(k, set()).add(corridor)
        return k

    def link(self, a: tuple, b: tuple, w: float) -> None:
        if a == b:
            return
        self.adj[a][b] = min(w, self.adj[a].get(b, math.inf))
        self.adj[b][a] = self.adj[a][b]

    def degree(self, k: tuple) -> int:
        return len(self.adj[k])


def _seg_intersection(p: Vec, p2: Vec, q: Vec, q2: Vec, eps: float = 1e-9):
    r, s = sub(p2, p), sub(q2, q)
    den = r[0] * s[1] - r[1] * s[0]
    if abs(den) < eps:
        return None  # parallel: the layouts never overlap corridors lengthwise
    qp = sub(q, p)
    t = (qp[0] * s[1] - qp[1] * s[0]) / den
    u = (qp[0] * r[1] - qp[1] * r[0]) / den
    if -1e-9 <= t <= 1 + 1e-9 and -1e-9 <= u <= 1 + 1e-9:
        return (p[0] + t * r[0], p[1] + t * r[1]), t, u
    return None


def project(p: Vec, pts: list[Vec]) -> tuple[float, Vec, int]:
    """(offset along the polyline from its first point, the foot point, segment index) of
    the point of ``pts`` nearest to ``p``."""
    best = (math.inf, 0.0, pts[0], 0)
    s0 = 0.0
    for i, (a, b) in enumerate(zip(pts, pts[1:])):
        ab = sub(b, a)
        L = norm(ab)
        t = max(0.0, min(1.0, ((p[0] - a[0]) * ab[0] + (p[1] - a[1]) * ab[1]) / (L * L)))
        f = (a[0] + t * ab[0], a[1] + t * ab[1])
        d = norm(sub(p, f))
        if d < best[0] - 1e-12:
            best = (d, s0 + t * L, f, i)
        s0 += L
    return best[1], best[2], best[3]


def build_graph(b: Building) -> Graph:
    g = Graph()
    stations: dict[str, list[tuple[float, Vec]]] = {c.id: [] for c in b.corridors}
    seg_start: dict[str, list[float]] = {}
    for c in b.corridors:
        s, starts = 0.0, []
        for i, p in enumerate(c.points):
            if i:
                s += norm(sub(p, c.points[i - 1]))
            starts.append(s)
            stations[c.id].append((s, p))
        seg_start[c.id] = starts
    # crossings and T junctions: one computed point shared by both corridors
    for i, c in enumerate(b.corridors):
        for o in b.corridors[i + 1:]:
            for si, (a, a2) in enumerate(zip(c.points, c.points[1:])):
                for oi, (q, q2) in enumerate(zip(o.points, o.points[1:])):
                    hit = _seg_intersection(a, a2, q, q2)
                    if hit is None:
                        continue
                    p, t, u = hit
                    stations[c.id].append((seg_start[c.id][si] + t * norm(sub(a2, a)), p))
                    stations[o.id].append((seg_start[o.id][oi] + u * norm(sub(q2, q)), p))
    links = []
    for d in b.doors:
        c = b.corridor(d.corridor)
        s, f, _ = project(d.centre, c.points)
        stations[c.id].append((s, f))
        g.door_offset[d.id] = s
        g.door_node[d.id] = key(f)
        if d.into is not None:  # a door into another corridor: its foot there is a node too
            s2, f2, _ = project(d.centre, b.corridor(d.into).points)
            stations[d.into].append((s2, f2))
            links.append((d, f, f2))
    for c in b.corridors:
        st = sorted(stations[c.id], key=lambda x: x[0])
        prev = None
        for s, p in st:
            k = g.node(p, c.id)
            if prev is not None and prev[1] != k:
                g.link(prev[1], k, s - prev[0])
            if prev is None or prev[1] != k:
                prev = (s, k)
        for i, p in enumerate(c.points):
            g.vertex_order.setdefault(key(p), (c.id, i))
    for d in b.doors:
        g.doors.setdefault(g.door_node[d.id], []).append(d.id)
    for d, f, f2 in links:  # projection -> door centre -> foot in the corridor beyond
        k = key(d.centre)
        g.pos.setdefault(k, d.centre)
        g.adj.setdefault(k, {})
        g.corridors.setdefault(k, set())
        g.through[k] = d.id
        g.link(key(f), k, norm(sub(d.centre, f)))
        g.link(k, key(f2), norm(sub(f2, d.centre)))
    return g


def dijkstra(g: Graph, src: tuple) -> tuple[dict, dict]:
    dist, prev = {src: 0.0}, {src: None}
    heap = [(0.0, src)]
    while heap:
        d, u = heapq.heappop(heap)
        if d > dist[u]:
            continue
        for v, w in g.adj[u].items():
            nd = d + w
            if nd < dist.get(v, math.inf) - 1e-12:
                dist[v], prev[v] = nd, u
                heapq.heappush(heap, (nd, v))
    return dist, prev


def path_to(prev: dict, dst: tuple) -> list[tuple]:
    out = []
    while dst is not None:
        out.append(dst)
        dst = prev[dst]
    return out[::-1]


def simple_paths(g: Graph, src: tuple, dst: tuple, k: int = 3, cap: int = 2000) -> list[list[tuple]]:
    """The ``k`` shortest simple paths src -> dst by exhaustive search (small graphs only:
    the loop layout), shortest first."""
    found: list[tuple[float, list[tuple]]] = []
    stack = [(src, [src], 0.0)]
    while stack and len(found) < cap:
        u, path, L = stack.pop()
        if u == dst:
            found.append((L, path))
            continue
        for v, w in g.adj[u].items():
            if v not in path:
                stack.append((v, path + [v], L + w))
    found.sort(key=lambda x: x[0])
    return [p for _, p in found[:k]]
