"""Corners only the walked path makes are told (issue 11: "a walk with no decision is one
step however the centre line bends", and every corner the walker turns at has its word).

The steps come from the centre line's bends, checked against the walked path. Where the
centre line has no bend a walker would know, the walker's turn went untold: a turn round a
wall inside a big room crossed along its star of edges (stage889 room AA -> E: "leave AA,
turn normal left and go 21 m" for a walk that turns right 100 degrees 10 m on), a hall
crossed corner to corner (office_a room L -> S), a scanned map's axis spiking off the
corridor and back (lab_a_scan room AA -> AS: +162, -25, +83, +50 summed to "turn normal
left" where the walker turns right twice), an Open-RMF lane from a room's node through its
door (hotel #L2-10: no turn out of the door). kbs.walked.corners finds the walked path's
corners; kbs.directions.tell_walked_corners tells each one no step tells.

Walked paths here are hand-made polylines (pixels ``(x, y)``, rows down, so a positive
angle turns right; 0.05 m/px); the end-to-end case is a generated plan with the Open-RMF
hotel's graph (tests/test_building_far_door.py's layout, on one level) and its truth.
"""

from __future__ import annotations

import numpy as np
from dataclasses import replace
import pytest

from helpers_suite import band_word
from kbs.directions import Instruction, drop_walked_straight, tell_walked_corners
from kbs.rulebase import load_rules
from kbs.walked import Walked, corners, door_alongside, heading_change

RULES = load_rules()
MPP = 0.05
SETTLE = RULES.decision("settle_m")
MIN_DEG = RULES.decision("walked_corner_deg")
NEAR = max(SETTLE, RULES.decision("merge_max_m"))
MARGIN = RULES.decision("walked_margin_deg")


def _walk(points_m) -> Walked:
    px = np.asarray(points_m, dtype=float) / MPP
    length = float(np.sum(np.hypot(*np.diff(px, axis=0).T))) * MPP
    return Walked(px=px, length_m=length, node_m=np.zeros(0), node_px=np.zeros((0, 2)))


# -- the walked path's corners -------------------------------------------------------------

def test_a_right_angle_is_one_corner_where_the_walker_turns():
    # east 10 m, then south (rows down: a right turn) 10 m
    found = corners(_walk([(0, 0), (10, 0), (10, 10)]), MPP, SETTLE, MIN_DEG)
    assert len(found) == 1
    at, angle = found[0]
    assert at == pytest.approx(10.0, abs=0.01) and angle == pytest.approx(90.0, abs=0.5)


def test_a_corner_rounded_in_two_vertices_is_one_corner_of_their_sum():
    # the taut path rounds a 150-degree corner in two vertices 1 m apart
    v = np.array([np.cos(np.radians(75)), np.sin(np.radians(75))])
    p1 = np.array([10.0, 0.0])
    p2 = p1 + v * 1.0
    p3 = p2 + np.array([np.cos(np.radians(150)), np.sin(np.radians(150))]) * 8.0
    found = corners(_walk([(0, 0), tuple(p1), tuple(p2), tuple(p3)]), MPP, SETTLE, MIN_DEG)
    assert len(found) == 1 and found[0][1] == pytest.approx(150.0, abs=25.0)


def test_two_corners_held_apart_are_two_and_slants_are_none():
    # right, 4 m, right: two corners; a 20-degree slant round a pillar: none
    two = corners(_walk([(0, 0), (10, 0), (10, 4), (0, 4)]), MPP, SETTLE, MIN_DEG)
    assert [round(a) for _, a in two] == [90, 90]
    slant = np.array([np.cos(np.radians(20)), np.sin(np.radians(20))]) * 6.0
    none = corners(_walk([(0, 0), (10, 0), tuple(np.array([10.0, 0]) + slant)]), MPP, SETTLE,
                   MIN_DEG)
    assert none == []


def test_two_rights_a_metre_apart_are_past_a_half_turn_and_never_told_as_a_reversal():
    # east 10 m, south 1 m, west 8 m: one corner of +180, not -180 (the way is kept)
    found = corners(_walk([(0, 0), (10, 0), (10, 1), (2, 1)]), MPP, SETTLE, MIN_DEG)
    assert len(found) == 1 and found[0][1] == pytest.approx(180.0, abs=1.0)
    # suite s121 A1: a right through a door and the veer right to the target's door 1 m
    # on were a walked -176; told, "turn hard left through the door" sent the walker back
    out = _tell([], [(20.0, 184.0)])
    assert out == []


