"""Where the walker turns, not where the centre line does (issue 11, the audit of the public
real plans, F4 and F5; docs/angles.md, "Where the door count restarts and how the leave
turn is measured").

* F5 (willow room AH -> AY): a room's door whose foot on the corridor's centre line falls a
  few pixels beside a junction. The centre line's first hop from the door node (0.2-0.3 m)
  heads along the corridor, then turns back down the side corridor straight ahead. The
  leave turn was measured onto that hop ("Leave R, turn normal right") and the walker,
  told to turn right at the door and then right at the corner, walked the wrong way. The
  truth: stepping out of the door the walker faces down the side corridor and walks on; the
  corner 6 m on is the route's one turn, right.
* F4 (willow room AZ -> BA): the count of doors on the last stretch restarted at the route
  node where the centre line turns (a junction of a hall's medial axis, metres before the
  corner the walker turns at along the hall's wall), so a door the walker passes before
  turning was counted after the turn. The truth: a door in the wall along the way before
  the corner is passed before the turn; the target door in the next leg is the first on its
  side after it.

Plans generated box by box (tests/helpers_boxes.py) with their truth, at 0.05 m/px (col
right, row down), through perception's real stage functions
(:func:`perception.pipeline.centre_lines`, :func:`perception.topology.build_topology`) and the
rule engine (:func:`kbs.engine.infer_routes`)."""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest

from cognitive_map import Entrance, PlanModel, Scale, Space
from helpers_boxes import box_canvas
from kbs import doors as doormod
from kbs.engine import infer_routes
from kbs.rulebase import load_rules
from perception.pipeline import centre_lines
from perception.topology import DoorIn, RoomIn, build_topology

M = 0.05
ROBOT_M = 0.25
WALL = 4          # px: 0.2 m
DOOR = 18         # px: 0.9 m
RULES = load_rules()


def _model(shape, boxes, gaps, rooms, entrance):
    """A plan model perceived from ``boxes`` (c0, c1, r0, r1, label; label 1 the corridor
    space) and door ``gaps`` (c0, c1, r0, r1, label of the room), ``rooms`` name -> (label,
    label point): the stage functions, as perception runs them."""
    free, lab, box = box_canvas(shape)
    for b in boxes:
        box(*b)
    thin = lab.copy()        # as perception thins: the door pixels in no space yet
    for a, z, p, q, k in gaps:
        free[p:q, a:z] = True
        lab[p:q, a:z] = k
    centre = {k: ((a + z) / 2, (p + q) / 2) for a, z, p, q, k in gaps}
    clear = cv2.distanceTransform(free.view(np.uint8), cv2.DIST_L2, 5)
    corr = thin == 1
    node_px, node_deg, branches = centre_lines(corr, M, walkable=(clear * M >= ROBOT_M) & corr)
    doors = [DoorIn(centre[k], 0.9, (1, k)) for k, _ in rooms.values()]
    rooms_in = [RoomIn(k, f"S{k}", name, p) for name, (k, p) in rooms.items()]
    labels = {1: "S1"} | {k: f"S{k}" for k, _ in rooms.values()}
    top = build_topology(branches, node_px, node_deg, scale=Scale(M, shape[0]),
                         clearance_px=clear, free=free, labels=lab, space_ids=labels,
                         corridor_labels={1}, doors=doors, rooms=rooms_in,
                         entrances=[("EN1", "entrance", entrance)], robot_radius_m=ROBOT_M)
    spaces = {f"S{k}": Space(f"S{k}", "room", name, k, p, 12.0, (), (), top.room_nodes[k])
              for name, (k, p) in rooms.items()}
    spaces["S1"] = Space("S1", "corridor", "corridor", 1, entrance, 50.0)
    ent = Entrance("EN1", "entrance", entrance, top.entrance_nodes["EN1"])
    m = PlanModel(name="corner", source="<test>", shape=shape, scale=Scale(M, shape[0]),
                  robot_radius_m=ROBOT_M, nodes=top.nodes, edges=top.edges, doors=top.doors,
                  spaces=spaces, corridors=top.corridors, turnings=top.turnings,
                  junctions=top.junctions, entrances={"EN1": ent}, labels=lab)
    return m, top, centre


