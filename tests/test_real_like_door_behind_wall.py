"""A door the corridor's nearest centre line cannot see: a wall bar between (issue 11, the
audit of the public real plans: floor848, entrance -> room A).

floor848 (an open office, mlstruct) has room A above a wall bar along the corridor; the
room's door D5 is a gap in its WEST wall, just above the bar's end, opening onto a bay of
the corridor space beside the room, not onto the corridor below the bar. The nearest
centre line to the door is the corridor's, 1.4 m off, through the bar: the door was
attached there, so the answer told its offset along the corridor and its side as if the
bar were not there, and the walked path went round into the room some other way.

The plan is generated here with its truth, at 0.05 m/px (col right, row down): a corridor
2 m wide and 16 m long (label 1), the entrance at its west end; north of it, open to it, a
bay 4 m wide and 3 m deep (label 1: part of the corridor space, as floor848's was); east of
the bay room A (label 2), 4 m x 3 m, its south wall a bar along the corridor and its west
wall shared with the bay, with a door 0.9 m wide at the west wall's south end, just above
the bar. A room south of the corridor (label 3, a door in the corridor's south wall) is the
plan's control: its door sees the corridor's line. The real stage functions run on it
(:func:`perception.pipeline.centre_lines`, :func:`perception.topology.build_topology`),
then the rule engine (:func:`kbs.engine.infer_routes`).

What must hold: every door's node is seen from the door (the straight line from the door
centre to its node inside the free space: no wall between them), so room A's door node is
not on the corridor's line under the bar; the engine's walked path to room A goes through its door;
the target door is told on the side of the walker that it is on (the truth: coming into
the bay from the corridor the door is in the bay's east wall, on the right; or ahead).
"""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest

from cognitive_map import Entrance, PlanModel, Scale, Space
from perception.pipeline import centre_lines
from perception.topology import DoorIn, RoomIn, build_topology
from helpers_boxes import box_canvas

M = 0.05
ROBOT_M = 0.25
WALL = 4          # px: 0.2 m
DOOR = 18         # px: 0.9 m
SHAPE = (200, 400)
# corridor: cols c0..c1, rows r0..r1 (exclusive ends): 16 x 2 m
CORR = (10, 370, 130, 170)


def _plan(bay_w_m: float = 4.0):
    """``(free, thin labels, labels, truth)``: labels 1 corridor (with its bay), 2 room A,
    3 the south room. ``truth``: per room ``(label, label point, door centre)``, the
    entrance, the bay's cols, the bar's cols and rows (c0, c1, r0, r1)."""
    free, lab, box = box_canvas(SHAPE)

    c0, c1, r0, r1 = CORR
    box(c0, c1, r0, r1, 1)
    deep = 60                                   # 3 m
    bw = int(round(bay_w_m / M))
    bx0, bx1 = 100, 100 + bw                    # the bay, open to the corridor below it
    box(bx0, bx1, r0 - deep, r0, 1)
    ax0, ax1 = bx1 + WALL, bx1 + WALL + 80      # room A, 4 m wide, behind the bar
    ay0, ay1 = r0 - deep, r0 - WALL             # the bar: rows ay1..r0, cols bx1..ax1
    box(ax0, ax1, ay0, ay1, 2)
    gaps = []
    # room A's door: in the west wall (cols bx1..ax0), at its south end just above the bar
    gaps.append((bx1, ax0, ay1 - DOOR, ay1, 2))
    # the south room and its door in the corridor's south wall
    box(200, 260, r1 + WALL, r1 + WALL + 50, 3)
    gaps.append((220, 220 + DOOR, r1, r1 + WALL, 3))
    thin = lab.copy()       # as perception thins: the door pixels in no space yet
    for a, z, p, q, k in gaps:
        free[p:q, a:z] = True
        lab[p:q, a:z] = k
    centre = [((a + z) / 2, (p + q) / 2) for a, z, p, q, _ in gaps]
    truth = {"rooms": {"A": (2, ((ax0 + ax1) / 2, (ay0 + ay1) / 2), centre[0]),
                       "south": (3, (230.0, r1 + WALL + 25.0), centre[1])},
             "entrance": (c0 + 2.0, (r0 + r1 - 1) / 2), "bay": (bx0, bx1),
             "bar": (bx1, ax1, ay1, r0)}
    return free, thin, lab, truth


