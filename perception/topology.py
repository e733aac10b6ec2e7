"""Stage 5: from the centre-line branches to the cognitive map's nodes and edges.

Input is a :class:`~perception.medial_axis.SkeletonGraph` of the corridors' walkable space
(in full-resolution pixels), the clearance image, the space labels and the doorways.
Output: :class:`cognitive_map` nodes, edges, turnings, junctions, doors, corridors.

* **Turnings**: each branch is simplified with Douglas-Peucker at a tolerance of
  ``turn_tolerance`` x its median clearance (so pixel zig-zag and scan noise are not
  turns, at any orientation); simplified vertices closer together than a corridor width
  are one corner; a corner whose heading changes by at least ``min_turn_deg`` becomes a
  turning node, placed where the straight stretches before and after it intersect.
* **Junctions**: skeleton nodes where three or more branches meet; **dead ends**: where
  one does. A dead-end edge is extended along its last heading to the end wall (stopping
  half a pixel short), so corridor lengths run wall to wall; the extension is left out
  of the edge's ``min_clearance_m`` (nobody needs to stand against the end wall).
* **Doors**: each doorway on a corridor is projected onto the nearest centre-line edge of
  that corridor; all doors on an edge split it in order, the first piece keeping the
  edge's id and direction. ``offset_m`` is the distance from the original edge's ``u``;
  ``side`` is :func:`cognitive_map.side_of` for walking that edge ``u -> v``. A door
  between two rooms gets a node at its centre.
* **Rooms**: a node at the room's label point (annotated, else its pole of
  inaccessibility), joined to each door node by a ``doorway`` edge (door node -> door
  centre -> room node; routed around walls inside the room where the straight line is
  not free). Doorways narrower than the robot get no edge.
* **Corridors**: maximal runs of corridor edges, continued through two-way nodes and
  straight on through junctions (``straight_deg``).

Pixels are ``(col, row)`` floats; metres via :class:`cognitive_map.Scale`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from cognitive_map import Corridor, Door, Edge, Junction, Node, Scale, Turning, side_of

__all__ = ["DoorIn", "RoomIn", "build_topology", "simplify", "Topology"]

Point = tuple[float, float]


@dataclass
class DoorIn:
    """A doorway to place: centre pixel, clear width (m), the labels of its two spaces."""

    centre_px: Point
    width_m: float
    labels: tuple[int, int]
    name: str | None = None
    tags: frozenset[str] = frozenset()


@dataclass
class RoomIn:
    """A room space to give a node: its label, id, name and label point."""

    label: int
    space_id: str
    name: str
    label_px: Point


@dataclass
class Topology:
    nodes: dict[str, Node] = field(default_factory=dict)
    edges: dict[str, Edge] = field(default_factory=dict)
    doors: dict[str, Door] = field(default_factory=dict)
    turnings: dict[str, Turning] = field(default_factory=dict)
    junctions: dict[str, Junction] = field(default_factory=dict)
    corridors: dict[str, Corridor] = field(default_factory=dict)
    room_nodes: dict[int, str] = field(default_factory=dict)
    entrance_nodes: dict[str, str] = field(default_factory=dict)


# ------------------------------------------------------------------------------------------
# geometry helpers (vectorised over polyline vertices)

def simplify(pts: np.ndarray, tol: float) -> np.ndarray:
    """Douglas-Peucker: indices of the vertices of ``pts`` (k, 2) kept at tolerance ``tol``
    (same units), ends always kept. Iterative over segments, vectorised over points."""
    n = len(pts)
    if n <= 2:
        return np.arange(n)
    keep = np.zeros(n, bool)
    keep[0] = keep[-1] = True
    stack = [(0, n - 1)]
    while stack:
        a, b = stack.pop()
        if b - a < 2:
            continue
        seg = pts[b] - pts[a]
        L = math.hypot(*seg)
        q = pts[a + 1:b] - pts[a]
        if L < 1e-9:
            d = np.hypot(q[:, 0], q[:, 1])
        else:
            d = np.abs(q[:, 0] * seg[1] - q[:, 1] * seg[0]) / L
        i = int(np.argmax(d))
        if d[i] > tol:
            m = a + 1 + i
            keep[m] = True
            stack.append((a, m))
            stack.append((m, b))
    return np.flatnonzero(keep)


def _median(x: np.ndarray) -> float:
    """``float(np.median(x))`` of a small non-empty 1-D array, without its wrappers
    (called for every centre-line branch): the middle value, or the mean of the two."""
    x = np.sort(x)
    n = x.size
    a, b = x[(n - 1) // 2], x[n // 2]
    return float(a if n % 2 else (a + b) / x.dtype.type(2))


def _cum(pts: np.ndarray) -> np.ndarray:
    """Arc length (same units as ``pts``) at every vertex of polyline ``pts`` (k, 2)."""
    if len(pts) < 2:
        return np.zeros(1)
    d = pts[1:] - pts[:-1]
    dx, dy = d[:, 0], d[:, 1]
    out = np.empty(len(pts))
    out[0] = 0.0
    # add.accumulate is what cumsum runs, without its Python wrappers (called ~1000 times
    # per plan)
    _accumulate(_sqrt(dx * dx + dy * dy), out=out[1:])
    return out


_accumulate = np.add.accumulate
_sqrt = np.sqrt


def _segments(polys: list[np.ndarray]) -> dict:
    """All segments of the polylines as arrays, for nearest-edge look-ups in one go."""
    # an edge cut down to one point (an entrance or door at its very end) is a segment of
    # no length
    polys = [p if len(p) >= 2 else np.vstack([p, p]) for p in polys]
    a = np.vstack([p[:-1] for p in polys])
    z = np.vstack([p[1:] for p in polys])
    owner = np.concatenate([np.full(len(p) - 1, i) for i, p in enumerate(polys)])
    start = np.concatenate([_cum(p)[:-1] for p in polys])
    first = np.array([p[0] for p in polys]), np.array([p[1] for p in polys])
    last = np.array([p[-1] for p in polys]), np.array([p[-2] for p in polys])
    d = z - a
    # what every look-up needs and no door changes: segment vectors, squared lengths, the
    # end segments' directions
    ends = []
    for (e0, e1) in (first, last):
        dd = e1 - e0
        ends.append((e0, dd, np.maximum(np.hypot(dd[:, 0], dd[:, 1]), 1e-12)))
    return {"a": a, "z": z, "owner": owner, "start": start, "first": first, "last": last,
            "polys": polys, "d": d, "L2": (d ** 2).sum(axis=1), "ends": ends, "pref": {}}


def _nearest_edges(segs: dict, pts: Sequence[Point], corrs: Sequence[int], edge_space: dict,
                   edge_ids: list[str]) -> list[tuple]:
    """For every point of ``pts`` (a door centre) with its door's corridor space ``corrs``:
    ``(key, edge id, arc position, segment, foot)`` of the corridor edge nearest to it,
    edges of the door's own corridor space first; a door at a corner projects onto the end
    of one leg and into the other, and belongs to the leg it faces (so the distance it
    projects past an edge's end counts against that edge). One (points, segments) array."""
    if not len(pts):
        return []
    a, d, L2 = segs["a"], segs["d"], segs["L2"]
    p = np.asarray(pts, float)
    px, py = p[:, 0:1], p[:, 1:2]
    t = np.clip(((px - a[:, 0]) * d[:, 0] + (py - a[:, 1]) * d[:, 1]) / np.maximum(L2, 1e-12), 0, 1)
    fx, fy = a[:, 0] + d[:, 0] * t, a[:, 1] + d[:, 1] * t
    dist = np.hypot(fx - px, fy - py)
    beyond = np.zeros((len(p), len(edge_ids)))
    for (e0, dd, L) in segs["ends"]:
        beyond = np.maximum(beyond, -((px - e0[:, 0]) * dd[:, 0] + (py - e0[:, 1]) * dd[:, 1]) / L)
    for c in set(corrs):
        if c not in segs["pref"]:  # per corridor space, once
            segs["pref"][c] = np.array([0.0 if edge_space[e] == c else 1e9 for e in edge_ids])
    pref = np.stack([segs["pref"][c] for c in corrs])
    owner = segs["owner"]
    key = dist + beyond[:, owner] + pref[:, owner]
    out = []
    for j, i in enumerate(np.argmin(key, axis=1).tolist()):
        k = int(owner[i])
        at = float(segs["start"][i] + t[j, i] * math.sqrt(L2[i]))
        out.append((key[j, i], edge_ids[k], at, i, np.array([fx[j, i], fy[j, i]])))
    return out


def _beyond(pts: np.ndarray, p: Point) -> float:
    """How far (px) ``p`` projects past either end of polyline ``pts`` (0 if it does not)."""
    out = 0.0
    for a, b in ((pts[0], pts[1]), (pts[-1], pts[-2])):
        d = b - a
        L = math.hypot(*d)
        if L > 0:
            out = max(out, -((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1]) / L)
    return out


def _project(pts: np.ndarray, p: Point) -> tuple[float, float, int, np.ndarray]:
    """(distance, arc position, segment index, foot point) of ``p`` on polyline ``pts``."""
    if len(pts) < 2:
        pts = np.vstack([pts, pts])
    a = pts[:-1]
    d = pts[1:] - a
    L2 = (d ** 2).sum(axis=1)
    t = np.where(L2 > 0, ((p[0] - a[:, 0]) * d[:, 0] + (p[1] - a[:, 1]) * d[:, 1]) / np.maximum(L2, 1e-12), 0.0)
    t = np.clip(t, 0.0, 1.0)
    foot = a + d * t[:, None]
    dist = np.hypot(foot[:, 0] - p[0], foot[:, 1] - p[1])
    i = int(np.argmin(dist))
    cum = _cum(pts)
    return float(dist[i]), float(cum[i] + t[i] * math.sqrt(L2[i])), i, foot[i]


def _locate(pts: np.ndarray, s: float) -> tuple[int, np.ndarray]:
    """``(i, q)``: the point ``q`` at arc length ``s`` of polyline ``pts`` (clamped to its
    ends) and the index ``i`` of the segment ``pts[i] -> pts[i + 1]`` it lies on."""
    cum = _cum(pts)
    s = min(max(float(s), 0.0), float(cum[-1]))
    i = int(np.searchsorted(cum, s, side="right") - 1)
    i = min(max(i, 0), len(pts) - 2)
    seg = cum[i + 1] - cum[i]
    t = (s - cum[i]) / seg if seg > 0 else 0.0
    return i, pts[i] + (pts[i + 1] - pts[i]) * t


def _cut(pts: np.ndarray, s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Split polyline at arc length ``s``: (first part, second part, cut point)."""
    i, q = _locate(pts, s)
    first = np.vstack([pts[:i + 1], q[None]])
    second = np.vstack([q[None], pts[i + 1:]])
    return first, second, q


def _point_at(pts: np.ndarray, s: float) -> np.ndarray:
    """The point at arc length ``s`` of polyline ``pts`` (clamped to its ends): the cut
    point of :func:`_cut`, without building the two parts."""
    return _locate(pts, s)[1]


def _stations(total: float, step: float) -> np.ndarray:
    """Arc positions 0, step, 2 step, ... and the end ``total`` (once)."""
    s = np.arange(0.0, total, step)
    return np.append(s, total) if s.size == 0 or s[-1] < total else s


def _sample(image: np.ndarray, pts: np.ndarray, step: float = 0.5,
            cum: np.ndarray | None = None) -> np.ndarray:
    """Values of ``image`` along polyline ``pts`` every ``step`` pixels (nearest pixel);
    ``cum``: ``_cum(pts)`` if already computed."""
    pts = np.asarray(pts, float)
    h, w = image.shape[:2]
    x, y = _stations_xy(pts, step, cum)
    # round half up and clamp, without numpy's clip wrapper (called thousands of times)
    r = np.minimum(np.maximum((y + 0.5).astype(np.intp), 0), h - 1)
    c = np.minimum(np.maximum((x + 0.5).astype(np.intp), 0), w - 1)
    return image[r, c]


def _stations_xy(pts: np.ndarray, step: float, cum: np.ndarray | None = None):
    """``(x, y)`` of the points every ``step`` pixels along ``pts`` and its end."""
    if len(pts) == 1:
        return pts[:, 0], pts[:, 1]
    if cum is None:
        cum = _cum(pts)
    total = float(cum[-1])
    s = np.arange(0.0, total, step)
    if s.size == 0 or s[-1] < total:  # the stations and the end (_stations)
        s = np.concatenate((s, (total,)))
    return _interp(s, cum, pts[:, 0]), _interp(s, cum, pts[:, 1])


def _sample_many(image: np.ndarray, polys: list[np.ndarray], step: float,
                 cums: list[np.ndarray]) -> list[np.ndarray]:
    """:func:`_sample` of every polyline of ``polys`` (float (k, 2) arrays with their
    ``cums``), the pixel look-up done once for all."""
    if not polys:
        return []
    h, w = image.shape[:2]
    xy = [_stations_xy(p, step, c) for p, c in zip(polys, cums)]
    x = np.concatenate([a for a, _ in xy])
    y = np.concatenate([b for _, b in xy])
    r = np.minimum(np.maximum((y + 0.5).astype(np.intp), 0), h - 1)
    c = np.minimum(np.maximum((x + 0.5).astype(np.intp), 0), w - 1)
    vals = image[r, c]
    return np.split(vals, np.cumsum([len(a) for a, _ in xy])[:-1])


_interp = np.interp


def _line_intersection(p0, d0, p1, d1) -> np.ndarray | None:
    m = np.array([[d0[0], -d1[0]], [d0[1], -d1[1]]], float)
    if abs(np.linalg.det(m)) < 1e-6:
        return None
    t = np.linalg.solve(m, np.asarray(p1, float) - np.asarray(p0, float))
    return np.asarray(p0, float) + t[0] * np.asarray(d0, float)


# ------------------------------------------------------------------------------------------

class _Builder:
    """Accumulates nodes and edges (pixel polylines) before they become model records."""

    def __init__(self, scale: Scale, clearance_px: np.ndarray, free: np.ndarray,
                 labels: np.ndarray, space_ids: dict[int, str]):
        self.scale = scale
        self.s = scale.m_per_px
        self.clear = clearance_px
        self.free = free
        self.labels = labels
        self.space_ids = space_ids
        self.nodes: dict[str, dict] = {}
        self.edges: dict[str, dict] = {}
        #: clearance (px) sampled every pixel along each final edge (set by _finish)
        self.edge_clear: dict[str, np.ndarray] = {}
        self._n = 0
        self._e = 0

    def node(self, kind: str, px, name=None, space=None) -> str:
        self._n += 1
        nid = f"N{self._n}"
        self.nodes[nid] = {"kind": kind, "px": (float(px[0]), float(px[1])), "name": name, "space": space}
        return nid

    def edge(self, u: str, v: str, pts: np.ndarray, kind: str = "corridor",
             eid: str | None = None, tags=frozenset()) -> str:
        if eid is None:
            self._e += 1
            eid = f"E{self._e}"
        pts = np.asarray(pts, float)
        pts[0] = self.nodes[u]["px"]
        pts[-1] = self.nodes[v]["px"]
        if len(pts) > 2:  # no repeated vertices
            dp = pts[1:] - pts[:-1]
            step = np.hypot(dp[:, 0], dp[:, 1]) > 1e-9
            if step.all():  # the common case: the same vertices, in a new array
                pts = pts.copy()
            else:
                pts = np.vstack([pts[:1], pts[1:][step]]) if step.any() else pts[[0, -1]]
            if len(pts) == 1:
                pts = np.vstack([pts, pts])
            pts[-1] = self.nodes[v]["px"]
        # cap_u / cap_v: length (px) of an end-wall cap at that end, left out of clearance
        self.edges[eid] = {"u": u, "v": v, "pts": pts, "kind": kind, "cap_u": 0.0, "cap_v": 0.0,
                           "tags": tags}
        return eid

    def incident(self) -> dict[str, list[str]]:
        inc: dict[str, list[str]] = {n: [] for n in self.nodes}
        for eid, e in self.edges.items():
            inc[e["u"]].append(eid)
            inc[e["v"]].append(eid)
        return inc

    def split(self, eid: str, cuts: list[tuple[float, str]]) -> list[str]:
        """Split edge ``eid`` at arc lengths ``cuts`` [(s, node id)], in order; the first
        piece keeps ``eid``. Returns the piece ids in order u -> v."""
        e = self.edges[eid]
        pts = e["pts"]
        total = _cum(pts)[-1]
        pieces = []
        prev_node, prev_s, rest = e["u"], 0.0, pts
        for s, nid in sorted(cuts):
            first, rest, _ = _cut(rest, s - prev_s)
            pieces.append((prev_node, nid, first))
            prev_node, prev_s = nid, s
        pieces.append((prev_node, e["v"], rest))
        ids = []
        for k, (u, v, p) in enumerate(pieces):
            ids.append(self.edge(u, v, p, e["kind"], eid if k == 0 else None, e["tags"]))
        # the wall caps stay with the pieces at their ends
        self.edges[ids[0]]["cap_u"] = e["cap_u"]
        self.edges[ids[-1]]["cap_v"] = e["cap_v"]
        _ = total
        return ids

    def clearance_at(self, p) -> float:
        h, w = self.clear.shape
        r = min(max(int(round(p[1])), 0), h - 1)
        c = min(max(int(round(p[0])), 0), w - 1)
        return float(self.clear[r, c])

    def space_of_edge(self, pts: np.ndarray) -> int:
        lab = _sample(self.labels, pts, 1.0)
        lab = lab[lab > 0]
        return int(np.bincount(lab).argmax()) if lab.size else 0


def _fit_line(p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    m = p.mean(axis=0)
    _, _, vt = np.linalg.svd(p - m, full_matrices=False)
    return m, vt[0]


def refine_junctions(branches, node_px: np.ndarray, node_degree: np.ndarray,
                     clearance_px: np.ndarray, free: np.ndarray):
    """Move each junction to where its branches' straight stretches meet (least squares
    over lines fitted to each branch from 1.5 to 3.5 clearances out), and let the branches
    run straight into it. The medial axis itself bends into the wider crossing area (a
    T's centre lines meet a quarter width off the crossing), which this undoes. A move
    is kept only when short (< 1.5 clearances) and free of walls."""
    node_px = np.asarray(node_px, float).copy()
    branches = [(np.asarray(p, float).copy(), u, v) for p, u, v in branches]
    h, w = clearance_px.shape
    for j in np.flatnonzero(np.asarray(node_degree) >= 3):
        pj = node_px[j]
        cj = float(clearance_px[min(max(int(round(pj[1])), 0), h - 1), min(max(int(round(pj[0])), 0), w - 1)])
        if cj < 2.0:
            continue
        lines, ends = [], []
        for bi, (p, u, v) in enumerate(branches):
            for end in ("u", "v"):
                if (u if end == "u" else v) != j:
                    continue
                q = p if end == "u" else p[::-1]
                cum = _cum(q)
                a0, a1 = 1.5 * cj, 3.5 * cj
                ends.append((bi, end))
                if cum[-1] < a1:
                    continue
                sel = q[(cum >= a0) & (cum <= a1)]
                if len(sel) >= 3:
                    lines.append(_fit_line(sel))
        if len(lines) < 2:
            continue
        A = np.zeros((2, 2))
        rhs = np.zeros(2)
        for m, d in lines:
            P = np.eye(2) - np.outer(d, d)
            A += P
            rhs += P @ m
        if abs(np.linalg.det(A)) < 1e-3:
            continue
        x = np.linalg.solve(A, rhs)
        if np.hypot(*(x - pj)) > 1.5 * cj:
            continue
        new = []
        ok = True
        for bi, end in ends:
            p, u, v = branches[bi]
            q = p if end == "u" else p[::-1]
            far = np.hypot(q[:, 0] - x[0], q[:, 1] - x[1]) >= cj
            far[-1] = True
            k = int(np.argmax(far))
            q2 = np.vstack([x[None], q[k:]])
            if not _sample(free, q2[:2]).all():
                ok = False
                break
            new.append((bi, end, q2))
        if not ok:
            continue
        node_px[j] = x
        for bi, end, q2 in new:
            p, u, v = branches[bi]
            if u == v == j:
                continue
            branches[bi] = (q2 if end == "u" else q2[::-1], u, v)
    return branches, node_px


def _drop_doorway_spurs(branches, node_px, node_degree, doors, s, clearance_px):
    """Drop a branch from a junction to a dead end that ends in a doorway (the corridor's
    space reaching into a door opening): the doorway is reached through its door node on
    the corridor's own line, not by a side corridor. Returns the branches and the node
    degrees recounted."""
    if not doors or not branches:
        return branches, node_degree
    centres = np.array([d.centre_px for d in doors], float)
    reach = np.array([max(d.width_m, 0.6) / s for d in doors], float)
    h, w = clearance_px.shape
    keep = []
    for p, u, v in branches:
        du, dv = node_degree[u], node_degree[v]
        if (du <= 1) != (dv <= 1) and max(du, dv) >= 3:
            tip = np.asarray(node_px[u if du <= 1 else v], float)
            j = np.asarray(node_px[v if du <= 1 else u], float)
            cj = float(clearance_px[min(max(int(round(j[1])), 0), h - 1), min(max(int(round(j[0])), 0), w - 1)])
            near = np.hypot(centres[:, 0] - tip[0], centres[:, 1] - tip[1]) <= reach
            if near.any() and _cum(np.asarray(p, float))[-1] <= 4.0 * max(cj, 1.0):
                continue
        keep.append((p, u, v))
    if len(keep) == len(branches):
        return branches, node_degree
    deg = np.zeros(len(node_degree), int)
    for _, u, v in keep:
        deg[u] += 1
        deg[v] += 1
    return keep, deg


def merge_two_way(branches, node_degree) -> list:
    """Join the two branches at every node of degree 2 (a cluster left by spur pruning, or
    a cut on a loop) into one, so corners are looked for along whole corridors. A loop
    keeps one node."""
    br = [(np.asarray(p, float), int(u), int(v)) for p, u, v in branches]
    alive = [True] * len(br)
    ends: dict[int, list[int]] = {}
    for i, (_, u, v) in enumerate(br):
        ends.setdefault(u, []).append(i)
        ends.setdefault(v, []).append(i)
    for n, deg in enumerate(node_degree):
        if deg != 2:
            continue
        inc = [i for i in ends.get(n, []) if alive[i]]
        if len(inc) != 2 or inc[0] == inc[1]:
            continue
        i, j = inc
        pi, ui, vi = br[i]
        pj, uj, vj = br[j]
        a = pi if vi == n else pi[::-1]          # ... -> n
        a_start = ui if vi == n else vi
        b_ = pj if uj == n else pj[::-1]          # n -> ...
        b_end = vj if uj == n else uj
        if a_start == n or b_end == n:
            continue
        merged = (np.vstack([a, b_[1:]]), a_start, b_end)
        br[i] = merged
        alive[j] = False
        for x in (a_start, b_end):
            lst = ends.setdefault(x, [])
            if j in lst:
                lst[lst.index(j)] = i
        ends[n] = []
    return [b for b, ok in zip(br, alive) if ok]


def build_topology(branches: Sequence[tuple[np.ndarray, int, int]], node_px: np.ndarray,
                   node_degree: np.ndarray, *, scale: Scale, clearance_px: np.ndarray,
                   free: np.ndarray, labels: np.ndarray, space_ids: dict[int, str],
                   corridor_labels: set[int], doors: Sequence[DoorIn], rooms: Sequence[RoomIn],
                   entrances: Sequence[tuple[str, str, Point]] = (), robot_radius_m: float = 0.0,
                   turn_tolerance: float = 0.5, min_turn_deg: float = 15.0,
                   straight_deg: float = 35.0, min_piece_m: float = 1.0,
                   boxes: list | None = None) -> Topology:
    """Build the model graph (see module doc).

    ``branches``: ``(polyline px (k, 2) float from node u to node v, u, v)`` in full-resolution
    pixels; ``node_px`` (n, 2); ``node_degree`` (n,). ``clearance_px``: free-space distance
    transform (px); ``free``: bool free mask (walls False); ``labels``: int32 space labels;
    ``space_ids``: label -> space id; ``corridor_labels``: labels of corridor spaces.
    ``entrances``: ``(entrance id, name, px)``. ``robot_radius_m``: doorways narrower than
    the robot get no edge. ``turn_tolerance``: Douglas-Peucker tolerance in corridor
    half-widths; ``min_turn_deg``: smallest heading change that is a turning;
    ``straight_deg``: largest bend that continues a corridor run through a junction;
    ``min_piece_m``: isolated centre-line stubs shorter than this are dropped. ``boxes``:
    ``scipy.ndimage.find_objects(labels)`` if already computed.
    """
    b = _Builder(scale, clearance_px, free, labels, space_ids)
    s = scale.m_per_px
    if boxes is None:  # bounding box of every space, for routes inside rooms
        from scipy import ndimage as ndi
        boxes = ndi.find_objects(labels)
    branches, node_degree = _drop_doorway_spurs(branches, node_px, node_degree, doors, s, clearance_px)
    branches = merge_two_way(branches, node_degree)
    # a lone stub (dead end to dead end, shorter than min_piece_m) is a scrap of corridor
    # space cut off by rooms, not a corridor
    branches = [(p, u, v) for p, u, v in branches
                if not (node_degree[u] <= 1 and node_degree[v] <= 1 and u != v
                        and _cum(np.asarray(p, float))[-1] * s < min_piece_m)]
    branches, node_px = refine_junctions(branches, node_px, node_degree, clearance_px, free)
    used = {u for _, u, _ in branches} | {v for _, _, v in branches}
    sk_node: dict[int, str] = {}
    for i, deg in enumerate(node_degree):
        if i not in used:
            continue
        kind = "junction" if deg >= 3 else ("dead_end" if deg <= 1 else "waypoint")
        sk_node[i] = b.node(kind, node_px[i])

    turning_info: dict[str, float] = {}
    r_px = robot_radius_m / s
    for pts, u, v in branches:
        pts = np.asarray(pts, float)
        nu, nv = sk_node[u], sk_node[v]
        cl = _sample(clearance_px, pts, 1.0)
        half = _median(cl) if cl.size else 1.0
        # --- the centre line as straight stretches: Douglas-Peucker at a tolerance tied to
        # the corridor's half width, so pixel zig-zag, scan noise and the dents of door
        # openings vanish; tighter if straightening would cut closer to a wall than the
        # robot may go
        # the last half width before a dead end follows the end's shape (an opening, a
        # door by the end wall), not the corridor's line: the cap below replaces it
        for end in ("v", "u"):
            nid = nv if end == "v" else nu
            if b.nodes[nid]["kind"] != "dead_end" or u == v or len(pts) < 3:
                continue
            q = pts if end == "v" else pts[::-1]
            cq = _cum(q)
            if cq[-1] > 3.0 * half:
                q = q[cq <= cq[-1] - half]
                pts = q if end == "v" else q[::-1]
        floor_cl = min(float(cl.min()) if cl.size else 0.0, r_px + 0.5) - 0.5
        keep = np.arange(len(pts))
        for tol in (max(1.0, turn_tolerance * half), max(1.0, 0.25 * half), 0.0):
            keep = simplify(pts, tol) if tol > 0 else np.arange(len(pts))
            ps = pts[keep]
            if tol == 0.0 or float(_sample(clearance_px, ps, 0.5).min()) >= floor_cl:
                break
        raw = pts
        # --- a dead end's last stretch bent off the corridor's line (the medial axis tip
        # drawn toward a door or an opening near the end wall) is not a corner: drop it,
        # the cap below continues the corridor's line to the wall
        for end in ("v", "u"):
            nid = nv if end == "v" else nu
            if b.nodes[nid]["kind"] != "dead_end" or u == v:
                continue
            k = keep if end == "v" else keep[::-1]
            while len(k) >= 3:
                q = raw[k[-3:]]
                last = math.hypot(*(q[2] - q[1]))
                d0, d1 = q[1] - q[0], q[2] - q[1]
                ang = abs(math.degrees(math.atan2(d0[0] * d1[1] - d0[1] * d1[0], d0 @ d1)))
                if last < 3.0 * half and ang >= min_turn_deg:
                    k = k[:-1]
                else:
                    break
            keep = k if end == "v" else k[::-1]
        corner_pts = _corners(raw, keep, half, min_turn_deg)
        # the straight stretches run into each corner point (its simplified vertices, on
        # the medial axis' rounded corner, are replaced by it)
        vs = [raw[k] for k in keep]
        for p_, _, g0, g1 in reversed(corner_pts):
            vs[g0:g1 + 1] = [np.asarray(p_, float)]
        pts = np.asarray(vs, float)
        # --- dead-end caps: extend to the end wall
        caps = {"u": 0.0, "v": 0.0}
        for end in ("v", "u"):
            nid = nv if end == "v" else nu
            if b.nodes[nid]["kind"] != "dead_end" or (u == v):
                continue
            ext = _extend_to_wall(pts if end == "v" else pts[::-1], free, clearance_px)
            if ext is None:
                continue
            if end == "v":
                pts = np.vstack([pts, ext[None]])
            else:
                pts = np.vstack([ext[None], pts])
            b.nodes[nid]["px"] = (float(ext[0]), float(ext[1]))
            caps[end] = float(np.hypot(*(ext - (pts[-2] if end == "v" else pts[1]))))
        # --- turnings: corners of the straightened line, cut at their foot on it
        cuts = []
        for px, ang, _, _ in corner_pts:
            _, s_at, _, _ = _project(pts, (float(px[0]), float(px[1])))
            tid = b.node("turning", px)
            turning_info[tid] = ang
            cuts.append((s_at, tid))
        eid = b.edge(nu, nv, pts)
        b.edges[eid]["cap_u"], b.edges[eid]["cap_v"] = caps["u"], caps["v"]
        if cuts:
            # cut at the corner's foot on the centre line; the turning node itself sits
            # where the straight stretches intersect (the corridor's corner)
            b.split(eid, cuts)

    # --- doors
    inc = b.incident()
    corridor_edges = [eid for eid, e in b.edges.items() if e["kind"] == "corridor"]
    edge_space = {eid: b.space_of_edge(b.edges[eid]["pts"]) for eid in corridor_edges}
    door_recs: list[dict] = []
    per_edge: dict[str, list] = {}
    segs = _segments([b.edges[eid]["pts"] for eid in corridor_edges]) if corridor_edges else None
    door_corr = [next((x for x in d.labels if x in corridor_labels), None) for d in doors]
    on_corr = [k for k, c in enumerate(door_corr) if c is not None] if segs is not None else []
    nearest = dict(zip(on_corr, _nearest_edges(segs, [doors[k].centre_px for k in on_corr],
                                               [door_corr[k] for k in on_corr], edge_space,
                                               corridor_edges))) if on_corr else {}
    for k, d in enumerate(doors):
        did = f"D{k + 1}"
        rec = {"id": did, "door": d, "corr": door_corr[k], "node": None,
               "edge": None, "offset": None, "side": None}
        if k in nearest:
            _, eid, at, seg, foot = nearest[k]
            pts = b.edges[eid]["pts"]
            # the walking direction at the foot, over a few pixels (robust to
            # repeated or very short segments)
            total = _cum(pts)[-1]
            a0 = _point_at(pts, max(0.0, at - 3.0))
            a1 = _point_at(pts, min(total, at + 3.0))
            side = side_of(tuple(a0), tuple(a1), d.centre_px)
            rec.update(edge=eid, offset=at, side=side, foot=foot)
            per_edge.setdefault(eid, []).append(rec)
        door_recs.append(rec)
    for eid, recs in per_edge.items():
        cuts = []
        total = _cum(b.edges[eid]["pts"])[-1]
        for rec in recs:
            # keep a door node off the edge's end nodes (a door at a dead end stays inside)
            at = min(max(rec["offset"], 1e-3), total - 1e-3)
            nid = b.node("door", rec["foot"], rec["door"].name,
                         space_ids.get(edge_space[eid]))
            rec["node"] = nid
            cuts.append((at, nid))
        b.split(eid, cuts)
    # doors between rooms (or with no corridor edge): a node at the door centre
    for rec in door_recs:
        if rec["node"] is None:
            d = rec["door"]
            sp = space_ids.get(d.labels[0])
            rec["node"] = b.node("door", d.centre_px, d.name, sp)

    # --- rooms and doorway edges
    room_node: dict[int, str] = {}
    for r in rooms:
        room_node[r.label] = b.node("room", r.label_px, r.name, r.space_id)
    r_px = robot_radius_m / s
    links = []  # (door record, room label): the doorway edges to make, in order
    for rec in door_recs:
        d = rec["door"]
        if d.width_m / 2 < robot_radius_m:
            continue
        for lab in d.labels:
            if lab in room_node and lab != rec["corr"]:
                links.append((rec, lab))
            if d.labels[0] == d.labels[1]:
                break
    # is the straight line door centre -> room node free? all links in one look-up
    lines = [np.array([rec["door"].centre_px, b.nodes[room_node[lab]]["px"]], float) for rec, lab in links]
    clear_line = [bool(v.all()) for v in _sample_many(free, lines, 0.5, [_cum(q) for q in lines])]
    for (rec, lab), straight_ok in zip(links, clear_line):
        d, dn = rec["door"], rec["node"]
        pts = _doorway_path(b.nodes[dn]["px"], d.centre_px, b.nodes[room_node[lab]]["px"],
                            free, labels, lab, clearance_px, r_px, boxes, straight_ok,
                            node_label=rec["corr"])
        if pts is not None:
            b.edge(dn, room_node[lab], pts, kind="doorway", tags=d.tags)

    # --- entrances
    ent_nodes: dict[str, str] = {}
    for ent_id, name, px in entrances:
        lab = _label_near(labels, px)
        if lab in room_node and lab not in corridor_labels:
            nid = b.node("entrance", px, name, space_ids.get(lab))
            pts = _doorway_path(px, px, b.nodes[room_node[lab]]["px"], free, labels, lab, clearance_px,
                                0.0, boxes)
            if pts is not None:
                b.edge(nid, room_node[lab], pts, kind="room")
            ent_nodes[ent_id] = nid
            continue
        # the nearest corridor centre line of the place's own space: never one behind a
        # wall (a named spot in a hall must not snap to the corridor next door)
        # and of those the nearest seen from the place in a straight free line (a spot
        # behind a lift shaft joins the corridor it can walk to, not the one behind the shaft)
        cands = []
        for eid, e in b.edges.items():
            if e["kind"] != "corridor" or (lab and b.space_of_edge(e["pts"]) != lab):
                continue
            dist, at, seg, foot = _project(e["pts"], px)
            cands.append((dist, eid, at, foot))
        if not cands:
            continue
        cands.sort(key=lambda c: c[0])
        spurs = [np.array([c[3], px], float) for c in cands[:12]]
        seen = _sample_many(free, spurs, 0.5, [_cum(q) for q in spurs])
        best = next((c for c, ok in zip(cands, seen) if bool(ok.all())), cands[0])
        dist, eid, at, foot = best
        e = b.edges[eid]
        total = _cum(e["pts"])[-1]
        # an entrance at a corridor's dead end (an opening in the end wall): the centre
        # line stops at the entrance, the stub beyond it (into the opening) is dropped
        reach = max(1.0 / s, 2.0 * b.clearance_at(foot))
        # a place at the wall (an opening in the end wall) is where the dead end stops; a
        # spot out in a hall keeps its own position (on a spur, below)
        at_wall = dist * s <= PLACE_SPUR_M or b.clearance_at(px) * s <= PLACE_SPUR_M
        done = False
        for end, to_end in (("u", at), ("v", total - at)) if at_wall else ():
            nd = e[end]
            # a dead end another place took already stays that place's: two names, two nodes
            if b.nodes[nd]["kind"] in ("dead_end", "waypoint") and to_end <= reach:
                first, second, q = _cut(e["pts"], at)
                e["pts"] = second if end == "u" else first
                b.nodes[nd].update(kind="entrance", name=name, px=(float(q[0]), float(q[1])))
                # what is left of the end-wall cap stays out of the clearance: an entrance
                # drawn at the end wall is where one comes in, not a place to pass by it
                e["cap_" + end] = max(0.0, e["cap_" + end] - to_end)
                ent_nodes[ent_id] = nd
                done = True
                break
        if done:
            continue
        sid = space_ids.get(b.space_of_edge(b.edges[eid]["pts"]))
        spur = np.array([foot, px], float)
        if dist * s > PLACE_SPUR_M:
            # a place off the centre line (a charger by the wall, a spot in a hall) stays
            # where it is, joined to the centre line by a spur through free space
            if not bool(_sample_many(free, [spur], 0.5, [_cum(spur)])[0].all()):
                # no straight line: walk round what is in the way, inside the space
                spur = _doorway_path(foot, foot, px, free, labels, lab, clearance_px, 0.0, boxes)
            if spur is not None:
                fork = b.node("junction", foot, None, sid)
                b.split(eid, [(min(max(at, 1e-3), total - 1e-3), fork)])
                nid = b.node("entrance", px, name, sid)
                b.edge(fork, nid, spur, kind="room")
                ent_nodes[ent_id] = nid
            continue
        nid = b.node("entrance", foot, name, sid)
        b.split(eid, [(min(max(at, 1e-3), total - 1e-3), nid)])
        ent_nodes[ent_id] = nid

    return _finish(b, door_recs, room_node, ent_nodes, turning_info, corridor_labels,
                   straight_deg, robot_radius_m)


#: A place farther than this from the corridor centre line keeps its own position, joined
#: by a spur: about an arm's length, less than any place worth telling apart.
PLACE_SPUR_M = 0.5


def _corners(raw: np.ndarray, keep: np.ndarray, half: float, min_turn_deg: float):
    """Corners of the simplified polyline ``raw[keep]``: [(corner px, angle, first, last)]
    with first..last the simplified vertices the corner replaces. Simplified
    vertices within a corridor width of each other are one corner. The corner point is
    where lines fitted to the raw centre line before and after it intersect (away from the
    rounded medial axis at the corner itself)."""
    if len(keep) < 3:
        return []
    cum = _cum(raw)
    v = raw[keep]
    sv = cum[keep]
    merge = 2.0 * max(half, 1.0)
    groups: list[list[int]] = []
    for i in range(1, len(keep) - 1):
        if groups and sv[i] - sv[groups[-1][-1]] < merge:
            groups[-1].append(i)
        else:
            groups.append([i])
    out = []
    for g in groups:
        a, z = g[0] - 1, g[-1] + 1
        d0 = v[g[0]] - v[a]
        d1 = v[z] - v[g[-1]]
        ang = math.degrees(math.atan2(d0[0] * d1[1] - d0[1] * d1[0], d0[0] * d1[0] + d0[1] * d1[1]))
        if abs(ang) < min_turn_deg:
            continue
        lines = []
        for lo, hi, d in ((sv[a], sv[g[0]] - 1.5 * half, d0), (sv[g[-1]] + 1.5 * half, sv[z], d1)):
            sel = raw[(cum >= lo) & (cum <= hi)]
            if len(sel) >= 3 and hi - lo >= 2.0:
                lines.append(_fit_line(sel))
            else:
                lines.append((v[a] if d is d0 else v[z], d / max(np.hypot(*d), 1e-9)))
        p = _line_intersection(lines[0][0], lines[0][1], lines[1][0], lines[1][1])
        mid = _point_at(raw, 0.5 * (sv[g[0]] + sv[g[-1]]))
        if p is None or np.hypot(*(p - mid)) > 2.0 * max(half, 1.0):
            p = mid
        out.append((p, ang, g[0], g[-1]))
    return out


def _extend_to_wall(pts: np.ndarray, free: np.ndarray, clear: np.ndarray) -> np.ndarray | None:
    """The point where the polyline's last heading meets the wall (half a pixel short), at
    most 2.5 clearances away; None if the tip is not a clean dead end."""
    tip = pts[-1]
    h, w = free.shape
    c_tip = float(clear[min(max(int(round(tip[1])), 0), h - 1), min(max(int(round(tip[0])), 0), w - 1)])
    if c_tip <= 1.0:
        return None
    cum = _cum(pts)
    # heading of the last straight stretch (the line is already simplified)
    back = pts[-2] if len(pts) >= 2 and cum[-1] - cum[-2] >= c_tip else \
        _point_at(pts, max(0.0, cum[-1] - max(4.0, 3.0 * c_tip)))
    d = tip - back
    n = math.hypot(*d)
    if n < 1e-6:
        return None
    d = d / n
    steps = np.arange(0.5, 2.5 * c_tip + 0.5, 0.5)
    q = tip[None] + steps[:, None] * d[None]
    r = np.rint(q[:, 1]).astype(int)
    c = np.rint(q[:, 0]).astype(int)
    inside = (r >= 0) & (r < h) & (c >= 0) & (c < w)
    ok = np.zeros(len(q), bool)
    ok[inside] = free[r[inside], c[inside]]
    bad = np.flatnonzero(~ok)
    last = (bad[0] if bad.size else len(q)) - 1
    if last < 0:
        return None
    return q[last]


def _label_near(labels: np.ndarray, px: Point, reach: int = 10) -> int:
    h, w = labels.shape
    r, c = int(round(px[1])), int(round(px[0]))
    r0, r1, c0, c1 = max(0, r - reach), min(h, r + reach + 1), max(0, c - reach), min(w, c + reach + 1)
    if r0 >= r1 or c0 >= c1:
        return 0
    win = labels[r0:r1, c0:c1]
    rr, cc = np.nonzero(win)
    if rr.size == 0:
        return 0
    k = int(np.argmin((rr + r0 - r) ** 2 + (cc + c0 - c) ** 2))
    return int(win[rr[k], cc[k]])


def _doorway_path(node_px: Point, door_px: Point, room_px: Point, free: np.ndarray,
                  labels: np.ndarray, room_label: int, clear: np.ndarray, r_px: float,
                  boxes=None, straight_ok: bool | None = None,
                  node_label: int | None = None) -> np.ndarray | None:
    """Polyline door node -> door centre -> room node inside free space; when the straight
    line from the door into the room is blocked, a clearance-weighted shortest path over
    the room's pixels (scipy Dijkstra on the room's bounding box). ``straight_ok``:
    whether that straight line is free, if already known. The stretch from the door node
    (on the centre line of space ``node_label``) to the door goes round a wall end in the
    way the same way (a door far from its hall's centre line sees it past a jamb)."""
    head = np.array([node_px, door_px], float)
    if np.hypot(*(head[1] - head[0])) < 1e-6:
        head = head[:1]
    elif node_label and not bool(_sample(free, head).all()):
        around = _room_route(node_px, door_px, free, labels, node_label, clear, boxes)
        if around is None:
            return None
        head = around
    straight = np.array([door_px, room_px], float)
    if straight_ok is None:
        straight_ok = bool(_sample(free, straight).all())
    if straight_ok:
        return np.vstack([head, straight[1:]])
    path = _room_route(door_px, room_px, free, labels, room_label, clear, boxes)
    if path is None:
        return None
    return np.vstack([head, path[1:]])


def _room_route(a: Point, z: Point, free: np.ndarray, labels: np.ndarray, lab: int,
                clear: np.ndarray, boxes=None) -> np.ndarray | None:
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import dijkstra

    if boxes is not None and lab - 1 < len(boxes) and boxes[lab - 1] is not None:
        sl = boxes[lab - 1]
        rr, cc = np.nonzero(labels[sl] == lab)
        rr, cc = rr + sl[0].start, cc + sl[1].start
    else:
        rr, cc = np.nonzero(labels == lab)
    if rr.size == 0:
        return None
    r0, r1 = min(rr.min(), int(a[1]), int(z[1])) - 2, max(rr.max(), int(a[1]), int(z[1])) + 3
    c0, c1 = min(cc.min(), int(a[0]), int(z[0])) - 2, max(cc.max(), int(a[0]), int(z[0])) + 3
    h, w = free.shape
    r0, c0, r1, c1 = max(r0, 0), max(c0, 0), min(r1, h), min(c1, w)
    # coarse grid so a big room stays cheap
    f = max(1, int(math.ceil(math.sqrt((r1 - r0) * (c1 - c0) / 10000.0))))
    sub_free = free[r0:r1:f, c0:c1:f]
    sub_cl = clear[r0:r1:f, c0:c1:f]
    H, W = sub_free.shape
    idx = np.arange(H * W).reshape(H, W)
    ia, ib, wt = [], [], []
    for dr, dc in ((0, 1), (1, 0), (1, 1), (1, -1)):
        a_ = idx[max(0, -dr):H - max(0, dr), max(0, -dc):W - max(0, dc)]
        b_ = idx[max(0, dr):, max(0, dc):][:a_.shape[0], :a_.shape[1]] if dc >= 0 else \
            idx[dr:, :W + dc][:a_.shape[0], :a_.shape[1]]
        if dc < 0:
            a_ = idx[:H - dr, -dc:]
            b_ = idx[dr:, :W + dc]
        ok = sub_free.ravel()[a_.ravel()] & sub_free.ravel()[b_.ravel()]
        L = math.hypot(dr, dc)
        cl = np.minimum(sub_cl.ravel()[a_.ravel()], sub_cl.ravel()[b_.ravel()])
        ia.append(a_.ravel()[ok])
        ib.append(b_.ravel()[ok])
        wt.append(L * (1.0 + 4.0 / np.maximum(cl[ok], 0.5)))
    ia, ib, wt = np.concatenate(ia), np.concatenate(ib), np.concatenate(wt)
    g = coo_matrix((wt, (ia, ib)), shape=(H * W, H * W)).tocsr()

    def cell(p):
        r = min(max(int(round((p[1] - r0) / f)), 0), H - 1)
        c = min(max(int(round((p[0] - c0) / f)), 0), W - 1)
        return r * W + c

    s_, t_ = cell(a), cell(z)
    dist, pred = dijkstra(g, directed=False, indices=s_, return_predecessors=True)
    if not np.isfinite(dist[t_]):
        return None
    seq = [t_]
    while seq[-1] != s_:
        seq.append(int(pred[seq[-1]]))
    seq = np.array(seq[::-1])
    pts = np.stack([seq % W * f + c0, seq // W * f + r0], axis=1).astype(float)
    pts = np.vstack([np.asarray(a, float)[None], pts, np.asarray(z, float)[None]])
    keep = simplify(pts, 0.5)
    out = pts[keep]
    return out if _sample(free, out).all() else pts


def _finish(b: _Builder, door_recs, room_node, ent_nodes, turning_info, corridor_labels,
            straight_deg, robot_radius_m) -> Topology:
    sc, s = b.scale, b.s
    top = Topology()
    h, w = b.labels.shape
    for nid, n in b.nodes.items():
        cl = max(0.0, (b.clearance_at(n["px"]) - 0.5) * s)
        space = n["space"]
        if space is None:  # the space the node lies in
            r = min(max(int(round(n["px"][1])), 0), h - 1)
            c = min(max(int(round(n["px"][0])), 0), w - 1)
            space = b.space_ids.get(int(b.labels[r, c]))
        top.nodes[nid] = Node(nid, n["kind"], n["px"], sc.to_m(n["px"]), cl, n["name"], space)
    # every edge's clearance sampled in one look-up; the corridor runs' widths reuse it
    eids = list(b.edges)
    cums = [_cum(b.edges[eid]["pts"]) for eid in eids]
    b.edge_clear = dict(zip(eids, _sample_many(b.clear, [b.edges[eid]["pts"] for eid in eids],
                                               1.0, cums)))
    for eid, cum in zip(eids, cums):
        e = b.edges[eid]
        pts = e["pts"]
        cl = b.edge_clear[eid]
        if e["cap_u"] or e["cap_v"]:
            # leave the end-wall caps out of the edge's clearance
            total = cum[-1]
            ss = _stations(float(total), 1.0)
            inner = cl[(ss >= e["cap_u"] - 1e-6) & (ss <= total - e["cap_v"] + 1e-6)]
            # an edge that is all cap (a door right at a dead end): its open end counts
            cl = inner if inner.size else cl[:1] if e["cap_v"] else cl[-1:]
        min_cl = max(0.0, (float(cl.min()) - 0.5) * s) if cl.size else 0.0
        length = float(cum[-1]) * s
        top.edges[eid] = Edge(eid, e["u"], e["v"], length, min_cl,
                              tuple(map(tuple, np.asarray(pts, float).tolist())), e["kind"],
                              None, frozenset(e["tags"]))
    inc: dict[str, list[str]] = {n: [] for n in top.nodes}
    for eid, e in top.edges.items():
        inc[e.u].append(eid)
        inc[e.v].append(eid)
    # junctions: degree over corridor edges
    for nid, n in top.nodes.items():
        if n.kind == "junction":
            deg = sum(1 for e in inc[nid] if top.edges[e].kind == "corridor")
            top.junctions[nid] = Junction(nid, deg)
    # turnings: walking in along the edge that ends at the node, out along the one that starts
    for tid, ang in turning_info.items():
        ins = [e for e in inc[tid] if top.edges[e].v == tid and top.edges[e].kind == "corridor"]
        outs = [e for e in inc[tid] if top.edges[e].u == tid and top.edges[e].kind == "corridor"]
        if ins and outs:
            a, z = top.edges[ins[0]].u, top.edges[outs[0]].v
            top.turnings[tid] = Turning(tid, round(float(ang), 2), (a, z))
    # doors
    for rec in door_recs:
        d = rec["door"]
        sp = [b.space_ids.get(x) for x in d.labels]
        if rec["corr"] is not None and d.labels[0] != rec["corr"]:
            sp = sp[::-1]
        off = rec["offset"] * s if rec["offset"] is not None else None
        top.doors[rec["id"]] = Door(rec["id"], d.centre_px, sc.to_m(d.centre_px), float(d.width_m),
                                    (sp[0], sp[1]), rec["node"], rec["edge"], off, rec["side"],
                                    d.name, frozenset(d.tags))
    top.room_nodes = room_node
    top.entrance_nodes = ent_nodes
    _corridor_runs(top, b, corridor_labels, straight_deg)
    return top


def _heading(pts: tuple, at_start: bool, reach: float) -> np.ndarray:
    """Unit heading leaving the polyline's start (or arriving at its end), averaged over
    ``reach`` pixels."""
    p = np.asarray(pts, float)
    if not at_start:
        p = p[::-1]
    cum = _cum(p)
    q = _point_at(p, min(reach, cum[-1]))
    d = q - p[0]
    n = math.hypot(*d)
    return d / n if n > 0 else np.array([1.0, 0.0])


def _corridor_runs(top: Topology, b: _Builder, corridor_labels, straight_deg) -> None:
    """Chain corridor edges into corridor runs and set ``Edge.corridor``."""
    cor_edges = [eid for eid, e in top.edges.items() if e.kind == "corridor"]
    inc: dict[str, list[str]] = {}
    for eid in cor_edges:
        e = top.edges[eid]
        inc.setdefault(e.u, []).append(eid)
        inc.setdefault(e.v, []).append(eid)
    # at every node pair the incident corridor edges that continue each other
    nxt: dict[tuple[str, str], str] = {}
    for nid, es in inc.items():
        if len(es) == 2:
            nxt[(nid, es[0])] = es[1]
            nxt[(nid, es[1])] = es[0]
        elif len(es) >= 3:
            n_px = np.asarray(top.nodes[nid].px)
            reach = max(4.0, 3.0 * (top.nodes[nid].clearance_m / b.s + 0.5))
            heads = {}
            for eid in es:
                e = top.edges[eid]
                heads[eid] = _heading(b.edges[eid]["pts"], e.u == nid, reach)
            pairs = []
            for i in range(len(es)):
                for j in range(i + 1, len(es)):
                    # walking in along es[i] means heading -heads[i]; out along heads[j]
                    a = -heads[es[i]]
                    z = heads[es[j]]
                    ang = abs(math.degrees(math.atan2(a[0] * z[1] - a[1] * z[0], a @ z)))
                    pairs.append((ang, es[i], es[j]))
            used = set()
            for ang, x, y in sorted(pairs):
                if ang > straight_deg or x in used or y in used:
                    continue
                used |= {x, y}
                nxt[(nid, x)] = y
                nxt[(nid, y)] = x
            _ = n_px
    seen: set[str] = set()
    k = 0
    for eid in cor_edges:
        if eid in seen:
            continue
        # walk back to the start of the chain
        chain = [eid]
        seen.add(eid)
        for direction in (0, 1):
            cur = eid
            node = top.edges[eid].u if direction == 0 else top.edges[eid].v
            while True:
                nx = nxt.get((node, cur))
                if nx is None or nx in seen:
                    break
                seen.add(nx)
                chain.insert(0, nx) if direction == 0 else chain.append(nx)
                e = top.edges[nx]
                node = e.u if e.v == node else e.v
                cur = nx
        k += 1
        cid = f"C{k}"
        length = sum(top.edges[x].length_m for x in chain)
        allc = np.concatenate([b.edge_clear[x] for x in chain])
        width = 2.0 * max(0.0, (_median(allc) - 0.5) * b.s) if allc.size else 0.0
        lab = b.space_of_edge(np.vstack([np.asarray(b.edges[x]["pts"], float) for x in chain]))
        top.corridors[cid] = Corridor(cid, tuple(chain), length, width, b.space_ids.get(lab))
        for x in chain:
            e = top.edges[x]
            top.edges[x] = Edge(e.id, e.u, e.v, e.length_m, e.min_clearance_m, e.polyline_px,
                                e.kind, cid, e.tags)
