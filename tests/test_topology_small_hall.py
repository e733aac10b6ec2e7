"""A small hall behind a door, read as a corridor space (issue 9: floor302's flat 710, whose
hall was a graph component of its own, none of its six rooms reachable).

The plan is generated here with its truth, at 0.05 m/px (col right, row down): a main
corridor 1.8 m wide and 14 m long with the entrance at its west end; a door 0.9 m wide in
its north wall into a hall (kind corridor, as floor302's was); three rooms off the hall,
one door 0.9 m wide each: west, north and east; and a room south of the corridor. As
perception thins the centre lines, the hall's door pixels belong to neither space yet (the
cut between two spaces; ``attach_stray_free`` gives them to a side later), so the main
corridor's line stops at the door and the hall's own line does not reach it. The real
stage functions run on it (:func:`perception.pipeline.centre_lines`,
:func:`perception.topology.build_topology`).

Two halls: 4 m x 1.4 m (a centre line of its own, not joined to the corridor's: main's
fault) and 1.4 m square (its medial axis too short to keep: no line at all). The routes
from the entrance to the rooms behind the hall must exist, pass the hall's door and the
room's own door, in that order, and be no longer than the truth's walk (corridor centre
line, through the doors, straight across the hall) by more than a quarter plus 1 m.
"""

from __future__ import annotations

import heapq
import math

import cv2
import numpy as np
import pytest

from cognitive_map import Scale
from perception.pipeline import centre_lines
from perception.topology import DoorIn, RoomIn, build_topology
from helpers_boxes import box_canvas

M = 0.05
ROBOT_M = 0.25
WALL = 4          # px: 0.2 m
DOOR = 18         # px: 0.9 m
SHAPE = (230, 320)
CORR = (10, 300, 130, 166)  # cols c0..c1, rows r0..r1 (exclusive ends): 14.5 x 1.8 m


