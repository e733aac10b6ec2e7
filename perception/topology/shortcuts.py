"""Shortcut edges across open spaces: the way a person walks through a hall, where the
graph's own way between two of the hall's nodes is a detour (issue 11, audit F2).

The medial axis of a wide hall is a tree whose branches meet far from where people walk,
and a room's graph is a star from its pole: on the Open-RMF hotel's level 1 the route from
the lift to the restaurant's door went 8 m south to the lobby's centre and back north
(a 173 degree reversal), 32 m for a 20 m walk. Here, for every space, the nodes a route can
start, end or pass at (doors, entrances and places, the room's own node, junctions and
turnings of its centre line) are joined pairwise by the geodesic through the space's free
area with the robot's clearance (a grid Dijkstra on a coarsened clearance mask), and a
shortcut edge is added only where the graph's distance between the two exceeds
``ratio`` x the geodesic + ``margin_m``. A corridor or concourse whose centre line already
is the walk gets nothing: there the graph's distance is the geodesic.

Pixels are ``(col, row)`` floats; arrays are indexed ``[row, col]``; lengths in metres via
``m_per_px``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: A shortcut only where the graph's way is more than this many times the walk: the routing
#: rules (rules/routing.toml ``tolerance`` 1.3) already take a way up to 30 % longer as an
#: equal candidate, so a detour below it is no detour a person would be sent round.
RATIO = 1.3
#: ... plus this (m): the door nodes sit on the centre line, not in the door, and the grid
#: geodesic is quantised to cells; 2 m is a few strides, under which nobody calls a way a
#: detour (and it keeps short pairs in any corridor from qualifying by noise).
MARGIN_M = 2.0
#: Grid cell of the geodesic (m): half a stride, finer than any doorway a robot passes
#: (0.6 m and up) so no opening closes, coarse enough that a 100 m hall is a small grid.
CELL_M = 0.25
#: A node joins the grid at the nearest walkable cell within this (m): a door node sits in
#: its opening, at most about a wall's thickness from either space's cells.
SNAP_M = 1.0
#: Douglas-Peucker tolerance of the shortcut's polyline, as a fraction of the robot radius:
#: the rounded arc a taut path takes round a wall's end (radius = the robot's) becomes one
#: or two corners (a vertex is dropped only where the chord keeps the robot's clearance).
SIMPLIFY_OF_RADIUS = 0.5
#: Bends of the shortcut closer together than this (m) are one corner: about a stride and a
#: half, the shortest stretch a walker takes as a leg of its own.
MERGE_M = 1.0
#: Shortcuts that turn within this (m) of each other's turning node turn at that node: the
#: same wall end rounded by ways from other directions (the arc round it has the robot's
#: radius), one place on the map.
REUSE_M = 0.5
#: Same default as rules/routing.toml ``turning_threshold_deg`` (perception does not read
#: the rules): a bend of the shortcut of at least this is a turning node, since the
#: directions measure turns only at nodes.
TURNING_THRESHOLD_DEG = 15.0

#: Node kinds a shortcut may join: where a route starts, ends or changes way.
KINDS = frozenset({"door", "entrance", "room", "junction", "turning"})


@dataclass
class Shortcut:
    """One shortcut: from node ``u`` to ``v`` along ``polyline_px`` ((k, 2) float, col/row,
    ends at the nodes), ``length_m`` long, through space label ``label``; ``bends_deg`` the
    heading change (degrees, positive right on the image, rows down) at each inner vertex."""

    u: str
    v: str
    label: int
    polyline_px: np.ndarray
    length_m: float
    bends_deg: np.ndarray


def _bends(pts: np.ndarray) -> np.ndarray:
    """Heading change (degrees, positive right with rows down) at each inner vertex."""
    if len(pts) < 3:
        return np.zeros(0)
    d0 = pts[1:-1] - pts[:-2]
    d1 = pts[2:] - pts[1:-1]
    cr = d0[:, 0] * d1[:, 1] - d0[:, 1] * d1[:, 0]
    dt = (d0 * d1).sum(1)
    return np.degrees(np.arctan2(cr, dt))


def _length(pts: np.ndarray) -> float:
    d = np.diff(pts, axis=0)
    return float(np.hypot(d[:, 0], d[:, 1]).sum())


class _Clear:
    """Free pixels with at least ``r`` m clearance, looked up where asked (no image made):
    ``mask[rows, cols]`` as a bool array would be."""

    def __init__(self, free: np.ndarray, clear_m: np.ndarray, r: float):
        self.free, self.clear_m, self.r, self.shape = free, clear_m, r, free.shape

    def __getitem__(self, idx):
        return self.free[idx] & (self.clear_m[idx] >= self.r)


def _visible(ok, a: np.ndarray, b: np.ndarray) -> bool:
    """Whether every pixel on segment ``a``-``b`` (col, row) is True in ``ok``."""
    n = int(math.ceil(max(abs(b[0] - a[0]), abs(b[1] - a[1])) * 2)) + 1
    t = np.linspace(0.0, 1.0, n + 1)
    c = np.clip(np.rint(a[0] + t * (b[0] - a[0])).astype(int), 0, ok.shape[1] - 1)
    r = np.clip(np.rint(a[1] + t * (b[1] - a[1])).astype(int), 0, ok.shape[0] - 1)
    return bool(ok[r, c].all())


def _taut(pts: np.ndarray, ok: np.ndarray) -> np.ndarray:
    """The polyline ``pts`` pulled tight inside ``ok``: from each kept vertex straight on to
    the farthest later vertex still in sight (every pixel between in ``ok``)."""
    out = [pts[0]]
    i, n = 0, len(pts)
    while i < n - 1:
        j = i + 1
        # farthest visible, found by doubling then bisection on the run of visible ones
        step = 1
        while j + step < n and _visible(ok, pts[i], pts[j + step]):
            j += step
            step *= 2
        lo, hi = j, min(j + step, n - 1)
        while hi - lo > 1:
            mid = (lo + hi) // 2
            if _visible(ok, pts[i], pts[mid]):
                lo = mid
            else:
                hi = mid
        if hi != lo and _visible(ok, pts[i], pts[hi]):
            lo = hi
        out.append(pts[lo])
        i = lo
    return np.asarray(out, float)


def _tighten(pts: np.ndarray, ok: np.ndarray, step_px: float = 4.0, min_step_px: float = 0.25,
             rounds: int = 4) -> np.ndarray:
    """Each inner vertex slid, in steps halving from ``step_px`` to ``min_step_px``, in
    whichever of 16 directions or along either leg shortens its two legs while both stay in ``ok``: the grid's
    cell centres become the points where the walk touches the wall's clearance line (a wall
    end's tangents), so the length is the walk's, not the grid's."""
    pts = np.array(pts, float)
    dirs0 = [np.array([math.cos(a), math.sin(a)]) for a in np.arange(16) * math.pi / 8]
    for _ in range(rounds):
        moved = False
        for i in range(1, len(pts) - 1):
            a, c = pts[i - 1], pts[i + 1]
            step = step_px
            while step >= min_step_px:
                p = pts[i]
                cur = math.hypot(*(p - a)) + math.hypot(*(c - p))
                best = None
                legs = [(q - p) / max(math.hypot(*(q - p)), 1e-9) for q in (a, c)]
                for d in dirs0 + legs:
                    x = p + step * d
                    ln = math.hypot(*(x - a)) + math.hypot(*(c - x))
                    if ln < cur - 1e-6 and (best is None or ln < best[0]) \
                            and _visible(ok, a, x) and _visible(ok, x, c):
                        best = (ln, x)
                if best is None:
                    step /= 2
                else:
                    pts[i] = best[1]
                    moved = True
        if not moved:
            break
    return pts


