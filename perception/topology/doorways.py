"""Rooms on the graph: a node per room and the doorway edges from its doors' nodes to
it, routed round walls inside the room when the straight line is not free. No doorway
edge crosses a wall: every line is checked pixel by pixel (:func:`_through_wall`), a
line that would cross is routed over free space, and a doorway no route over free space
reaches gets no edge (``b.doorway_drops`` says which and why).
"""

from __future__ import annotations

import math
from typing import Sequence

import cv2
import numpy as np

from perception.topology.builder import _Builder
from perception.topology.geometry import _stations_xy, simplify
from perception.topology.records import Point, RoomIn


def link_rooms(b: _Builder, door_recs: list[dict], rooms: Sequence[RoomIn],
               robot_radius_m: float, boxes, hubs: Sequence[RoomIn] = ()) -> dict[int, str]:
    """A node at each room's label point, joined to each of its door nodes by a doorway
    edge (door node -> door centre -> room node, round walls inside the room where the
    straight line is not free); doorways narrower than the robot get none. ``hubs``:
    corridor spaces with no centre line (:func:`perception.topology.build_topology`'s
    ``halls``), linked the same way through a ``waypoint`` node at their label point.
    Returns room (and hub) label -> node id."""
    s, free, labels, clearance_px = b.s, b.free, b.labels, b.clear
    room_node: dict[int, str] = {}
    for r in rooms:
        room_node[r.label] = b.node("room", r.label_px, r.name, r.space_id)
    for h in hubs:
        room_node.setdefault(h.label, b.node("waypoint", h.label_px, None, h.space_id))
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
    drops = []  # (door node, room label, why): doorways left without an edge
    for rec, lab in links:
        d, dn = rec["door"], rec["node"]
        pts = _doorway_path(b.nodes[dn]["px"], d.centre_px, b.nodes[room_node[lab]]["px"],
                            free, labels, lab, clearance_px, r_px, boxes,
                            node_label=rec["corr"])
        if pts is None:
            drops.append((dn, lab, "no way over free space from the corridor's centre line "
                                   "through the door to the room's node"))
            continue
        b.edge(dn, room_node[lab], pts, kind="doorway", tags=d.tags)
    b.doorway_drops = drops
    return room_node


def _through_wall(free: np.ndarray, pts: np.ndarray, step: float = 0.25) -> bool:
    """Whether polyline ``pts`` ((k, 2) ``(col, row)`` px) touches a wall pixel of
    ``free`` (bool, True = free), i.e. meets clearance 0 on the free space's distance
    transform, or squeezes diagonally between two wall pixels that touch at a corner (an
    8-connected wall line drawn at an angle, which a line crosses without ever sampling a
    wall pixel): stations every ``step`` px (so consecutive stations are at most one
    pixel apart in each direction), a diagonal step passable only when one of the two
    pixels beside it is free."""
    pts = np.asarray(pts, float)
    h, w = free.shape
    x, y = _stations_xy(pts, step)
    r = np.minimum(np.maximum((y + 0.5).astype(np.intp), 0), h - 1)
    c = np.minimum(np.maximum((x + 0.5).astype(np.intp), 0), w - 1)
    if not free[r, c].all():
        return True
    if r.size < 2:
        return False
    diag = (r[1:] != r[:-1]) & (c[1:] != c[:-1])
    if not diag.any():
        return False
    return bool((diag & ~free[r[:-1], c[1:]] & ~free[r[1:], c[:-1]]).any())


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
    elif _through_wall(free, head):
        # (a door node off the space's labels still goes round: over the free space)
        around = _room_route(node_px, door_px, free, labels, node_label or 0, clear, boxes)
        if around is None:
            return None
        head = around
    straight = np.array([door_px, room_px], float)
    if straight_ok is None:
        straight_ok = not _through_wall(free, straight)
    if straight_ok:
        return np.vstack([head, straight[1:]])
    path = _room_route(door_px, room_px, free, labels, room_label, clear, boxes)
    if path is None:
        return None
    return np.vstack([head, path[1:]])


