"""Where doors attach: each doorway on a corridor projected onto the nearest centre-line
edge of its own corridor space, which is split at the door node; its offset along the
edge and its side for someone walking the edge ``u -> v``.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from cognitive_map import side_of
from perception.topology.builder import _Builder
from perception.topology.geometry import _cum, _point_at, _sample
from perception.topology.records import DoorIn, Point


def attach_doors(b: _Builder, doors: Sequence[DoorIn], corridor_labels: set[int],
                 hubs: frozenset[int] = frozenset(), robot_radius_m: float = 0.0,
                 boxes=None) -> list[dict]:
    """Each doorway onto a corridor projected onto the nearest centre-line edge of its
    corridor space (the leg it faces at a corner), the edges split at the door nodes in
    order; a door between rooms (or with no corridor edge) gets a node at its centre.
    ``hubs``: corridor spaces with no centre line of their own that get a node like a room
    (:func:`perception.topology.doorways.link_rooms`): a door onto one is not attached to
    some other corridor's line, it is joined to the hub's node. A door between two corridor
    spaces that both have a centre line joins the second one's line too
    (:func:`join_corridor_sides`). Returns one record per door (id, node, edge, offset
    along it, side)."""
    space_ids = b.space_ids
    corridor_edges = [eid for eid, e in b.edges.items() if e["kind"] == "corridor"]
    edge_space = {eid: b.space_of_edge(b.edges[eid]["pts"]) for eid in corridor_edges}
    door_recs: list[dict] = []
    per_edge: dict[str, list] = {}
    segs = _segments([b.edges[eid]["pts"] for eid in corridor_edges]) if corridor_edges else None
    door_corr = [next((x for x in d.labels if x in corridor_labels and x not in hubs), None)
                 for d in doors]
    on_corr = [k for k, c in enumerate(door_corr) if c is not None] if segs is not None else []
    nearest = dict(zip(on_corr, _nearest_edges(segs, [doors[k].centre_px for k in on_corr],
                                               [door_corr[k] for k in on_corr], edge_space,
                                               corridor_edges, b.free, b.labels))) if on_corr else {}
    widths: dict = {}   # corridor space label -> width px (:func:`_space_width_px`)
    for k in on_corr:
        # a doorway between two corridor spaces that a centre line runs through: the door
        # is where that line passes through the opening (:func:`_through_opening`)
        hit = _through_opening(b, segs, doors[k], corridor_labels, hubs, corridor_edges,
                               widths)
        if hit is not None:
            nearest[k] = hit
            continue
        # in a hall the nearest centre line can lie ahead of the door (a strand angling
        # round seating): the door is where a walker on the centre line draws level with it
        hit = _abreast(b, segs, doors[k], door_corr[k], edge_space, corridor_edges, nearest[k])
        if hit is not None:
            nearest[k] = hit
    for k, d in enumerate(doors):
        did = f"D{k + 1}"
        rec = {"id": did, "door": d, "corr": door_corr[k], "node": None,
               "edge": None, "offset": None, "side": None}
        if k in nearest:
            _, eid, at, seg, foot = nearest[k]
            rec["foot_space"] = _label_at(b.labels, foot)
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
            # the node is in the door's corridor space where its foot lies there (an edge
            # running on through two corridor spaces has the space of most of its length)
            sp = rec["corr"] if rec.get("foot_space") == rec["corr"] else edge_space[eid]
            nid = b.node("door", rec["foot"], rec["door"].name, space_ids.get(sp))
            rec["node"] = nid
            cuts.append((at, nid))
        b.split(eid, cuts)
    join_corridor_sides(b, door_recs, corridor_labels, robot_radius_m, boxes)
    # doors between rooms (or with no corridor edge): a node at the door centre
    for rec in door_recs:
        if rec["node"] is None:
            d = rec["door"]
            sp = space_ids.get(d.labels[0])
            rec["node"] = b.node("door", d.centre_px, d.name, sp)
    return door_recs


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


#: how many of the nearest centre-line segments a door looks at for one it sees (the nearest
#: by :func:`_nearest_edges`' key first); past these the nearest stands, seen or not
SEEN_CANDIDATES = 64


def _label_at(labels: np.ndarray, p) -> int:
    """The label of the pixel nearest ``p`` (``(col, row)`` px), clamped to the image."""
    h, w = labels.shape
    r = min(max(int(float(p[1]) + 0.5), 0), h - 1)
    c = min(max(int(float(p[0]) + 0.5), 0), w - 1)
    return int(labels[r, c])


def _nearest_edges(segs: dict, pts: Sequence[Point], corrs: Sequence[int], edge_space: dict,
                   edge_ids: list[str], free: np.ndarray | None = None,
                   labels: np.ndarray | None = None) -> list[tuple]:
    """For every point of ``pts`` (a door centre, ``(col, row)`` px) with its door's
    corridor space ``corrs``: ``(key, edge id, arc position, segment, foot)`` of the
    corridor edge nearest to it, edges of the door's own corridor space first (with
    ``labels``, int space labels: also a segment of another space's edge whose foot lies
    over the door's space); a door at a corner projects onto the end of one leg and into
    the other, and belongs to the leg it faces (so the distance it projects past an edge's
    end counts against that edge). One (points, segments) array.

    With ``free`` (bool, True = free space): the nearest foot the door SEES, the straight
    line door centre -> foot inside the free space. A wall between the door and the
    nearest centre line (a partition or wall bar in an open office, the door opening onto
    the space beyond it) would put the door's node where a walker cannot see the door: its
    offset along the corridor and its side told as if the wall were not there, and the
    walked path into the room through some other opening. When no foot among the
    :data:`SEEN_CANDIDATES` nearest is seen (or the door centre itself is not free), the
    nearest stands."""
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
    owner = segs["owner"]
    for c in set(corrs):
        if c not in segs["pref"]:  # per corridor space, once
            segs["pref"][c] = np.array([edge_space[e] == c for e in edge_ids])
    own = np.stack([segs["pref"][c] for c in corrs])[:, owner]
    if labels is not None:
        # a foot over the door's own corridor space is on its own line, whatever the space of
        # most of the edge's length: an edge can run on through two corridor spaces (a
        # corridor perception labelled in two parts, the thinned line unbroken where they
        # meet), and a door of the shorter part would find no edge of its space beside it
        # and hang on one far off (NLB: room AN's door D3, 1 m from the corridor's line,
        # put 6.9 m away on the side corridor's)
        h, w = labels.shape
        fr = np.minimum(np.maximum((fy + 0.5).astype(np.intp), 0), h - 1)
        fc = np.minimum(np.maximum((fx + 0.5).astype(np.intp), 0), w - 1)
        own = own | (labels[fr, fc] == np.asarray(corrs)[:, None])
    key = dist + beyond[:, owner] + np.where(own, 0.0, 1e9)
    best = np.argmin(key, axis=1)
    if free is not None:
        best = _seen_nearest(key, best, p, fx, fy, free)
    out = []
    for j, i in enumerate(best.tolist()):
        k = int(owner[i])
        at = float(segs["start"][i] + t[j, i] * math.sqrt(L2[i]))
        out.append((key[j, i], edge_ids[k], at, i, np.array([fx[j, i], fy[j, i]])))
    return out


def _seen_nearest(key: np.ndarray, best: np.ndarray, p: np.ndarray, fx: np.ndarray,
                  fy: np.ndarray, free: np.ndarray) -> np.ndarray:
    """Per door ``j`` (row of ``key``, (doors, segments)), the segment of least key whose
    foot ``(fx, fy)[j, i]`` is seen from the door centre ``p[j]`` (``(col, row)`` px) over
    ``free``; ``best[j]`` (the least key) where it is seen already, where none of the
    :data:`SEEN_CANDIDATES` least is, or where the centre's pixel is not free."""
    h, w = free.shape
    out = best.copy()
    n = key.shape[1]
    for j in range(len(p)):
        c = p[j]
        r0, c0 = int(round(float(c[1]))), int(round(float(c[0])))
        if not (0 <= r0 < h and 0 <= c0 < w) or not free[r0, c0]:
            continue
        i = int(best[j])
        if _sample(free, np.array([c, (fx[j, i], fy[j, i])]), 0.5).all():
            continue
        m = min(SEEN_CANDIDATES, n)
        order = np.argpartition(key[j], m - 1)[:m] if m < n else np.arange(n)
        for i in order[np.argsort(key[j, order], kind="stable")].tolist():
            if not np.isfinite(key[j, i]) or key[j, i] >= 1e9:
                break   # only the door's own corridor space (its key carries no 1e9)
            if _sample(free, np.array([c, (fx[j, i], fy[j, i])]), 0.5).all():
                out[j] = i
                break
    return out