def _simplify(pts: np.ndarray, tol: float, ok: np.ndarray) -> np.ndarray:
    """Douglas-Peucker at ``tol`` px, a dropped stretch kept where its chord leaves ``ok``."""
    from perception.topology.geometry import simplify
    keep = simplify(pts, tol)
    out = [pts[keep[0]]]
    for a, b in zip(keep[:-1], keep[1:]):
        if b > a + 1 and not _visible(ok, pts[a], pts[b]):
            out.extend(pts[a + 1:b + 1])
        else:
            out.append(pts[b])
    return np.asarray(out, float)


def _clear_at(clear_m: np.ndarray, p) -> float:
    """Clearance (m, >= 0) at the pixel nearest ``p`` (col, row)."""
    h, w = clear_m.shape
    return max(0.0, float(clear_m[min(max(int(round(p[1])), 0), h - 1),
                                  min(max(int(round(p[0])), 0), w - 1)]))


def _merge_corners(pts: np.ndarray, merge_px: float, ok: np.ndarray) -> np.ndarray:
    """Runs of inner vertices closer together than ``merge_px`` as one corner, where the
    lines before and after the run meet (if that point is within ``merge_px`` of the run and
    both legs to it stay in ``ok``): one bend a walker makes, not several small ones."""
    if len(pts) < 4:
        return pts
    out = [pts[0]]
    i = 1
    n = len(pts)
    while i < n - 1:
        j = i
        while j + 1 < n - 1 and math.hypot(*(pts[j + 1] - pts[j])) < merge_px:
            j += 1
        if j > i:
            a, b = out[-1], pts[i]
            c, d = pts[j], pts[j + 1]
            r, q = b - a, d - c
            den = r[0] * q[1] - r[1] * q[0]
            x = None
            if abs(den) > 1e-9:
                t = ((c[0] - a[0]) * q[1] - (c[1] - a[1]) * q[0]) / den
                x = a + t * r
                if (t <= 0 or min(math.hypot(*(x - pts[k])) for k in range(i, j + 1)) > merge_px
                        or not (_visible(ok, a, x) and _visible(ok, x, d))):
                    x = None
            if x is not None:
                out.append(x)
            else:
                out.extend(pts[i:j + 1])
        else:
            out.append(pts[i])
        i = j + 1
    out.append(pts[-1])
    return np.asarray(out, float)


