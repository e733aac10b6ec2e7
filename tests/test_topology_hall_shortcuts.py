"""Shortcut edges across an open hall (issue 11, audit F2: the Open-RMF hotel's lobby, where
the route from the lift to the restaurant's door went to the lobby's centre and back).

Plans generated here with their truth, at 0.05 m/px (col right, row down):

* **Hall with a wall stub**: a hall 20 m x 15 m (a room space, its node at its label point
  in the middle), two rooms north of it, each behind a door 0.9 m wide in the hall's north
  wall, and between the two doors a wall stub 0.4 m thick reaching 4 m into the hall. The
  walk from one door to the other goes round the stub's end keeping the robot's clearance:
  tangent, arc round the corner, across, arc, tangent (10.0 m, :func:`_geodesic`). The
  graph's own way, through the hall's node 10 m south, is twice as long and turns back
  (171 degrees) there.
* **A plain corridor** 1.8 m x 20 m with doors on both sides, and an **L-shaped corridor**
  2 m wide: their centre line is the walk, so no shortcut.

The real stage functions run on them (:func:`perception.pipeline.centre_lines`,
:func:`perception.topology.build_topology`).
"""

from __future__ import annotations

import heapq
import math

import cv2
import numpy as np

from cognitive_map import Scale
from perception.pipeline import centre_lines
from perception.topology import DoorIn, RoomIn, build_topology
from perception.topology.shortcuts import TURNING_THRESHOLD_DEG

M = 0.05
ROBOT_M = 0.25
DOOR = 18  # px: 0.9 m


def _box(free, lab, c0, c1, r0, r1, k):
    free[r0:r1, c0:c1] = True
    lab[r0:r1, c0:c1] = k


def _hall():
    """The hall with the stub: ``(free, labels, doors, rooms, truth)``; labels 1 hall, 2 west
    room, 3 east room; truth: the two door centres and the stub's corners (px)."""
    shape = (420, 440)
    free = np.zeros(shape, bool)
    lab = np.zeros(shape, np.int32)
    _box(free, lab, 20, 420, 100, 400, 1)     # hall 20 m x 15 m
    _box(free, lab, 20, 200, 20, 96, 2)       # west room 9 m x 3.8 m
    _box(free, lab, 240, 420, 20, 96, 3)      # east room
    free[100:180, 216:224] = False            # the stub: 0.4 m x 4 m
    lab[100:180, 216:224] = 0
    doors = []
    for c0, k in ((180, 2), (242, 3)):
        free[96:100, c0:c0 + DOOR] = True
        lab[96:100, c0:c0 + DOOR] = k
        doors.append((c0 + DOOR / 2 - 0.5, 97.5, k))
    rooms = [RoomIn(2, "S2", "west", (110.0, 58.0)), RoomIn(3, "S3", "east", (330.0, 58.0))]
    truth = {"doors": [(x, y) for x, y, _ in doors], "corners": [(216.0, 179.0), (223.0, 179.0)]}
    doors_in = [DoorIn((x, y), DOOR * M, (1, k)) for x, y, k in doors]
    return free, lab, doors_in, rooms, truth


def _build(free, lab, corridor_labels, doors, rooms, halls=(), entrances=()):
    clear = cv2.distanceTransform(free.view(np.uint8), cv2.DIST_L2, 5)
    corr = np.isin(lab, list(corridor_labels)) & free
    walkable = clear * M >= ROBOT_M
    node_px, node_deg, branches = centre_lines(corr, M, walkable=walkable & corr)
    space_ids = {k: f"S{k}" for k in range(1, int(lab.max()) + 1)}
    return build_topology(branches, node_px, node_deg, scale=Scale(M, lab.shape[0]),
                          clearance_px=clear, free=free, labels=lab, space_ids=space_ids,
                          corridor_labels=set(corridor_labels), doors=doors, rooms=rooms,
                          entrances=list(entrances), robot_radius_m=ROBOT_M, halls=list(halls))


def _route(edges, a: str, z: str):
    """Shortest path over ``edges`` (Edge records): ``(node ids, edge ids, metres)``."""
    adj: dict[str, list] = {}
    for e in edges:
        adj.setdefault(e.u, []).append((e.v, e.length_m, e.id))
        adj.setdefault(e.v, []).append((e.u, e.length_m, e.id))
    best, prev, heap = {a: 0.0}, {}, [(0.0, a)]
    while heap:
        d, n = heapq.heappop(heap)
        if n == z:
            nodes, eids = [z], []
            while nodes[-1] != a:
                p, eid = prev[nodes[-1]]
                nodes.append(p)
                eids.append(eid)
            return nodes[::-1], eids[::-1], d
        if d > best.get(n, math.inf):
            continue
        for m, w, eid in adj.get(n, ()):
            if d + w < best.get(m, math.inf):
                best[m] = d + w
                prev[m] = (n, eid)
                heapq.heappush(heap, (d + w, m))
    return None, None, math.inf