#: the abreast point is taken when no farther than this many times the nearest foot: in a
#: corridor they are one point; in a hall the walker passes in front of the door a little
#: farther off than the nearest strand, which may run on past it
ABREAST_REACH = 1.5


def _door_normal(b: _Builder, d: DoorIn, corr: int) -> np.ndarray | None:
    """Unit vector (col, row) from the door's centre into its corridor space: towards the
    mean of that space's pixels within the door's width (or 1 m) of it."""
    r = max(d.width_m, 1.0) / b.s
    x, y = d.centre_px
    h, w = b.labels.shape
    c0, c1 = max(int(x - r), 0), min(int(x + r) + 1, w)
    r0, r1 = max(int(y - r), 0), min(int(y + r) + 1, h)
    if c1 <= c0 or r1 <= r0:
        return None
    rows, cols = np.mgrid[r0:r1, c0:c1]
    ok = (b.labels[r0:r1, c0:c1] == corr) & ((cols - x) ** 2 + (rows - y) ** 2 <= r * r)
    if not ok.any():
        return None
    v = np.array([cols[ok].mean() - x, rows[ok].mean() - y])
    n = float(np.hypot(*v))
    # corridor space all round the centre (a door drawn in the open) gives no normal
    return v / n if n >= 0.25 * r else None