# -- telling them --------------------------------------------------------------------------

NODES = [f"N{i}" for i in range(8)]
# walked metres to each route position: the origin room's node, its door (the walk's
# start), four corridor nodes, the target's door (the arrival), the target's node
STATION = [0.0, 2.0, 8.0, 14.0, 20.0, 26.0, 32.0, 35.0]


def _at(i: int) -> float:
    return STATION[i]


def _turn(i: int, angle: float, kind: str = "turn", decision: str = "") -> Instruction:
    return Instruction(index=i, node=NODES[i], angle_deg=angle, kind=kind,
                       bends=((NODES[i], angle),), decision=decision)


def _tell(instr, found, door_m=None):
    return tell_walked_corners(instr, found, _at, NODES, 1, 6, NEAR, SETTLE, MARGIN,
                               door_m=door_m)


def test_a_corner_no_step_tells_is_a_turn_told_where_the_walker_turns():
    out = _tell([_turn(3, -90.0)], [(14.5, -88.0), (23.0, 95.0)])
    assert [(x.node, x.kind, round(x.angle_deg)) for x in out] == \
        [("N3", "turn", -90), ("N4", "turn", 95)]
    new = out[1]
    # the step's distances run to the corner, 3 m past N4's station
    assert new.rule == "walked-only" and new.at_m == pytest.approx(23.0)
    assert band_word(RULES, new.angle_deg) == "normal right"


def test_two_turns_a_metre_apart_tell_the_one_corner_the_walk_rounds_them_in():
    instr = [_turn(3, 89.0), Instruction(index=4, node="N4", angle_deg=91.0, kind="turn",
                                         bends=(("N4", 91.0),), at_m=15.0)]
    out = _tell(instr, [(14.5, 121.0)])
    assert out == instr


def test_one_turn_does_not_tell_two_corners_held_four_metres_apart():
    out = _tell([_turn(3, 91.0)], [(14.0, 91.0), (18.0, 88.0)])
    assert [(x.node, round(x.angle_deg)) for x in out] == [("N3", 91), ("N4", 88)]
    assert out[1].at_m == pytest.approx(18.0)


def test_a_turn_the_other_way_with_no_corner_of_its_own_is_told_the_walkers_way():
    # lab_a_scan AA -> AS: the centre line's bends summed -91 where the walker turns +91
    out = _tell([_turn(3, -91.0)], [(14.2, 91.0)])
    assert [(x.node, x.kind, round(x.angle_deg), x.rule) for x in out] == \
        [("N3", "turn", 91, "walked-only")]


def test_a_turn_the_same_way_by_too_little_is_told_the_walkers_angle_not_twice():
    # office_a S -> J: a jog through a door told -32 where the walker turns -65 1.3 m on;
    # a second "turn normal left" 1 m after the door's would tell one corner twice
    instr = [_turn(3, -32.0, decision="door")]
    out = _tell(instr, [(15.3, -65.0)])
    assert [(x.node, x.kind, round(x.angle_deg), x.decision) for x in out] == \
        [("N3", "turn", -65, "door")]


def test_a_junction_passed_straight_on_where_the_walker_turns_is_that_turn():
    out = _tell([_turn(4, 2.0, kind="continue", decision="junction")], [(21.0, -70.0)])
    assert [(x.node, x.kind, round(x.angle_deg), x.decision) for x in out] == \
        [("N4", "turn", -70, "junction")]


def test_the_veer_into_the_target_door_and_corners_in_the_origin_room_are_not_asked():
    # 1 m before the arrival (station 32), and 1 m out of the origin's node (the door at 2 m
    # is the start: corners within settle_m of it are the leave turn's, earlier ones the
    # room's own)
    assert _tell([], [(31.0, 80.0)]) == []
    assert _tell([], [(-0.5, 60.0)]) == []


def test_a_leave_turn_the_centre_line_misses_is_told_from_the_corner_at_the_door():
    out = _tell([], [(2.6, 72.0)])
    assert [(x.node, x.kind, round(x.angle_deg)) for x in out] == [("N1", "leave", 72)]
    # a leave turn already told is the corner's, whatever the walked angle says
    told = [_turn(1, 65.0, kind="leave", decision="door")]
    assert _tell(told, [(2.6, 72.0)]) == told


