"""A door on a corridor whose centre line runs on through two corridor spaces (issue 11, the
audit of the public real plans: NLB, room AN -> room Y).

On NLB the corridor south of room AN is two corridor spaces (perception labelled its east end
apart, with the side corridor it turns into), but the thinned centre line runs through both
as one edge, and an edge has the space of most of its length. Room AN's door opens onto the
short east part: no edge of that space lay beside it, so the door was hung on the side
corridor's line 6.9 m away, and the answer read "Leave unnamed room AN, turn hard left and go
23 m" (the walk along the corridor to the side corridor and the turn into it folded into the
doorway) where the walker leaves, turns left, walks 11 m and turns left again.

The plan is generated here with its truth, at 0.05 m/px (col right, row down): a corridor 2 m
wide and 16 m long from the entrance at its west end, its east 6.5 m a second corridor space
(label 2) that turns south at the end into a side corridor 6 m long (label 2); a room north
of the corridor (label 3) with its door 0.9 m wide in the corridor's north wall, in the
label-2 part, 4.75 m before the corner. The real stage functions run on it
(:func:`perception.pipeline.centre_lines`, :func:`perception.topology.build_topology`), then
the rule engine (:func:`kbs.engine.infer_routes`).

What must hold: the door's node is on the corridor's centre line abreast of the door (its
foot, straight across: 1.45 m off); the route from the entrance reaches the room through the
door with no turning, the door the 1st on the left, the walk along the corridor told within
1 m of the truth's, and the walked path never goes on past the door and back.
"""

from __future__ import annotations

import math

import cv2
import numpy as np

from cognitive_map import Entrance, PlanModel, Scale, Space
from perception.pipeline import centre_lines
from perception.topology import DoorIn, RoomIn, build_topology
from helpers_boxes import box_canvas

M = 0.05
ROBOT_M = 0.25
WALL = 4          # px: 0.2 m
DOOR = 18         # px: 0.9 m
SHAPE = (320, 360)
CORR = (10, 330, 130, 170)   # cols c0..c1, rows r0..r1 (exclusive ends): 16 x 2 m
SPLIT = 200                  # the corridor's cols from here on are space 2


def _plan():
    """``(free, thin labels, labels, truth)``: labels 1 and 2 the corridor's two spaces (2
    also the side corridor), 3 the room."""
    free, lab, box = box_canvas(SHAPE)

    c0, c1, r0, r1 = CORR
    box(c0, SPLIT, r0, r1, 1)
    box(SPLIT, c1, r0, r1, 2)
    box(c1 - 40, c1, r1, r1 + 120, 2)               # the side corridor, 2 m x 6 m, south
    box(200, 260, r0 - WALL - 60, r0 - WALL, 3)      # the room, 3 m x 3 m
    dc0 = 215                                       # its door, cols 215..233
    thin = lab.copy()       # as perception thins: the door pixels in no space yet
    free[r0 - WALL:r0, dc0:dc0 + DOOR] = True
    lab[r0 - WALL:r0, dc0:dc0 + DOOR] = 3
    truth = {"door": (dc0 + DOOR / 2, r0 - WALL / 2), "room": (3, (230.0, r0 - WALL - 30.0)),
             "entrance": (c0 + 2.0, (r0 + r1 - 1) / 2), "row": (r0 + r1 - 1) / 2}
    return free, thin, lab, truth


def _model():
    free, thin, lab, truth = _plan()
    clear = cv2.distanceTransform(free.view(np.uint8), cv2.DIST_L2, 5)
    corr = np.isin(thin, [1, 2])
    walkable = clear * M >= ROBOT_M
    node_px, node_deg, branches = centre_lines(corr, M, walkable=walkable & corr)
    k, p = truth["room"]
    top = build_topology(branches, node_px, node_deg, scale=Scale(M, SHAPE[0]),
                         clearance_px=clear, free=free, labels=lab,
                         space_ids={1: "S1", 2: "S2", 3: "S3"}, corridor_labels={1, 2},
                         doors=[DoorIn(truth["door"], 0.9, (2, 3))],
                         rooms=[RoomIn(k, "S3", "room", p)],
                         entrances=[("EN1", "entrance", truth["entrance"])],
                         robot_radius_m=ROBOT_M)
    return top, truth, free, lab


def _door(top, centre):
    d = min(top.doors.values(), key=lambda d: math.dist(d.centre_px, centre))
    assert math.dist(d.centre_px, centre) * M < 0.3, (d, centre)
    return d


def test_the_door_hangs_on_the_line_beside_it_across_two_spaces():
    top, truth, _, _ = _model()
    d = _door(top, truth["door"])
    x, y = top.nodes[d.node].px
    # abreast of the door on the corridor's centre line: its foot straight across
    assert abs(y - truth["row"]) * M < 0.3, (d, top.nodes[d.node])
    assert abs(x - truth["door"][0]) * M < 0.5, (d, top.nodes[d.node])
    assert top.nodes[d.node].space == "S2", top.nodes[d.node]


def test_the_route_to_the_room_goes_straight_along_the_corridor():
    from kbs.engine import infer_routes
    from kbs.rulebase import load_rules

    top, truth, free, lab = _model()
    k, p = truth["room"]
    spaces = {"S3": Space("S3", "room", "room", 3, p, 9.0, (), (), top.room_nodes[k]),
              "S1": Space("S1", "corridor", "corridor", 1, truth["entrance"], 19.0),
              "S2": Space("S2", "corridor", "corridor east", 2, (300.0, 150.0), 25.0)}
    ent = Entrance("EN1", "entrance", truth["entrance"], top.entrance_nodes["EN1"])
    m = PlanModel(name="two spaces", source="<test>", shape=SHAPE, scale=Scale(M, SHAPE[0]),
                  robot_radius_m=ROBOT_M, nodes=top.nodes, edges=top.edges, doors=top.doors,
                  spaces=spaces, corridors=top.corridors, turnings=top.turnings,
                  junctions=top.junctions, entrances={"EN1": ent}, labels=lab)
    ans, = infer_routes(m, [(ent.node, top.room_nodes[k])], load_rules())
    text = ans.text()
    assert ans.nodes and ans.nodes[-1] == top.room_nodes[k], text
    assert ans.turns == 0, text
    td = ans.target_door
    assert td is not None and td.door == _door(top, truth["door"]).id, text
    assert (td.side, td.ordinal) == ("left", 1), text
    # the walk along the corridor: from the entrance to abreast of the door
    want = (truth["door"][0] - truth["entrance"][0]) * M
    walk = sum(s.distance_m for s in ans.steps if s.kind != "arrive")
    assert abs(walk - want) <= 1.0, (walk, want, text)
    # never past the door and back: the walked path stays west of the door's far jamb + 1 m
    far = max(x for x, _ in ans.waypoints_px)
    assert (far - (truth["door"][0] + DOOR / 2)) * M <= 1.0, (far, text)