def _abreast(b: _Builder, segs: dict, d: DoorIn, corr: int, edge_space: dict,
             edge_ids: list[str], near: tuple):
    """``near`` (a :func:`_nearest_edges` record) replaced by the point where the door's
    normal line meets a centre-line edge of its own corridor space (or meets another
    space's edge over the door's space), when that point is no
    farther than :data:`ABREAST_REACH` x the nearest foot and seen from the door through
    free space; None when ``near`` stands."""
    dist0 = float(np.hypot(*(np.asarray(near[4]) - np.asarray(d.centre_px))))
    if dist0 < 1e-6:
        return None
    n = _door_normal(b, d, corr)
    if n is None:
        return None
    mine = np.array([edge_space[edge_ids[int(o)]] == corr for o in segs["owner"]])
    a, dd = segs["a"], segs["d"]
    c = np.asarray(d.centre_px, float)
    # ray c + t n against segments a + u dd: solve by 2-D cross products
    den = n[0] * dd[:, 1] - n[1] * dd[:, 0]
    ok = np.abs(den) > 1e-9
    w = a - c
    t = np.where(ok, (w[:, 0] * dd[:, 1] - w[:, 1] * dd[:, 0]) / np.where(ok, den, 1.0), np.inf)
    u = np.where(ok, (w[:, 0] * n[1] - w[:, 1] * n[0]) / np.where(ok, den, 1.0), -1.0)
    # a segment of another space's edge is the door's own where the ray meets it over the
    # door's corridor space (as in :func:`_nearest_edges`)
    hit = ok & (t > 0) & (u >= 0) & (u <= 1) & (t <= ABREAST_REACH * dist0)
    for i in np.nonzero(hit & ~mine)[0].tolist():
        if _label_at(b.labels, c + float(t[i]) * n) == corr:
            mine[i] = True
    ok = hit & mine
    if not ok.any():
        return None
    i = int(np.argmin(np.where(ok, t, np.inf)))
    if abs(float(t[i]) - dist0) < 0.5:
        return None     # the nearest foot is where the walker passes it (a corridor)
    foot = c + float(t[i]) * n
    # seen from the door: no wall between (the line inside the free space)
    if not _sample(b.free, np.array([c, foot]), 0.5).all():
        return None
    at = float(segs["start"][i] + u[i] * np.sqrt(segs["L2"][i]))
    return (float(t[i]), edge_ids[int(segs["owner"][i])], at, i, foot)


def _space_width_px(b: _Builder, lab: int, corridor_edges: list[str],
                    cache: dict) -> float:
    """The width (px) of corridor space ``lab``: twice the median wall distance (to the
    wall's edge, half a pixel nearer than the wall pixel's centre) along the centre-line
    edges, over their samples on the space's own pixels (as a corridor run's ``width_m``);
    0 when it has none. ``cache``: filled on the first call (every corridor edge sampled
    once, each pixel's label and clearance) and per space."""
    if lab not in cache:
        if None not in cache:
            pts = [b.edges[eid]["pts"] for eid in corridor_edges]
            cache[None] = (np.concatenate([_sample(b.labels, p, 1.0) for p in pts]),
                           np.concatenate([_sample(b.clear, p, 1.0) for p in pts]))
        labs, clear = cache[None]
        v = clear[labs == lab]
        cache[lab] = 2.0 * max(float(np.median(v)) - 0.5, 0.0) if v.size else 0.0
    return cache[lab]