def test_a_door_metres_before_the_start_node_leaves_the_start_nodes_corner_a_turn():
    # an Open-RMF lane from the room's node through its door at 2.6 m to a junction at
    # 8 m (the walk's start): out of the door right, at the junction left
    out = tell_walked_corners([], [(2.6, 78.0), (8.5, -79.0)], _at, NODES, 2, 6, NEAR, SETTLE,
                              MARGIN, door_m=2.6)
    assert [(x.node, x.kind, round(x.angle_deg)) for x in out] == \
        [("N2", "leave", 78), ("N2", "turn", -79)]


def test_the_last_corner_to_a_door_in_the_wall_alongside_is_the_arrivals():
    # a concourse hugged along its south side, then crossed to a door in its north wall
    # ahead on the left: the walker is still passing the doors on their left
    out = tell_walked_corners([], [(20.0, -60.0)], _at, NODES, 1, 6, NEAR, SETTLE, MARGIN,
                              approach=lambda s: -1)
    assert out == []
    # ... unless it is another wall (round a corner), or on the other side: then a turn
    for side in (0, 1):
        out = tell_walked_corners([], [(20.0, -60.0)], _at, NODES, 1, 6, NEAR, SETTLE,
                                  MARGIN, approach=lambda s: side)
        assert [(x.node, round(x.angle_deg)) for x in out] == [("N4", -60)]


def test_door_alongside_needs_the_wall_along_the_way_and_open_space_to_it():
    # a 10 x 6 m hall (label 1) in a wall of label 0; the walker heads east along its south
    # side (y = 5 m); a door in the north wall (y = 0) 8 m along, its normal south (into
    # the hall) is alongside; a door in the east wall, normal west, is not (round a corner)
    labels = np.zeros((int(6.4 / MPP), int(10.4 / MPP)), np.int32)
    labels[int(0.2 / MPP):int(6.2 / MPP), int(0.2 / MPP):int(10.2 / MPP)] = 1
    w = _walk([(0.5, 5.0), (6.0, 5.0), (8.0, 0.4)])
    north = (8.0 / MPP, 0.2 / MPP)
    assert door_alongside(w, MPP, 5.5, SETTLE, labels, {1}, north, (0.0, 1.0)) == -1
    east = (10.2 / MPP, 3.0 / MPP)
    assert door_alongside(w, MPP, 5.5, SETTLE, labels, {1}, east, (-1.0, 0.0)) == 0
    # a wall between them: the door is in a wall the walker reaches round it
    labels[int(2.0 / MPP):int(2.3 / MPP), :] = 0
    assert door_alongside(w, MPP, 5.5, SETTLE, labels, {1}, north, (0.0, 1.0)) == 0


def test_a_shallow_turn_the_walker_does_not_make_is_none():
    # the walked path runs straight east; the centre line's room node off it gave +25 at
    # N3 (no decision there) and +28 at the door N4 (passed straight through)
    w = _walk([(0, 0), (40, 0)])

    def walked_turn(s, lo, hi):
        return heading_change(w, MPP, s, s, SETTLE / 2, SETTLE, lo, hi)

    instr = [_turn(3, 25.0), _turn(4, 28.0, decision="door"), _turn(5, 90.0)]
    out, dropped = drop_walked_straight(instr, [], _at, 6, walked_turn,
                                        RULES.turning_threshold_deg, MIN_DEG)
    assert [(x.node, x.kind) for x in out] == [("N4", "continue"), ("N5", "turn")]
    assert {d.rule for d in dropped} == {"walked-straight"} and len(dropped) == 2
    # a light turn the walked path makes stays
    bent = _walk([(0, 0), (14, 0), (34, 34 * np.tan(np.radians(25)))])

    def bent_turn(s, lo, hi):
        return heading_change(bent, MPP, s, s, SETTLE / 2, SETTLE, lo, hi)

    out, _ = drop_walked_straight([_turn(3, 25.0)], [], _at, 6, bent_turn,
                                  RULES.turning_threshold_deg, MIN_DEG)
    assert [(x.node, x.kind) for x in out] == [("N3", "turn")]