def _walk(top, nodes, eids) -> np.ndarray:
    """The route's polyline (px), each edge's polyline in the walking direction."""
    out = [np.asarray(top.nodes[nodes[0]].px, float)[None]]
    for n, eid in zip(nodes[:-1], eids):
        p = np.asarray(top.edges[eid].polyline_px, float)
        if top.edges[eid].u != n:
            p = p[::-1]
        out.append(p[1:])
    return np.vstack(out)


def _bends(pts: np.ndarray, min_leg_px: float) -> list[float]:
    """Heading changes (degrees) of the polyline, over legs of at least ``min_leg_px``."""
    keep = [pts[0]]
    for p in pts[1:]:
        if math.hypot(*(p - keep[-1])) >= min_leg_px:
            keep.append(p)
    keep = np.asarray(keep)
    out = []
    for a, b, c in zip(keep[:-2], keep[1:-1], keep[2:]):
        d0, d1 = b - a, c - b
        out.append(math.degrees(math.atan2(d0[0] * d1[1] - d0[1] * d1[0], d0 @ d1)))
    return out


def _geodesic(truth, r: float) -> float:
    """The walk (px) from one door to the other keeping ``r`` px from the stub: the tangent
    from the door to the circle of radius ``r`` round the stub's corner, the arc to below
    the corner, across under the stub's end, and the same up to the other door."""
    total = truth["corners"][1][0] - truth["corners"][0][0]
    for (x, y), (cx, cy), side in zip(truth["doors"], truth["corners"], (-1, 1)):
        v = np.array([x - cx, y - cy])
        d = math.hypot(*v)
        # the tangent point on the stub's outer side, and the arc from it to straight below
        th = math.atan2(v[1], v[0]) - side * math.acos(r / d)
        arc = abs((math.pi / 2 - th + math.pi) % (2 * math.pi) - math.pi)
        total += math.sqrt(d * d - r * r) + r * arc
    return total


def _door_node(top, xy):
    return min((n for n in top.nodes.values() if n.kind == "door"),
               key=lambda n: math.hypot(n.px[0] - xy[0], n.px[1] - xy[1])).id


def test_hall_stub_route_is_the_walk_round_the_stub():
    free, lab, doors, rooms, truth = _hall()
    hall = RoomIn(1, "S1", "hall", (220.0, 300.0))
    top = _build(free, lab, set(), doors, rooms + [hall])
    a, z = (_door_node(top, d) for d in truth["doors"])
    geo = _geodesic(truth, (ROBOT_M + 0.5 * M) / M) * M
    # the control: without the shortcuts the way is through the hall's node and back
    plain = [e for e in top.edges.values() if "shortcut" not in e.tags]
    _, _, d_plain = _route(plain, a, z)
    assert d_plain > 1.3 * geo + 2.0
    nodes, eids, d = _route(top.edges.values(), a, z)
    assert nodes is not None
    assert abs(d - geo) <= 0.01 * geo + 0.05, (d, geo)
    walk = _walk(top, nodes, eids)
    bends = _bends(walk, 0.5 / M)
    assert bends and max(abs(x) for x in bends) < 170.0, bends
    # the turn round the stub's end is at a turning node (directions turn only at nodes)
    assert any(top.nodes[n].kind == "turning" for n in nodes[1:-1])
    for e in (top.edges[x] for x in eids):
        # a piece from a door is the way through that door into the hall (kind doorway:
        # what the rules say of doorways holds on it); between the turnings, the hall's
        doorway = {e.u, e.v} & {a, z}
        assert e.kind == ("doorway" if doorway else "room") and "shortcut" in e.tags
        assert e.min_clearance_m >= 0.5 * ROBOT_M - 1e-6
    # every bend of at least the turning threshold is at a node of the route
    at_nodes = {tuple(np.round(top.nodes[n].px, 3)) for n in nodes}
    for eid in eids:
        p = np.asarray(top.edges[eid].polyline_px, float)
        for k, ang in enumerate(_bends(p, 0.0)):
            assert abs(ang) < TURNING_THRESHOLD_DEG or tuple(np.round(p[k + 1], 3)) in at_nodes


def test_room_to_room_route_through_the_hall():
    """From the west room's node to the east room's: through both doors, no reversal, no
    longer than the two rooms' legs plus the walk round the stub (upper bound)."""
    free, lab, doors, rooms, truth = _hall()
    top = _build(free, lab, set(), doors, rooms + [RoomIn(1, "S1", "hall", (220.0, 300.0))])
    a, z = top.room_nodes[2], top.room_nodes[3]
    nodes, eids, d = _route(top.edges.values(), a, z)
    da, dz = (_door_node(top, x) for x in truth["doors"])
    assert nodes.index(da) < nodes.index(dz)
    assert max(abs(x) for x in _bends(_walk(top, nodes, eids), 0.5 / M)) < 170.0
    _, _, d_doors = _route(top.edges.values(), da, dz)
    legs = sum(math.hypot(top.nodes[n].px[0] - x, top.nodes[n].px[1] - y) * M
               for n, (x, y) in ((a, truth["doors"][0]), (z, truth["doors"][1])))
    assert d <= legs + d_doors + 0.1