#: a line that passes through a doorway passes its centre closer than half the door's
#: width (it runs between the jambs); this share of the half width leaves room for the
#: cut's and the medial axis's pixel rounding while a line along the wall beside the
#: opening (a corridor's, half its width off the wall) stays out
THROUGH_SHARE = 0.5
#: metres by which the opening must be narrower than each space it joins to be a doorway:
#: a door narrows the way by at least its frame, about 5 cm each side, which is also more
#: than the two widths' measuring jitter (the door's run between its jambs, the space's
#: median wall distance: a pixel or two at 0.05 m/px). A cut between two corridor spaces
#: as wide as the way there (a corridor segmented in two where it is no narrower: stage889's
#: 2 m cut between 2.0 and 2.45 m corridors, its 1 m cuts in 1 m corridors) is no doorway
THROUGH_MARGIN_M = 0.1


def _through_opening(b: _Builder, segs: dict, d: DoorIn, corridor_labels: set[int],
                     hubs: frozenset[int], edge_ids: list[str], widths: dict):
    """The point where a centre line passes through a doorway between two corridor spaces,
    as a :func:`_nearest_edges` record, or None.

    Both spaces are corridors with centre lines, and the medial axis runs from one through
    the opening into the other (the corridor's branch into a hall whose line runs along
    the corridor's wall: the door in the hall's side). Hung on the nearest line of "its"
    space the door node lands on the hall's line or the corridor's, beside the branch the
    walker takes (at the turning in the hall, at the corridor's junction), and a route
    through the opening passes no door: the turn into the branch and the turn out of it
    cancel and the doors of the corridor are counted on in the hall. So the door sits on
    the line through it: a corridor edge segment whose foot is within
    :data:`THROUGH_SHARE` of the door's half width of its centre, the line a door width
    before and after that foot (or the edge's end nodes, nearer) in the door's two spaces,
    one each side (it runs from one space through the opening into the other); and the
    opening is a doorway, narrower than each space (:func:`_space_width_px`) by at least
    :data:`THROUGH_MARGIN_M`: an opening as wide as the ways it joins is a cut between two
    parts of one way, not a door."""
    la, lb = d.labels
    if la == lb or not {la, lb} <= corridor_labels or la in hubs or lb in hubs:
        return None
    s = b.s
    w = d.width_m / s
    if any(_space_width_px(b, x, edge_ids, widths) - THROUGH_MARGIN_M / s < w
           for x in (la, lb)):
        return None
    a, dd, L2 = segs["a"], segs["d"], segs["L2"]
    c = np.asarray(d.centre_px, float)
    t = np.clip(((c[0] - a[:, 0]) * dd[:, 0] + (c[1] - a[:, 1]) * dd[:, 1])
                / np.maximum(L2, 1e-12), 0.0, 1.0)
    fx, fy = a[:, 0] + dd[:, 0] * t, a[:, 1] + dd[:, 1] * t
    dist = np.hypot(fx - c[0], fy - c[1])
    for i in np.argsort(dist, kind="stable").tolist():
        if dist[i] > THROUGH_SHARE * 0.5 * w:
            break
        eid = edge_ids[int(segs["owner"][i])]
        pts = b.edges[eid]["pts"]
        at = float(segs["start"][i] + t[i] * math.sqrt(L2[i]))
        ends = {_label_at(b.labels, _point_at(pts, at - w)),
                _label_at(b.labels, _point_at(pts, at + w))}
        if ends != {la, lb}:
            continue
        foot = np.array([fx[i], fy[i]])
        return (float(dist[i]), eid, at, i, foot)
    return None


#: a door between two corridor spaces is taken as already joining them when the graph's
#: walk from its node to the other space's nearest centre line is at most this many times
#: the straight way through the door, plus :data:`JOIN_SLACK_M`: where the medial axis runs
#: through the door it is about the straight way (a junction a corridor's half-width off);
#: a longer walk means the two sides meet only far away, or not at all
JOIN_DETOUR = 2.0
#: metres added to the straight way before the detour is judged: a door node and a line a
#: few decimetres apart (a junction just past the door) never need a second way
JOIN_SLACK_M = 2.0