def _room_route(a: Point, z: Point, free: np.ndarray, labels: np.ndarray, lab: int,
                clear: np.ndarray, boxes=None) -> np.ndarray | None:
    """A way ``a`` -> ``z`` (``(col, row)`` px) over the free pixels of the bounding box of
    space ``lab`` (0: of the two ends, grown by their distance) that crosses no wall, or
    None (:func:`_grid_route`, on a coarse grid first, finer ones when a door narrower
    than the coarse grid's cells blocks it)."""
    if lab <= 0:
        rr = cc = np.zeros(0, np.intp)
    elif boxes is not None and lab - 1 < len(boxes) and boxes[lab - 1] is not None:
        sl = boxes[lab - 1]
        rr, cc = np.nonzero(labels[sl] == lab)
        rr, cc = rr + sl[0].start, cc + sl[1].start
    else:
        rr, cc = np.nonzero(labels == lab)
    if rr.size == 0:
        if lab > 0:
            return None
        # no space given (a door node on no space's labels): the box round the two ends,
        # grown by their distance so a way round a wall end fits in it
        pad = int(max(abs(a[0] - z[0]), abs(a[1] - z[1]))) + 3
        rr = np.array([min(a[1], z[1]) - pad, max(a[1], z[1]) + pad]).astype(np.intp)
        cc = np.array([min(a[0], z[0]) - pad, max(a[0], z[0]) + pad]).astype(np.intp)
    r0, r1 = min(rr.min(), int(a[1]), int(z[1])) - 2, max(rr.max(), int(a[1]), int(z[1])) + 3
    c0, c1 = min(cc.min(), int(a[0]), int(z[0])) - 2, max(cc.max(), int(a[0]), int(z[0])) + 3
    h, w = free.shape
    r0, c0, r1, c1 = max(r0, 0), max(c0, 0), min(r1, h), min(c1, w)
    # coarse grid so a big room stays cheap
    area = (r1 - r0) * (c1 - c0)
    f = max(1, int(math.ceil(math.sqrt(area / 10000.0))))
    # finer grids when a door narrower than a coarse cell's neighbourhood blocks the way,
    # up to about 1 million cells (a hall 50 m across at 5 cm)
    for g in sorted({f, max(1, f // 2), max(1, f // 4), 1}, reverse=True):
        if g < f and area / (g * g) > 1.0e6:
            continue
        out = _grid_route(a, z, free, clear, (r0, r1, c0, c1), g)
        if out is not None:
            return out
    return None


def _grid_route(a: Point, z: Point, free: np.ndarray, clear: np.ndarray, box, f: int):
    """Clearance-weighted shortest path ``a`` -> ``z`` (``(col, row)`` px) over the free
    pixels of ``box`` (r0, r1, c0, c1) on every ``f``-th pixel, or None. A coarse cell
    is free when every pixel within ``f // 2`` of it is (so a step between two cells runs
    on free pixels), a diagonal step needs one of the two cells beside it free (no
    squeezing between two wall pixels that touch at a corner), and the path is kept only
    when it crosses no wall (:func:`_through_wall`)."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import dijkstra

    r0, r1, c0, c1 = box
    if f > 1:
        k = 2 * (f // 2) + 1
        inner = cv2.erode(free[r0:r1, c0:c1].view(np.uint8), np.ones((k, k), np.uint8),
                          borderValue=0).view(bool)
        sub_free = inner[::f, ::f]
    else:
        sub_free = free[r0:r1, c0:c1]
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
        if dr and dc:  # diagonal: one of the two cells beside the step free
            ra, ca = np.divmod(a_.ravel(), W)
            rb, cb = np.divmod(b_.ravel(), W)
            ok &= sub_free[ra, cb] | sub_free[rb, ca]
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
    if not _through_wall(free, out):
        return out
    return None if _through_wall(free, pts) else pts