def test_a_door_keeps_its_rules_on_the_shortcuts_through_it():
    """The hall without its stub, the west door tagged staff-only: the walk between the two
    doors is a shortcut whose first and last pieces are doorways (in by one door, out by
    the other: "not through rooms" prices both, as on the hall node's way), and every edge
    from the staff-only door into the hall carries its tag, so a rule on the door
    (rules/policies.toml "staff only", kbs.routing.doorway_edges) holds on the shortcut
    too."""
    free, lab, doors, rooms, truth = _hall()
    free[100:180, 216:224] = True
    lab[100:180, 216:224] = 1
    doors[0] = DoorIn(doors[0].centre_px, doors[0].width_m, doors[0].labels,
                      tags=frozenset({"staff-only"}))
    top = _build(free, lab, set(), doors, rooms + [RoomIn(1, "S1", "hall", (220.0, 300.0))])
    a, z = (_door_node(top, d) for d in truth["doors"])
    nodes, eids, d = _route(top.edges.values(), a, z)
    pieces = [top.edges[x] for x in eids]
    assert len(pieces) >= 2 and all("shortcut" in e.tags for e in pieces)
    assert [e.kind for e in pieces] == ["doorway"] + ["room"] * (len(pieces) - 2) + ["doorway"]
    assert ["staff-only" in e.tags for e in pieces] == [True] + [False] * (len(pieces) - 1)
    into_hall = [e for e in top.edges.values() if a in (e.u, e.v)
                 and top.nodes[e.v if e.u == a else e.u].space in ("S1", "S2")]
    assert into_hall and all(e.kind == "doorway" and "staff-only" in e.tags for e in into_hall)


def test_a_straight_shortcut_is_parted_at_its_half_length():
    """Door to door straight across a room: the two doorway pieces meet at half the walk."""
    from perception.topology.shortcuts import _halved

    pts = np.array([[0.0, 0.0], [3.0, 0.0], [3.0, 1.0]])      # 4 px long
    out, i = _halved(pts)
    assert out[i].tolist() == [2.0, 0.0] and len(out) == 4
    out, i = _halved(np.array([[0.0, 0.0], [2.0, 0.0], [4.0, 0.0]]))
    assert out[i].tolist() == [2.0, 0.0] and len(out) == 3


def _corridor(shape, boxes, doors_at):
    free = np.zeros(shape, bool)
    lab = np.zeros(shape, np.int32)
    for c0, c1, r0, r1 in boxes:
        _box(free, lab, c0, c1, r0, r1, 1)
    doors, rooms = [], []
    for k, (c0, c1, r0, r1, gap) in enumerate(doors_at, 2):
        _box(free, lab, c0, c1, r0, r1, k)
        gc0, gc1, gr0, gr1 = gap
        free[gr0:gr1, gc0:gc1] = True
        lab[gr0:gr1, gc0:gc1] = k
        doors.append(DoorIn(((gc0 + gc1 - 1) / 2, (gr0 + gr1 - 1) / 2), DOOR * M, (1, k)))
        rooms.append(RoomIn(k, f"S{k}", f"room {k}", ((c0 + c1) / 2, (r0 + r1) / 2)))
    return free, lab, doors, rooms


def test_plain_corridor_gets_no_shortcut():
    # 20 m x 1.8 m, three rooms north and three south (3 m wide, 0.2 m walls)
    r0, r1 = 100, 136
    doors_at = []
    for i in range(3):
        c = 40 + 130 * i
        doors_at.append((c, c + 60, 40, r0 - 4, (c + 20, c + 20 + DOOR, r0 - 4, r0)))
        doors_at.append((c + 40, c + 100, r1 + 4, r1 + 64, (c + 60, c + 60 + DOOR, r1, r1 + 4)))
    free, lab, doors, rooms = _corridor((220, 440), [(20, 420, r0, r1)], doors_at)
    top = _build(free, lab, {1}, doors, rooms, entrances=[("EN1", "entrance", (22.0, 117.5))])
    assert any(e.kind == "corridor" for e in top.edges.values())
    assert not [e.id for e in top.edges.values() if "shortcut" in e.tags]


def test_l_corridor_gets_no_shortcut():
    # legs 15 m and 12 m, 2 m wide, a room off each leg's far end and one at the corner
    doors_at = [(300, 360, 40, 96, (320, 320 + DOOR, 96, 100)),            # north of leg 1
                (20, 56, 290, 350, (56, 60, 310, 310 + DOOR)),             # west of leg 2
                (60, 120, 40, 96, (80, 80 + DOOR, 96, 100))]               # by the corner
    free, lab, doors, rooms = _corridor((400, 380), [(60, 340, 100, 140), (60, 100, 100, 360)],
                                        doors_at)
    top = _build(free, lab, {1}, doors, rooms)
    assert any(e.kind == "corridor" for e in top.edges.values())
    assert not [e.id for e in top.edges.values() if "shortcut" in e.tags]