def _model(bay_w_m: float = 4.0):
    free, thin, lab, truth = _plan(bay_w_m)
    clear = cv2.distanceTransform(free.view(np.uint8), cv2.DIST_L2, 5)
    corr = thin == 1
    walkable = clear * M >= ROBOT_M
    node_px, node_deg, branches = centre_lines(corr, M, walkable=walkable & corr)
    rooms = truth["rooms"]
    doors = [DoorIn(dc, 0.9, (1, k)) for name, (k, _, dc) in rooms.items()]
    rooms_in = [RoomIn(k, f"S{k}", name, p) for name, (k, p, _) in rooms.items()]
    top = build_topology(branches, node_px, node_deg, scale=Scale(M, SHAPE[0]),
                         clearance_px=clear, free=free, labels=lab,
                         space_ids={1: "S1", 2: "S2", 3: "S3"}, corridor_labels={1},
                         doors=doors, rooms=rooms_in,
                         entrances=[("EN1", "entrance", truth["entrance"])],
                         robot_radius_m=ROBOT_M)
    return top, truth, free, lab


def _door(top, centre):
    d = min(top.doors.values(), key=lambda d: math.dist(d.centre_px, centre))
    assert math.dist(d.centre_px, centre) * M < 0.3, (d, centre)
    return d


def _seen(free: np.ndarray, a, b) -> bool:
    """The straight line a -> b (``(col, row)`` px) inside the free space, every 0.5 px."""
    n = max(2, int(math.dist(a, b) * 2) + 1)
    for t in np.linspace(0.0, 1.0, n):
        x, y = a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t
        if not free[int(y + 0.5), int(x + 0.5)]:
            return False
    return True


@pytest.mark.parametrize("bay_w_m", [4.5, 5.0, 7.0, 8.0], ids=lambda w: f"bay {w} m")
def test_a_door_node_is_seen_from_its_door(bay_w_m):
    top, truth, free, _ = _model(bay_w_m)
    for name, (k, _, dc) in truth["rooms"].items():
        d = _door(top, dc)
        node = top.nodes[d.node]
        assert _seen(free, d.centre_px, node.px), \
            f"room {name}: door at {d.centre_px} hangs on node {node.px} behind a wall"
    # room A's door node is not under the bar (where the corridor's line runs below it)
    d = _door(top, truth["rooms"]["A"][2])
    x, y = top.nodes[d.node].px
    c0, c1, r0, r1 = truth["bar"]
    assert not (c0 - 2 <= x <= c1 + 2 and y >= r1), (d, top.nodes[d.node])


def _answers(bay_w_m: float):
    """The engine's answers entrance -> room A and entrance -> the south room, with the
    plan's free space and truth."""
    from kbs.engine import infer_routes
    from kbs.rulebase import load_rules

    top, truth, free, lab = _model(bay_w_m)
    spaces = {f"S{k}": Space(f"S{k}", "room", name, k, p, 12.0, (), (), top.room_nodes[k])
              for name, (k, p, _) in truth["rooms"].items()}
    spaces["S1"] = Space("S1", "corridor", "corridor", 1, truth["entrance"], 50.0)
    ent = Entrance("EN1", "entrance", truth["entrance"], top.entrance_nodes["EN1"])
    m = PlanModel(name="bar", source="<test>", shape=SHAPE, scale=Scale(M, SHAPE[0]),
                  robot_radius_m=ROBOT_M, nodes=top.nodes, edges=top.edges, doors=top.doors,
                  spaces=spaces, corridors=top.corridors, turnings=top.turnings,
                  junctions=top.junctions, entrances={"EN1": ent}, labels=lab)
    names = ["A", "south"]
    answers = infer_routes(m, [(ent.node, top.room_nodes[truth["rooms"][n][0]]) for n in names],
                           load_rules())
    return top, truth, free, dict(zip(names, answers))


