"""Build small PlanModels by hand: nodes at pixel positions, straight corridor edges, rooms
behind doors. Used by the engine and rule tests; the generator-based models come from
``tests/helpers_truth_graph.py``.

Pixels ``(col, row)``, rows down; ``m_per_px`` metres per pixel (edge lengths are the
straight distance in metres).
"""

from __future__ import annotations

import math

import numpy as np

from cognitive_map import Door, Edge, Node, PlanModel, Scale, Space


def make_model(points: dict[str, tuple[float, float]], edges, *, rooms=None, m_per_px=0.1,
               clearance_m=1.0, name="hand", kinds=None, height_px=1000) -> PlanModel:
    """``points``: node id -> pixel; ``edges``: (u, v) or (u, v, {"tags": ..., "clearance_m":
    ..., "id": ...}); ``rooms``: room name -> (door node id, room centre pixel[, door tags]):
    adds a room node ``R:<name>``, a door ``D:<name>`` at the door node (its centre a third
    of the way toward the room) and a doorway edge."""
    scale = Scale(m_per_px=m_per_px, height_px=height_px)
    kinds = kinds or {}
    nodes = {nid: Node(nid, kinds.get(nid, "junction"), (float(p[0]), float(p[1])),
                       scale.to_m(p), clearance_m) for nid, p in points.items()}
    out_edges = {}
    for i, e in enumerate(edges):
        u, v = e[0], e[1]
        opts = e[2] if len(e) > 2 else {}
        pu, pv = nodes[u].px, nodes[v].px
        eid = opts.get("id", f"E{i}")
        out_edges[eid] = Edge(eid, u, v, math.dist(pu, pv) * m_per_px,
                              opts.get("clearance_m", clearance_m), (pu, pv),
                              kind=opts.get("kind", "corridor"),
                              corridor=opts.get("corridor", "C1"),
                              tags=frozenset(opts.get("tags", ())))
    doors, spaces = {}, {}
    for rname, spec in (rooms or {}).items():
        dnode, centre = spec[0], spec[1]
        dtags = frozenset(spec[2]) if len(spec) > 2 else frozenset()
        rid = f"R:{rname}"
        nodes[rid] = Node(rid, "room", centre, scale.to_m(centre), clearance_m, name=rname,
                          space=f"S:{rname}")
        if nodes[dnode].kind == "junction":
            nodes[dnode] = Node(dnode, "door", nodes[dnode].px, nodes[dnode].m, clearance_m)
        p = nodes[dnode].px
        dc = (p[0] + (centre[0] - p[0]) / 3, p[1] + (centre[1] - p[1]) / 3)
        doors[f"D:{rname}"] = Door(f"D:{rname}", dc, scale.to_m(dc), 0.9, ("C1", f"S:{rname}"),
                                   node=dnode, name=rname, tags=dtags)
        out_edges[f"W:{rname}"] = Edge(f"W:{rname}", dnode, rid, math.dist(p, centre) * m_per_px,
                                       clearance_m, (p, centre), kind="doorway")
        spaces[f"S:{rname}"] = Space(f"S:{rname}", "room", rname, len(spaces) + 2, centre, 10.0,
                                     node=rid)
    return PlanModel(name=name, source="<hand>", shape=(height_px, height_px), scale=scale,
                     robot_radius_m=0.3, nodes=nodes, edges=out_edges, doors=doors, spaces=spaces)


def angle_model(angle_deg: float, leg_px: float = 100.0) -> PlanModel:
    """A -> B -> C with a turn of ``angle_deg`` (positive right) at B; rows grow down, so a
    right turn is clockwise on screen."""
    a, b = (0.0, 500.0), (leg_px, 500.0)
    th = math.radians(angle_deg)          # heading east, turn clockwise by th (screen)
    c = (b[0] + leg_px * math.cos(th), b[1] + leg_px * math.sin(th))
    return make_model({"A": a, "B": b, "C": c}, [("A", "B"), ("B", "C")])


def segments_crossing(mask, px) -> list:
    """The segments ``(a, b)`` of the polyline ``px`` (pixels ``(col, row)``) that touch a
    True pixel of ``mask`` (bool (rows, cols): obstacles, walls), sampled every half
    pixel; empty when the walk keeps off it."""
    pts = np.asarray(px, float)
    hits = []
    for a, b in zip(pts[:-1], pts[1:]):
        n = max(2, int(np.ceil(np.hypot(*(b - a)) * 2)))
        q = a + (b - a) * np.linspace(0.0, 1.0, n)[:, None]
        r = np.clip(np.rint(q[:, 1]).astype(int), 0, mask.shape[0] - 1)
        c = np.clip(np.rint(q[:, 0]).astype(int), 0, mask.shape[1] - 1)
        if mask[r, c].any():
            hits.append((tuple(a), tuple(b)))
    return hits


def straight_edge(pts: dict, u: str, v: str, kind: str, m_per_px: float,
                  clearance_m: float, corridor: str = "C1") -> Edge:
    """A straight edge ``u -> v`` between the pixel positions ``pts``, its polyline sampled
    a pixel apart, its length in metres; a corridor edge of corridor ``corridor``."""
    a, b = pts[u], pts[v]
    k = max(1, round(math.dist(a, b)))
    poly = tuple((a[0] + (b[0] - a[0]) * i / k, a[1] + (b[1] - a[1]) * i / k)
                 for i in range(k + 1))
    return Edge(f"{u}-{v}", u, v, math.dist(a, b) * m_per_px, clearance_m, poly, kind,
                corridor if kind == "corridor" else None)


def labelled_spaces(lab: np.ndarray, specs, pts: dict, m_per_px: float) -> dict[str, Space]:
    """Spaces from a label image ``lab`` (``[row, col]``): ``specs`` are ``(id, kind, name,
    label, node id or None)``; a space's point is its node's pixel, else its pixels' mean,
    its area its pixels' (square metres)."""
    out = {}
    for sid, kind, name, k, node in specs:
        rows, cols = np.nonzero(lab == k)
        at = pts[node] if node else (float(cols.mean()), float(rows.mean()))
        out[sid] = Space(sid, kind, name, k, at, float(len(rows)) * m_per_px ** 2, node=node)
    return out