def join_corridor_sides(b: _Builder, door_recs: list[dict], corridor_labels: set[int],
                        robot_radius_m: float = 0.0, boxes=None) -> None:
    """A door between two corridor spaces hangs on the centre line of one of them (its
    ``corr``); when the graph does not also lead from that door node to the other space's
    own centre line (the medial axis broken at the door: its pixels left out of both
    spaces, a hall's line pruned back from the opening), a ``doorway`` edge runs from the
    door node through the door centre to a new node on the other space's nearest centre
    line (the edge the door node lies on, a stub poking through the door, does not count).
    Doors narrower than the robot (radius ``robot_radius_m``) are left alone, as
    :func:`perception.topology.doorways.link_rooms` leaves them. Splits edges and adds
    nodes and edges on ``b`` in place; ``b.corridor_joins`` lists ``(door id, node)``."""
    from perception.topology.doorways import _doorway_path

    joins = []
    for rec in door_recs:
        d, dn = rec["door"], rec["node"]
        if dn is None or rec["corr"] is None or d.width_m / 2 < robot_radius_m:
            continue
        other = next((x for x in d.labels if x in corridor_labels and x != rec["corr"]), None)
        if other is None:
            continue
        cand = [eid for eid, e in b.edges.items() if e["kind"] == "corridor"
                and dn not in (e["u"], e["v"]) and b.space_of_edge(e["pts"]) == other]
        if not cand:
            continue
        c = np.asarray(d.centre_px, float)
        best = None
        for eid in cand:
            at, foot, dist = _foot_on(b.edges[eid]["pts"], c)
            if best is None or dist < best[2]:
                best = (eid, at, dist, foot)
        eid, at, dist, foot = best
        p_node = np.asarray(b.nodes[dn]["px"], float)
        straight = float(np.hypot(*(c - p_node)) + dist)
        e = b.edges[eid]
        total = float(_cum(e["pts"])[-1])
        reach = _walk(b, dn, JOIN_DETOUR * straight + JOIN_SLACK_M / b.s)
        walked = min(reach.get(e["u"], math.inf) + at, reach.get(e["v"], math.inf) + total - at)
        if walked <= JOIN_DETOUR * straight + JOIN_SLACK_M / b.s:
            continue
        r_px = robot_radius_m / b.s
        pts = _doorway_path(tuple(p_node), tuple(c), tuple(foot), b.free, b.labels, other,
                            b.clear, r_px, boxes, node_label=rec["corr"])
        if pts is None:
            continue
        if at <= 1e-3 or at >= total - 1e-3:   # the foot is the edge's end node
            nid = e["u"] if at <= 1e-3 else e["v"]
        else:
            nid = b.node("waypoint", foot, None, b.space_ids.get(other))
            b.split(eid, [(at, nid)])
        b.edge(dn, nid, pts, kind="doorway", tags=d.tags)
        joins.append((rec["id"], nid))
    b.corridor_joins = joins


def _foot_on(pts: np.ndarray, p: np.ndarray) -> tuple[float, np.ndarray, float]:
    """``(arc position px, foot (col, row), distance px)`` of point ``p`` on polyline ``pts``."""
    pts = np.asarray(pts, float)
    a, z = pts[:-1], pts[1:]
    d = z - a
    L2 = np.maximum((d ** 2).sum(axis=1), 1e-12)
    t = np.clip(((p - a) * d).sum(axis=1) / L2, 0.0, 1.0)
    f = a + d * t[:, None]
    dist = np.hypot(f[:, 0] - p[0], f[:, 1] - p[1])
    i = int(np.argmin(dist))
    cum = _cum(pts)
    return float(cum[i] + t[i] * math.sqrt(L2[i])), f[i], float(dist[i])


def _walk(b: _Builder, start: str, limit: float) -> dict[str, float]:
    """Graph distance (px along the edges' polylines) from node ``start`` to every node
    within ``limit`` px."""
    import heapq

    adj: dict[str, list[tuple[str, float]]] = {}
    for e in b.edges.values():
        L = float(_cum(e["pts"])[-1])
        adj.setdefault(e["u"], []).append((e["v"], L))
        adj.setdefault(e["v"], []).append((e["u"], L))
    best = {start: 0.0}
    heap = [(0.0, start)]
    while heap:
        dd, n = heapq.heappop(heap)
        if dd > best.get(n, math.inf) or dd > limit:
            continue
        for m, L in adj.get(n, ()):
            nd = dd + L
            if nd < best.get(m, math.inf) and nd <= limit:
                best[m] = nd
                heapq.heappush(heap, (nd, m))
    return best