@pytest.mark.parametrize("bay_w_m", [5.0, 8.0], ids=lambda w: f"bay {w} m")
def test_the_walk_to_the_room_behind_the_bar_goes_in_by_its_door(bay_w_m):
    """The engine's answer from the entrance to room A (and to the control room): it ends at
    the room, its walked path never crosses a wall and goes through the room's door (within
    half its width, 0.45 m, of its centre), and its target door is that door."""
    top, truth, free, answers = _answers(bay_w_m)
    for name, ans in answers.items():
        k, _, dc = truth["rooms"][name]
        assert ans.nodes and ans.nodes[-1] == top.room_nodes[k], (name, ans.nodes)
        w = [tuple(p) for p in ans.waypoints_px]
        for a, b in zip(w, w[1:]):
            assert _seen(free, a, b), (name, "walked path crosses a wall", a, b)
        near = min(_dist_to_segment(dc, a, b) for a, b in zip(w, w[1:])) * M
        assert near < 0.45, (name, "walked path misses the door by", near, ans.text())
        td = ans.target_door
        assert td is not None and td.door == _door(top, dc).id, (name, td)
    assert answers["south"].target_door.side == "right", answers["south"].text()


@pytest.mark.xfail(strict=False, reason=(
    "audit F1b, kbs (session 9, i11ahead: not fixed here): the walker walks straight into the "
    "door (walked heading -12 deg, the door's way into the room -17 deg at bay 5 m) but the door "
    "hangs on the bay's strand 2.5 m off, the centre line's last metres bend to that node (its "
    "line misses the door by 0.9 m at bay 5 m, 0.6 m at 8 m; its arrival 50 deg off the normal "
    "at 8 m), so kbs.doors.door_ahead says 'not ahead', and the side of a door walked into "
    "head-on is the sign of those 5 degrees: 'left'. Taking the walker's line and heading from "
    "the walked path instead fixes both widths but told 15 side doors of the held-out halls, "
    "concourses, loop and office 'ahead' (bench directions --seed 101, with a first form of "
    "the facing-door side rule: doors 754/758 -> 722/758): the truth's side there comes from the hall's way, which the walked path "
    "crossing the hall does not show. Also: the centre line's bend is told as 'turn normal "
    "right and go 3 m' (kbs/route_walk.py _round_corner_to_door keeps it)"))
@pytest.mark.parametrize("bay_w_m", [5.0, 8.0], ids=lambda w: f"bay {w} m")
def test_the_door_behind_the_bar_is_told_on_its_side(bay_w_m):
    """The truth: the walker crosses the bay towards room A's door, in the bay's east wall:
    the door is ahead (its wall faces them) or, coming up the bay, on the right."""
    top, truth, free, answers = _answers(bay_w_m)
    td = answers["A"].target_door
    assert td.side in ("right", "ahead"), (td, answers["A"].text())


def _dist_to_segment(p, a, b) -> float:
    a, b, p = np.asarray(a, float), np.asarray(b, float), np.asarray(p, float)
    d = b - a
    t = 0.0 if not d.any() else float(np.clip((p - a) @ d / (d @ d), 0.0, 1.0))
    return float(np.hypot(*(a + t * d - p)))


def test_a_facing_door_off_the_walkers_line_is_on_the_side_its_centre_lies():
    """floor848, entrance -> room A (audit F1b): the door's wall faces the walker (its normal
    0.7 degrees off their walked heading) and its centre lies 0.6 m right of their line,
    beyond the 0.5 m of the door ahead (doors.toml ahead_offset_m): it is on the right, not
    on the side of the 0.7 degrees ("the 1st door on your left" before). A door in a wall
    along the way keeps the side its wall lies on, and a facing door on the walker's line
    (not the door ahead for another reason) the side its wall lies on too."""
    from kbs.doors import target_side

    from kbs.rulebase import load_rules

    deg, _, off_m = load_rules().door_ahead
    off_px = off_m / M
    a, b = (0.0, 0.0), (20.0, 0.0)            # walking east (col right, row down)
    facing = (-1.0, 0.0123)                   # out of the opening towards the walker
    right, near = (40.0, 0.6 / M), (40.0, 0.2 / M)
    assert target_side(a, b, right, facing, deg, off_px) == "right"
    assert target_side(a, b, (40.0, -0.6 / M), (-1.0, -0.0123), deg, off_px) == "left"
    # on the line (0.2 m off): the side its wall lies on, as before
    assert target_side(a, b, near, facing, deg, off_px) == "left"
    # a side door (its normal across the walk, towards the walker) on the right
    assert target_side(a, b, right, (0.0, -1.0), deg, off_px) == "right"