# ---------------------------------------------------------------------------------- F5

F5_SHAPE = (360, 400)
F5_CORNER = (220.0, 280.0)     # the side corridor's corner: its centre lines' crossing


def _f5(off_px: int):
    """A corridor east-west (2 m, rows 100..140), a side corridor south from it (cols
    200..240) that turns west 6 m on (rows 260..300), room R north of the corridor with its
    door in the corridor's north wall ``off_px`` east of the side corridor's centre line
    (col 220), room T south of the west leg. The walker leaves R facing south, straight
    into the side corridor, and turns right (west) at its corner."""
    boxes = [(10, 370, 100, 140, 1), (200, 240, 140, 300, 1), (60, 200, 260, 300, 1),
             (180, 260, 36, 96, 2), (80, 140, 304, 350, 3)]
    gaps = [(220 + off_px - DOOR // 2, 220 + off_px + DOOR // 2, 96, 100, 2),
            (100, 100 + DOOR, 300, 304, 3)]
    rooms = {"R": (2, (220.0, 66.0)), "T": (3, (110.0, 327.0))}
    return _model(F5_SHAPE, boxes, gaps, rooms, (12.0, 120.0))


@pytest.mark.parametrize("off_px", [-6, -4, 4, 6], ids=lambda o: f"door foot {o * M:+.2f} m")
def test_the_leave_turn_is_onto_the_heading_kept_past_a_short_hop(off_px):
    m, top, _ = _f5(off_px)
    # the plan as the audit found it: the door's node a short hop (< settle_m) beside the
    # junction of the side corridor
    door = next(d for d in m.doors.values() if "S2" in d.spaces)
    junction = min((n for n in m.nodes.values() if n.kind == "junction"),
                   key=lambda n: math.dist(n.px, m.nodes[door.node].px))
    hop_m = math.dist(junction.px, m.nodes[door.node].px) * M
    assert 0.05 < hop_m < RULES.decision("settle_m"), hop_m
    ans = infer_routes(m, [(top.room_nodes[2], top.room_nodes[3])], RULES)[0]
    first = ans.steps[0]
    # the truth: out of the door facing south, down the side corridor: no turn at the door
    assert first.kind == "walk" and " turn " not in f" {first.text} ", ans.text()
    # the corner 6 m on (south -> west: right) is the route's one turn, a step of its own
    turns = [s for s in ans.steps if s.kind == "turn"]
    assert len(turns) == 1 and ans.turns == 1, ans.text()
    corner = m.nodes[turns[0].node].px
    assert math.dist(corner, F5_CORNER) * M < 1.5, (turns[0].node, corner, ans.text())
    assert turns[0].angle_deg > 0 and "right" in turns[0].text, ans.text()
    # the target door, in the west leg's south wall, is on the left walking west
    assert ans.target_door.side == "left" and ans.target_door.ordinal == 1, ans.text()


def test_a_leave_turn_along_the_corridor_is_kept():
    """The control: to a room along the corridor (east, 5 m beyond the side corridor) the
    walker leaving R does turn (left, east) at the door: the heading along the corridor is
    kept for more than settle_m."""
    m, top, centre = _f5(4)
    east = min((n for n in m.nodes.values() if n.kind == "dead_end"),
               key=lambda n: -n.px[0])
    ans = infer_routes(m, [(top.room_nodes[2], east.id)], RULES)[0]
    first = ans.steps[0]
    assert first.text.startswith("Leave R, turn ") and "left" in first.text.split(" and go ")[0], \
        ans.text()


# ---------------------------------------------------------------------------------- F4

F4_SHAPE = (420, 500)
SX0 = 40                       # the south leg: cols 40..80, its centre line col 60


def _f4():
    """A corridor 2 m wide (rows 60..100) from the entrance at col 480 west to col 40, a
    hall 8 m x 6 m open to it along its south side (cols 120..280, rows 100..220: the
    corridor's centre line dips into it), a south leg 2 m wide (cols 40..80) from the
    corridor's west end; room O north of the corridor's east end (the walk's origin), room
    P north of its west end with its door at col 100 (2 m east of the corner the walker
    turns at, 4 m west of the hall), room T west of the south leg (the target). The walker
    walks west along the corridor (past the hall's opening, straight) and turns left
    (south) at the corridor's end."""
    r0, r1 = 60, 100
    boxes = [(SX0, 480, r0, r1, 1), (120, 280, r1, 220, 1), (SX0, SX0 + 40, r1, 380, 1),
             (400, 460, 0, r0 - WALL, 2), (0, SX0 - WALL, 260, 330, 3),
             (SX0, SX0 + 140, 0, r0 - WALL, 4)]
    gaps = [(421, 439, r0 - WALL, r0, 2), (SX0 - WALL, SX0, 286, 304, 3),
            (91, 109, r0 - WALL, r0, 4)]
    rooms = {"O": (2, (430.0, 28.0)), "T": (3, (18.0, 295.0)), "P": (4, (110.0, 28.0))}
    return _model(F4_SHAPE, boxes, gaps, rooms, (478.0, 80.0))


def test_the_count_restarts_at_the_walked_corner_not_at_a_hall_node_before_it():
    m, top, centre = _f4()
    ans = infer_routes(m, [(top.room_nodes[2], top.room_nodes[3])], RULES)[0]
    nodes, path = list(ans.nodes), [tuple(p) for p in ans.waypoints_px]
    end = doormod.approach_end(m, nodes)
    p_door = next(d for d in m.doors.values() if "S4" in d.spaces)
    t_door = doormod.target_door(m, nodes, end)
    assert t_door is not None and "S3" in t_door.spaces
    # the truth: the walker turns at the south leg (col 60); room P's door (col 100) is in
    # the north wall of the way before, on the right walking west, passed before the turn
    assert p_door.centre_px[0] > SX0 + 20 + 20
    # the hall's centre-line node (the widest clearance on the route, metres before the
    # corner) and the corner's own node
    hall = max(range(len(nodes)), key=lambda i: m.nodes[nodes[i]].clearance_m)
    corner = min(range(len(nodes)), key=lambda i: math.dist(m.nodes[nodes[i]].px,
                                                            (SX0 + 20.0, 80.0)))
    assert m.nodes[nodes[hall]].px[0] - p_door.centre_px[0] > 2.0 / M, m.nodes[nodes[hall]]
    for restart in (hall, corner):
        labels = {p.door: p.label for p in doormod.passed_doors(m, nodes, {restart}, path=path)}
        # counted from the corner the walker turns at, wherever the route's turn is told:
        # the target is the 1st door on the right of the south leg (west wall, walking
        # south), P's door one of the way before it
        assert labels.get(t_door.id) == "R1", (restart, labels)
        along = doormod.doors_along_path(m, nodes, path, {restart}, end, t_door)
        stretch = {p.door: p.stretch for p in along}
        assert stretch.get(p_door.id) == 0 and stretch[t_door.id] == 1, (restart, along)
    # the engine's answer says so too
    assert ans.target_door.side == "right" and ans.target_door.ordinal == 1, ans.text()


def test_the_walked_corner_is_where_the_walked_path_turns():
    """:func:`kbs.doors.walked_corner` on a right-angled taut path: the corner's station,
    from a node's station metres before it; a straight path, or a bend the other way than
    the route's turn, keeps the node's station."""
    path = [(0.0, 0.0), (100.0, 0.0), (100.0, 80.0)]
    cum = doormod._path_cum(path)
    # rows down: east then south is a right turn (+1)
    assert doormod.walked_corner(path, cum, 52.0, 0.0, 180.0, 1.0) == pytest.approx(100.0)
    assert doormod.walked_corner(path, cum, 99.5, 0.0, 180.0, 1.0) == pytest.approx(99.5)
    # a route turning left there: the path's right bend is no corner of that turn
    assert doormod.walked_corner(path, cum, 52.0, 0.0, 180.0, -1.0) == pytest.approx(52.0)
    straight = [(0.0, 0.0), (100.0, 2.0), (200.0, 0.0)]
    assert doormod.walked_corner(straight, doormod._path_cum(straight), 52.0, 0.0, 200.0,
                                 1.0) == pytest.approx(52.0)