def test_a_sharper_centre_line_turn_the_walk_does_not_make_is_none_where_it_is_measured():
    """stage889 W -> AG: perception split a passage at its bend with a doorway, and the
    centre line turned +42 through it ("turn normal right through the door") where the
    walker walks on, bending +13. A turn of walked_corner_deg or more goes only where the
    walk is measured in whole chords both sides (1.5 x settle_m): at the arrival a chord
    cut short reads a real corner as straight (a loop's last corner 1 m before the door)."""
    w = _walk([(0, 0), (40, 0)])

    def walked_turn(s, lo, hi):
        return heading_change(w, MPP, s, s, SETTLE / 2, SETTLE, lo, hi)

    def drop(instr, end=6):
        return drop_walked_straight(instr, [], _at, end, walked_turn,
                                    RULES.turning_threshold_deg, MIN_DEG,
                                    measured_m=1.5 * SETTLE)

    sharp = MIN_DEG + 2.0
    out, dropped = drop([_turn(3, sharp, decision="door")])
    assert [(x.node, x.kind) for x in out] == [("N3", "continue")]
    assert [d.rule for d in dropped] == ["walked-straight"]
    assert dropped[0].angle_deg == sharp and abs(dropped[0].walked_deg) < 1.0
    # the same turn 2 m before the arrival is kept: its chord after is cut short
    out, dropped = drop([_turn(3, sharp, decision="door")], end=3)
    assert [(x.node, x.kind) for x in out] == [("N3", "turn")] and dropped == []
    out, dropped = drop([_turn(3, sharp, decision="door"),
                         replace(_turn(4, 90.0), at_m=STATION[3] + 2.0)])
    assert [(x.node, x.kind) for x in out] == [("N3", "turn"), ("N4", "turn")]
    # and one that the walk turns with is kept wherever it is
    leg = 20 * np.array([np.cos(np.radians(60)), np.sin(np.radians(60))])
    bent = _walk([(0, 0), (14, 0), (14 + leg[0], leg[1])])

    def bent_turn(s, lo, hi):
        return heading_change(bent, MPP, s, s, SETTLE / 2, SETTLE, lo, hi)

    out, _ = drop_walked_straight([_turn(3, 60.0)], [], _at, 6, bent_turn,
                                  RULES.turning_threshold_deg, MIN_DEG, measured_m=1.5 * SETTLE)
    assert [(x.node, x.kind) for x in out] == [("N3", "turn")]


def test_the_chord_before_a_turn_starts_after_the_corner_the_leave_tells():
    """floor302 Y -> AE: out of a closet's door the walker goes 1.4 m east and turns south
    (the leave turn at the door's node tells that corner); at a door 2.4 m down the
    straight south leg the centre line bent +25. Measured from the door's node, the chord
    before took in the corner (+48, kept: "turn light right through the door"); it starts
    at the corner, so the walker passes the door straight on."""
    w = _walk([(0, 0), (2.7, 0), (2.7, 10)])

    def walked_turn(s, lo, hi):
        return heading_change(w, MPP, s, s, SETTLE / 2, SETTLE, lo, hi)

    def drop(corners, angle=25.0):
        instr = [replace(_turn(1, 173.0, kind="leave", decision="door"), at_m=1.3),
                 replace(_turn(2, angle, decision="door"), at_m=5.1)]
        out, _ = drop_walked_straight(instr, [], _at, 6, walked_turn,
                                      RULES.turning_threshold_deg, MIN_DEG,
                                      measured_m=1.5 * SETTLE, corners=corners)
        return [(x.node, x.kind) for x in out]

    found = [c for c, _ in corners(w, MPP, SETTLE, MIN_DEG)]
    assert found == [pytest.approx(2.7, abs=0.05)]
    assert drop(found) == [("N1", "leave"), ("N2", "continue")]
    assert drop([]) == [("N1", "leave"), ("N2", "turn")]
    # a corner nearest the turn itself is its own: the chords are not stopped there (a
    # sharper turn stopped 0.5 m on would not be measured at all)
    w = _walk([(0, 0), (0, 10)])
    assert drop([4.6], MIN_DEG + 5.0) == [("N1", "leave"), ("N2", "continue")]


def test_a_turn_that_tells_one_corner_alone_is_placed_where_the_walker_turns():
    """lab_a_scan AA -> AS: two rights of the walked path 2.9 m apart, told by turns at
    nodes 1.5 m apart ("turn normal right and go 1 m"): each turn is placed at its corner,
    so the walk between them reads 3 m. A corner past the next step is not taken (no step
    reordered), and a turn near two corners the same way keeps its node."""
    from kbs.directions import SHORT_WALK_M, place_at_corners

    instr = [_turn(3, 130.0), _turn(4, 50.0)]        # nodes at 14 and 20 m
    found = [(12.5, 87.0), (21.4, 85.0)]
    out = place_at_corners(instr, found, _at, 6, NEAR, SHORT_WALK_M)
    assert [(x.node, x.at_m) for x in out] == [("N3", 12.5), ("N4", 21.4)]
    assert [x.angle_deg for x in out] == [130.0, 50.0]
    # the steps' distances follow: 8.9 m between the turns, not 6
    assert out[1].at_m - out[0].at_m == pytest.approx(8.9)
    # a corner the other way, or beyond the door passed next, stays where it is told
    door = _turn(4, 0.0, kind="continue", decision="door")
    out = place_at_corners([_turn(3, 90.0), door], [(20.5, 90.0)], _at, 6, NEAR, SHORT_WALK_M)
    assert out[0].at_m is None
    out = place_at_corners([_turn(3, -90.0)], [(15.5, 90.0)], _at, 6, NEAR, SHORT_WALK_M)
    assert out[0].at_m is None
    # two corners the same way either side of one turn: it tells neither alone
    out = place_at_corners([_turn(3, 90.0)], [(12.8, 45.0), (15.2, 45.0)], _at, 6, NEAR,
                           SHORT_WALK_M)
    assert out[0].at_m is None


