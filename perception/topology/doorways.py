"""Rooms on the graph: a node per room and the doorway edges from its doors' nodes to
it, routed round walls inside the room when the straight line is not free.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from perception.topology.builder import _Builder
from perception.topology.geometry import _cum, _sample, _sample_many, simplify
from perception.topology.records import Point, RoomIn


def link_rooms(b: _Builder, door_recs: list[dict], rooms: Sequence[RoomIn],
               robot_radius_m: float, boxes) -> dict[int, str]:
    """A node at each room's label point, joined to each of its door nodes by a doorway
    edge (door node -> door centre -> room node, round walls inside the room where the
    straight line is not free); doorways narrower than the robot get none. Returns room
    label -> node id."""
    s, free, labels, clearance_px = b.s, b.free, b.labels, b.clear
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
    return room_node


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