def _plan(hall_w_m: float, hall_d_m: float):
    """``(free, labels for thinning, labels, truth)``: labels 1 corridor, 2 hall, 3.. rooms;
    ``truth``: rooms ``{name: (label, label point, door centre)}``, the hall's door centre,
    the entrance, the corridor's centre row."""
    free, lab, box = box_canvas(SHAPE)

    c0, c1, r0, r1 = CORR
    box(c0, c1, r0, r1, 1)
    hw, hd = int(round(hall_w_m / M)), int(round(hall_d_m / M))
    hx0 = 150 - hw // 2
    hx1, hy1 = hx0 + hw, r0 - WALL
    hy0 = hy1 - hd
    box(hx0, hx1, hy0, hy1, 2)
    gaps = []  # (c0, c1, r0, r1, label of the space it opens into)
    dc = (hx0 + hx1) // 2
    gaps.append((dc - DOOR // 2, dc + DOOR // 2, hy1, r0, 2))
    rooms = {}
    # west and east rooms, 2.5 m wide, from 1 m above the hall down to its floor
    top = hy0 - 20
    for name, (a, z) in {"west": (hx0 - WALL - 50, hx0 - WALL),
                         "east": (hx1 + WALL, hx1 + WALL + 50)}.items():
        k = 3 + len(rooms)
        box(a, z, top, hy1, k)
        rm = (hy0 + hy1) // 2
        g = (hx0 - WALL, hx0, rm - DOOR // 2, rm + DOOR // 2, k) if name == "west" else \
            (hx1, hx1 + WALL, rm - DOOR // 2, rm + DOOR // 2, k)
        gaps.append(g)
        rooms[name] = (k, ((a + z) / 2, (top + hy1) / 2), ((g[0] + g[1]) / 2, (g[2] + g[3]) / 2))
    # north room over the hall, 2.5 m deep
    k = 3 + len(rooms)
    box(hx0, hx1, hy0 - WALL - 50, hy0 - WALL, k)
    g = (dc - DOOR // 2, dc + DOOR // 2, hy0 - WALL, hy0, k)
    gaps.append(g)
    rooms["north"] = (k, ((hx0 + hx1) / 2, hy0 - WALL - 25), ((g[0] + g[1]) / 2, (g[2] + g[3]) / 2))
    # a room south of the corridor, the plan's control
    k = 3 + len(rooms)
    box(40, 100, r1 + WALL, r1 + WALL + 50, k)
    g = (60, 60 + DOOR, r1, r1 + WALL, k)
    gaps.append(g)
    rooms["south"] = (k, (70.0, r1 + WALL + 25.0), ((g[0] + g[1]) / 2, (g[2] + g[3]) / 2))
    thin = lab.copy()      # as perception thins: the door pixels in no space yet
    for a, z, p, q, k in gaps:
        free[p:q, a:z] = True
        lab[p:q, a:z] = k   # later given to the space behind (attach_stray_free)
    hall_door = ((gaps[0][0] + gaps[0][1]) / 2, (gaps[0][2] + gaps[0][3]) / 2)
    truth = {"rooms": rooms, "hall_door": hall_door, "hall": (2, ((hx0 + hx1) / 2, (hy0 + hy1) / 2)),
             "entrance": (c0 + 2.0, (r0 + r1 - 1) / 2), "row": (r0 + r1 - 1) / 2}
    return free, thin, lab, truth


def _model(hall_w_m: float, hall_d_m: float):
    free, thin, lab, truth = _plan(hall_w_m, hall_d_m)
    clear = cv2.distanceTransform(free.view(np.uint8), cv2.DIST_L2, 5)
    corr = np.isin(thin, [1, 2])
    walkable = clear * M >= ROBOT_M
    node_px, node_deg, branches = centre_lines(corr, M, walkable=walkable & corr)
    rooms = truth["rooms"]
    doors = [DoorIn(truth["hall_door"], 0.9, (1, 2))]
    doors += [DoorIn(dc, 0.9, (2 if name != "south" else 1, k)) for name, (k, _, dc) in rooms.items()]
    rooms_in = [RoomIn(k, f"S{k}", name, p) for name, (k, p, _) in rooms.items()]
    k, p = truth["hall"]
    space_ids = {i: f"S{i}" for i in range(1, 3 + len(rooms))}
    top = build_topology(branches, node_px, node_deg, scale=Scale(M, SHAPE[0]), clearance_px=clear,
                         free=free, labels=lab, space_ids=space_ids, corridor_labels={1, 2},
                         doors=doors, rooms=rooms_in,
                         entrances=[("EN1", "entrance", truth["entrance"])],
                         robot_radius_m=ROBOT_M, halls=[RoomIn(k, f"S{k}", "hall", p)])
    return top, truth


def hall_model(hall_w_m: float, hall_d_m: float):
    """``(model, topology, truth, entrance)``: the plan as the engine gets it (a PlanModel
    of the topology's records: the rooms, the corridor S1, the hall S2 of kind corridor)."""
    from cognitive_map import Entrance, PlanModel, Space

    top, truth = _model(hall_w_m, hall_d_m)
    _, _, lab, _ = _plan(hall_w_m, hall_d_m)
    spaces = {f"S{k}": Space(f"S{k}", "room", name, k, p, 5.0, (), (), top.room_nodes[k])
              for name, (k, p, _) in truth["rooms"].items()}
    spaces["S1"] = Space("S1", "corridor", "corridor", 1, truth["entrance"], 26.0)
    spaces["S2"] = Space("S2", "corridor", "hall", 2, truth["hall"][1], 5.0)
    ent = Entrance("EN1", "entrance", truth["entrance"], top.entrance_nodes["EN1"])
    m = PlanModel(name="hall", source="<test>", shape=SHAPE, scale=Scale(M, SHAPE[0]),
                  robot_radius_m=ROBOT_M, nodes=top.nodes, edges=top.edges, doors=top.doors,
                  spaces=spaces, corridors=top.corridors, turnings=top.turnings,
                  junctions=top.junctions, entrances={"EN1": ent}, labels=lab)
    return m, top, truth, ent


def _route(top, a: str, z: str):
    """Shortest path (node ids, metres) over the topology's edges, or (None, inf)."""
    adj: dict[str, list] = {}
    for e in top.edges.values():
        adj.setdefault(e.u, []).append((e.v, e.length_m))
        adj.setdefault(e.v, []).append((e.u, e.length_m))
    best, prev, heap = {a: 0.0}, {}, [(0.0, a)]
    while heap:
        d, n = heapq.heappop(heap)
        if n == z:
            path = [z]
            while path[-1] != a:
                path.append(prev[path[-1]])
            return path[::-1], d
        if d > best[n]:
            continue
        for m, w in adj.get(n, ()):
            if d + w < best.get(m, math.inf):
                best[m], prev[m] = d + w, n
                heapq.heappush(heap, (d + w, m))
    return None, math.inf


def _door_node(top, centre) -> str:
    d = min(top.doors.values(), key=lambda d: math.dist(d.centre_px, centre))
    assert math.dist(d.centre_px, centre) * M < 0.3, (d, centre)
    return d.node


@pytest.mark.parametrize("hall_w_m,hall_d_m", [(4.0, 1.4), (1.4, 1.4)],
                         ids=["hall 4 x 1.4 m", "hall 1.4 m square"])
def test_rooms_behind_a_small_hall_are_reached_through_its_door(hall_w_m, hall_d_m):
    top, truth = _model(hall_w_m, hall_d_m)
    start = top.entrance_nodes["EN1"]
    hall_door = _door_node(top, truth["hall_door"])
    ex, ey = truth["entrance"]
    hx, hy = truth["hall_door"]
    for name, (k, p, dc) in truth["rooms"].items():
        path, length = _route(top, start, top.room_nodes[k])
        assert path is not None, f"room {name} is not reachable from the entrance"
        own = _door_node(top, dc)
        assert own in path, (name, path)
        if name == "south":
            want = (abs(dc[0] - ex) + abs(truth["row"] - dc[1]) + math.dist(dc, p)) * M
            assert hall_door not in path, (name, path)
        else:
            assert hall_door in path and path.index(hall_door) < path.index(own), (name, path)
            # the truth's walk: along the corridor's centre line to the hall door, through
            # it, straight across the hall to the room's door and on to its label point
            want = (abs(hx - ex) + abs(truth["row"] - hy) + math.dist((hx, hy), dc)
                    + math.dist(dc, p)) * M
        assert length <= 1.25 * want + 1.0, (name, length, want)
        assert length >= 0.8 * want, (name, length, want)


@pytest.mark.parametrize("hall_w_m,hall_d_m", [(4.0, 1.4), (1.4, 1.4)],
                         ids=["hall 4 x 1.4 m", "hall 1.4 m square"])
def test_the_engine_routes_to_the_rooms_behind_the_hall_through_its_door(hall_w_m, hall_d_m):
    """The rule engine's answer (kbs.engine.infer_routes on the model these records make)
    passes the hall's door, then the room's, and ends at the room."""
    from kbs.engine import infer_routes
    from kbs.rulebase import load_rules

    m, top, truth, ent = hall_model(hall_w_m, hall_d_m)
    names = [n for n in truth["rooms"] if n != "south"]
    answers = infer_routes(m, [(ent.node, top.room_nodes[truth["rooms"][n][0]]) for n in names],
                           load_rules())
    hall_door = _door_node(top, truth["hall_door"])
    for name, ans in zip(names, answers):
        k, _, dc = truth["rooms"][name]
        own = _door_node(top, dc)
        assert ans.nodes and ans.nodes[-1] == top.room_nodes[k], (name, ans.nodes)
        assert hall_door in ans.nodes and own in ans.nodes, (name, ans.nodes)
        assert ans.nodes.index(hall_door) < ans.nodes.index(own), (name, ans.nodes)