def test_a_left_at_the_door_before_the_veer_into_the_target_is_told_there():
    """willow P -> AN: after a right 3 m before it (a bend the walk rounds under
    walked_corner_deg) the walker turns -53 at the door they pass (N4, 20 m) and +88 into
    the target's door 1.5 m before the arrival (26 m). The target's door lies on the left
    of the heading before the -53 (the door-alongside test says so), but a corner follows
    it before the arrival: it is no approach. The "continue" at the door, nearer than the
    right turn, becomes the left; the right stays a right."""
    right = replace(_turn(3, 95.0), at_m=17.0)
    door = _turn(4, 4.0, kind="continue", decision="door")
    found = [(20.2, -53.0), (24.5, 88.0)]

    def tell(found, approach):
        return [(x.node, x.kind, round(x.angle_deg)) for x in tell_walked_corners(
            [right, door], found, _at, NODES, 1, 5, NEAR, SETTLE, MARGIN, approach=approach)]

    told = [("N3", "turn", 95), ("N4", "turn", -53)]
    assert tell(found, approach=lambda s: -1) == told
    assert tell(found, approach=None) == told
    # with nothing after it, the same corner is the approach to a door alongside: untold
    assert tell(found[:1], approach=lambda s: -1) == [("N3", "turn", 95), ("N4", "continue", 4)]


def test_a_bend_inside_the_room_is_no_leave_turn_when_the_walker_steps_out_straight():
    """office_a T -> M: T's door is in the room's corner and opens north onto the
    corridor the walker walks on north; the walked path bends +41 at the door (from the
    room's node to its door, then north). Measured from the way the door faces the
    walker's turn out is straight (no leave step was made): that bend is no leave turn.
    Without that measure it is the leave turn's corner, told (an Open-RMF lane through a
    door, the hotel's suites)."""
    found = [(2.4, 41.0)]
    told = _tell([], found)
    assert [(x.node, x.kind, round(x.angle_deg)) for x in told] == [("N1", "leave", 41)]
    out = tell_walked_corners([], found, _at, NODES, 1, 6, NEAR, SETTLE, MARGIN,
                              leave_straight=True)
    assert out == []


# -- end to end: the Open-RMF hotel's lane from a room's node, on one plan -----------------

def test_out_of_a_door_on_a_lane_from_the_rooms_node_both_turns_are_told():
    """Room 101's node joined to the junction of corridors A and B by one doorway edge
    through its door (the door no node: the hotel's suite #L2-10), on one plan: out of the
    door facing north the walker turns right, walks 6 m east and turns left up B. The centre
    line runs straight from the node to the junction and on north: "start at 101 and go 15
    m" told neither turn."""
    from test_building_far_door import _building, _truth
    from kbs.engine import infer_routes

    tr, levels, _, _, j, b, lift = _building()
    leave, at_j, _ = _truth(tr, b, lift)
    f0 = levels[0]
    room = next(s.node for s in f0.spaces.values() if s.name == "101")
    for name in ("106", "107"):
        target = next(s.node for s in f0.spaces.values() if s.name == name)
        ans = infer_routes(f0, [(room, target)], RULES)[0]
        assert ans.steps[0].direction == "start" and \
            band_word(RULES, ans.steps[0].angle_deg) == band_word(RULES, leave), ans.text()
        turns = [s for s in ans.steps if s.kind == "turn"]
        assert [s.direction for s in turns] == [band_word(RULES, at_j)], ans.text()
        assert turns[0].node == j, ans.text()
        # the walk out of the room to the junction's corner: the door and 6 m on
        assert ans.steps[0].distance_m > 8.0, ans.text()
        assert ans.turns == len(turns), ans.text()