def hall_shortcuts(node_px: dict[str, tuple[float, float]], node_kind: dict[str, str],
                   node_labels: dict[str, frozenset[int]],
                   edges: list[tuple[str, str, float]], labels: np.ndarray,
                   clearance_px: np.ndarray, free: np.ndarray, m_per_px: float,
                   robot_radius_m: float, spaces: set[int] | None = None, *,
                   ratio: float = RATIO, margin_m: float = MARGIN_M, cell_m: float = CELL_M,
                   snap_m: float = SNAP_M) -> list[Shortcut]:
    """The shortcut edges of every space (see module doc), in the order they were added.

    ``node_px``: node id -> ``(col, row)`` px; ``node_kind``: node id -> kind (only
    :data:`KINDS` are joined); ``node_labels``: node id -> the space labels it belongs to
    (the label under it; a door's node both of its spaces). ``edges``: the graph as
    ``(u, v, length m)``. ``labels``: int space labels (rows, cols); ``clearance_px``: free
    space distance transform (px); ``free``: bool mask; ``robot_radius_m``: the geodesic
    keeps this clearance. ``spaces``: the labels to look at (all if None). A pair gets a
    shortcut when the graph distance without shortcuts exceeds ``ratio`` x the geodesic +
    ``margin_m``. Every such pair gets its own (none is left to a chain of others: a chain
    through a third node off the walk would bend or turn back there, and the router takes
    the direct one, never longer).
    """
    from scipy import ndimage as ndi
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import dijkstra

    s = m_per_px
    ids = list(node_px)
    index = {n: i for i, n in enumerate(ids)}
    if not ids:
        return []
    # the graph's all-pairs distances are only needed among one space's nodes at a time
    eu = np.array([index[u] for u, _, _ in edges], int)
    ev = np.array([index[v] for _, v, _ in edges], int)
    ew = np.array([max(w, 1e-6) for _, _, w in edges], float)
    G = csr_matrix((np.r_[ew, ew], (np.r_[eu, ev], np.r_[ev, eu])), shape=(len(ids), len(ids)))
    r_m = max(robot_radius_m, 0.0)
    clear_m = (clearance_px - 0.5) * s
    walk = clear_m >= r_m
    cell = max(1, int(round(cell_m / s)))
    c_m = cell * s
    snap = snap_m / s
    tol = max(0.5, SIMPLIFY_OF_RADIUS * r_m / s)
    merge_px = MERGE_M / s
    boxes = ndi.find_objects(labels)

    def mask_at(r: float) -> "_Clear":
        return _Clear(free, clear_m, r)

    by_space: dict[int, list[str]] = {}
    for n in ids:
        if node_kind.get(n) in KINDS:
            for k in node_labels.get(n, ()):
                if k > 0 and (spaces is None or k in spaces):
                    by_space.setdefault(int(k), []).append(n)
    out: list[Shortcut] = []
    h, w = labels.shape
    for k, nodes in sorted(by_space.items()):
        if len(nodes) < 2 or k - 1 >= len(boxes) or boxes[k - 1] is None:
            continue
        sl = boxes[k - 1]
        pad = int(math.ceil(snap)) + cell
        r0, r1 = max(sl[0].start - pad, 0), min(sl[0].stop + pad, h)
        c0, c1 = max(sl[1].start - pad, 0), min(sl[1].stop + pad, w)
        mask = (labels[r0:r1, c0:c1] == k) & walk[r0:r1, c0:c1]
        # coarse cells: walkable where the pixel at the cell's centre is
        rr = np.arange(cell // 2, r1 - r0, cell)
        cc = np.arange(cell // 2, c1 - c0, cell)
        if rr.size == 0 or cc.size == 0:
            continue
        cm = mask[np.ix_(rr, cc)]
        if cm.sum() < 2:
            continue
        nr, nc = cm.shape
        cid = -np.ones(cm.shape, int)
        cid[cm] = np.arange(int(cm.sum()))
        rows, cols, wts = [], [], []
        for dr, dc, wt in ((0, 1, 1.0), (1, 0, 1.0), (1, 1, math.sqrt(2)), (1, -1, math.sqrt(2))):
            a = cm[max(0, -dr):nr - max(0, dr), max(0, -dc):nc - max(0, dc)]
            b = cm[max(0, dr):, max(0, dc):][:a.shape[0], :a.shape[1]]
            both = a & b
            ia = cid[max(0, -dr):nr - max(0, dr), max(0, -dc):nc - max(0, dc)][both]
            ib = cid[max(0, dr):, max(0, dc):][:a.shape[0], :a.shape[1]][both]
            rows += [ia, ib]
            cols += [ib, ia]
            wts += [np.full(ia.size, wt * c_m)] * 2
        ncell = int(cm.sum())
        if not rows or sum(x.size for x in rows) == 0:
            continue
        C = csr_matrix((np.concatenate(wts), (np.concatenate(rows), np.concatenate(cols))),
                       shape=(ncell, ncell))
        cy, cx = np.nonzero(cm)
        cell_px = np.c_[cc[cx] + c0, rr[cy] + r0].astype(float)  # (col, row) full res
        # each node's cell: the nearest walkable cell within snap_m in plain sight
        snapped: dict[str, int] = {}
        for n in nodes:
            p = np.asarray(node_px[n], float)
            d = np.hypot(cell_px[:, 0] - p[0], cell_px[:, 1] - p[1])
            r_n = min(r_m, max(0.0, float(clear_m[min(max(int(round(p[1])), 0), h - 1),
                                                  min(max(int(round(p[0])), 0), w - 1)])))
            ok_n = mask_at(r_n)
            for j in np.argsort(d)[:8]:
                if d[j] > snap:
                    break
                if _visible(ok_n, p, cell_px[j]):
                    snapped[n] = int(j)
                    break
        nodes = [n for n in nodes if n in snapped]
        if len(nodes) < 2:
            continue
        src = np.array([snapped[n] for n in nodes])
        # the graph's distances among this space's nodes
        D = dijkstra(G, indices=[index[n] for n in nodes])[:, [index[n] for n in nodes]]
        # node to its cell and back, straight
        off = np.array([math.hypot(*(np.asarray(node_px[n], float) - cell_px[snapped[n]])) * s
                        for n in nodes])
        m = len(nodes)
        for i in range(m - 1):
            # one source at a time (memory: one row of the grid), searched no farther than
            # the longest geodesic that could still qualify
            far = (D[i, i + 1:] - margin_m) / ratio
            far = far[np.isfinite(far)]
            if far.size == 0 or far.max() <= 0:
                continue
            geo, pred = dijkstra(C, indices=int(src[i]), return_predecessors=True,
                                 limit=float(far.max()))
            for j in range(i + 1, m):
                g = geo[src[j]] + off[i] + off[j]
                if not (np.isfinite(g) and D[i, j] > ratio * g + margin_m):
                    continue
                # the grid path, cell by cell, from node i's cell to node j's
                path = [src[j]]
                while path[-1] != src[i] and path[-1] >= 0:
                    path.append(pred[path[-1]])
                if path[-1] != src[i]:
                    continue
                pts = np.vstack([np.asarray(node_px[nodes[i]], float)[None],
                                 cell_px[path[::-1]],
                                 np.asarray(node_px[nodes[j]], float)[None]])
                r_e = min(r_m, _clear_at(clear_m, pts[0]), _clear_at(clear_m, pts[-1]))
                tight = mask_at(r_e)
                pts = _taut(pts, tight)
                pts = _tighten(_merge_corners(_simplify(pts, tol, tight), merge_px, tight), tight)
                length = _length(pts) * s
                if D[i, j] > ratio * length + margin_m:
                    out.append(Shortcut(nodes[i], nodes[j], k, pts, length, _bends(pts)))
    return out


def add_hall_shortcuts(b, door_recs, corridor_labels, robot_radius_m: float,
                       turning_threshold_deg: float = TURNING_THRESHOLD_DEG) -> dict[str, float]:
    """:func:`hall_shortcuts` on the graph under construction ``b``
    (:class:`~perception.topology.builder._Builder`), the edges added to it: kind
    ``corridor`` in a corridor space (its corridor run is found with the others), ``room``
    in a room; the shortcut split at a ``turning`` node wherever it bends by at least
    ``turning_threshold_deg``. Returns turning node id -> its angle (degrees, positive
    right), as :func:`perception.topology.turnings.straighten` does."""
    from perception.topology.geometry import _cum
    h, w = b.labels.shape
    node_px = {n: d["px"] for n, d in b.nodes.items()}
    node_kind = {n: d["kind"] for n, d in b.nodes.items()}
    node_labels: dict[str, set[int]] = {}
    for n, d in b.nodes.items():
        r = min(max(int(round(d["px"][1])), 0), h - 1)
        c = min(max(int(round(d["px"][0])), 0), w - 1)
        node_labels[n] = {int(b.labels[r, c])}
    for rec in door_recs:
        if rec.get("node") in node_labels:
            node_labels[rec["node"]] |= {int(x) for x in rec["door"].labels}
    edges = [(e["u"], e["v"], float(_cum(e["pts"])[-1]) * b.s) for e in b.edges.values()]
    cuts = hall_shortcuts(node_px, node_kind, {n: frozenset(x) for n, x in node_labels.items()},
                          edges, b.labels, b.clear, b.free, b.s, robot_radius_m)
    turning_info: dict[str, float] = {}
    made: list[tuple[str, np.ndarray]] = []  # the shortcuts' turning nodes, shared
    reuse_px = REUSE_M / b.s
    joined = {frozenset((e["u"], e["v"])) for e in b.edges.values()}

    def turning_at(p: np.ndarray, ang: float) -> str:
        for tid, q in made:
            if math.hypot(*(p - q)) <= reuse_px:
                return tid
        tid = b.node("turning", p)
        turning_info[tid] = round(float(ang), 2)
        made.append((tid, np.asarray(p, float)))
        return tid

    # a room's shortcut from one of its doors is the way through that door into the room,
    # as the door's own doorway edge is: kind "doorway" with the door's tags, so what the
    # rules say of doorways and doors (rules/policies.toml "not through rooms", a
    # staff-only door, close_narrow's door width) holds on it too
    door_at = {rec["node"]: rec["door"] for rec in door_recs if rec.get("node") in b.nodes}
    for sc in cuts:
        kind = "corridor" if sc.label in corridor_labels else "room"
        pts = sc.polyline_px
        at = [i + 1 for i, a in enumerate(sc.bends_deg) if abs(a) >= turning_threshold_deg]
        stops = [(0, sc.u)] + [(i, turning_at(pts[i], sc.bends_deg[i - 1])) for i in at] \
            + [(len(pts) - 1, sc.v)]
        if kind == "room" and not at and sc.u in door_at and sc.v in door_at:
            # straight from door to door across the room: two doorways (in by one, out by
            # the other), parted at a waypoint halfway (no bend, no choice there)
            pts, mid = _halved(pts)
            stops = [(0, sc.u), (mid, b.node("waypoint", pts[mid], None,
                                             b.space_ids.get(sc.label))), (len(pts) - 1, sc.v)]
        for (i0, n0), (i1, n1) in zip(stops[:-1], stops[1:]):
            if n0 == n1 or frozenset((n0, n1)) in joined:
                continue  # the same corner, or a piece another shortcut already laid
            joined.add(frozenset((n0, n1)))
            door = (door_at.get(n0) or door_at.get(n1)) if kind == "room" else None
            b.edge(n0, n1, pts[i0:i1 + 1], "doorway" if door is not None else kind,
                   tags=frozenset({"shortcut"}) | (door.tags if door is not None else frozenset()))
    return turning_info


def _halved(pts: np.ndarray) -> tuple[np.ndarray, int]:
    """Polyline ``pts`` ((k, 2) px) with a vertex at half its length, and that vertex's
    index."""
    from perception.topology.geometry import _cum
    cum = _cum(pts)
    half = float(cum[-1]) / 2.0
    i = int(np.searchsorted(cum, half))
    if abs(float(cum[i]) - half) < 1e-9:
        return pts, i
    t = (half - float(cum[i - 1])) / (float(cum[i]) - float(cum[i - 1]))
    p = pts[i - 1] + t * (pts[i] - pts[i - 1])
    return np.vstack([pts[:i], p[None], pts[i:]]), i
