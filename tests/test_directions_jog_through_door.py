"""A centre line jogging through a door in a wall across the way is no turn, or one (issue
11; docs/angles.md "A jog through a door"; willow room AC -> V, "Turn normal right through
the door and go 1 m / Turn normal left and go 11 m" where the walker bears on through the
door, about +36).

Generated plan (``perception.synth``, a layout made here from its builder): corridor west
runs east 14 m from the entrance; beyond a 0.2 m wall across its east end, corridor east
runs on east 14 m, its centre line 1.2 or 1.3 m (``offset``) to the right (south) of the
first's; a door between the two corridors in that wall, where the corridors overlap (0.7 or
0.6 m wide, its normal east, along the way walked). Rooms 101-103 north of the west corridor, 104-106
south and 107-109 north of the east one. Perceived as the benchmark does, each room on the
east corridor asked from the entrance.

The truth: the walker walks east through the door and on: no turn ("go through the
door"), the target's door on its side, counted from the door passed through (the
generator's truth, ``side`` and ``ordinal``). (The generator's own route graph jogs from
the west corridor's line to the door's centre and on to the east corridor's, +80 and -80
degrees 0.6 m apart: the graph of centre lines, not a walker's turns; the walker's
heading is the corridors', east on both sides of the door.) Offset 1.2 m: the perceived
centre line bends +28 1.3 m before the door (the door's own step, vetoed by the walked
path: "go through the door") and -29 1.3 m after it, a turn of its own before this change:
"go through the door and go 1 m / turn light left" (turn normal left with the plan rotated
25 degrees), for a walk straight on (``kbs.directions.fold_jog_through_door``). Offset
1.3 m: +35 2.3 m before the door (dropped by the walked veto) and -36 at the door's node,
"turn normal left through the door" (``kbs.route_walk._straight_through_door``: the walked
heading after the door decides when the door's node turns itself). Rooms 105-109 (104's
door is within a metre of the joint, its leg the arrival's).

The unit tests below take :func:`kbs.directions.fold_jog_through_door` on hand-made steps:
a side door turned into and back from keeps both turns, so do turns the same way and
turns ``settle_m`` or more apart."""

from __future__ import annotations

import pytest

import perception.synth as synth
from helpers_truth_graph import entrance_node, room_node
from kbs.directions import Instruction, fold_jog_through_door
from kbs.engine import infer_route
from kbs.rulebase import load_rules
from perception.synth.building import Door
from perception.synth.layouts import _Builder, _finish, _number

RULES = load_rules()
LENGTH_M = 14.0       # each corridor's length (metres; corridors 2 m wide)


def jog(o, rng, offset_m: float):
    """The two corridors, the east one's line ``offset_m`` right of the west one's, and the
    door between them (metres, y down: south is +y)."""
    OFFSET_M = offset_m
    k = _Builder(o, rng)
    w, t = o.corridor_width_m, o.wall_m
    west = k.corridor("corridor west", [(0.0, 0.0), (LENGTH_M, 0.0)])
    east = k.corridor("corridor east", [(LENGTH_M + t, OFFSET_M),
                                        (2 * LENGTH_M + t, OFFSET_M)])
    k.entrance(west, 0)
    rooms = k.rooms(west, 0, "left", 1.0, LENGTH_M - 1.0, 3)
    rooms += k.rooms(east, 0, "right", 1.0, LENGTH_M - 1.0, 3)
    rooms += k.rooms(east, 0, "left", 1.0, LENGTH_M - 1.0, 3)
    # the door in the wall between them, where the two corridors overlap
    lo, hi = OFFSET_M - w / 2, w / 2
    k.b.doors.append(Door("DX", west.id, None, (LENGTH_M + t / 2, (lo + hi) / 2),
                          min(o.door_width_m, hi - lo - 0.1), (0.0, 1.0), (1.0, 0.0), 1,
                          into=east.id))
    _number(rooms, 101)
    return _finish(k.b)


def _perceived(monkeypatch, offset: float, rotation: float):
    from perception.pipeline import perceive_array

    monkeypatch.setitem(synth._ALL_LAYOUTS, "jog", lambda o, rng: jog(o, rng, offset))
    plan = synth.generate(layout="jog", seed=3, rotation_deg=rotation)
    tr = plan.truth
    return tr, perceive_array(plan.image, tr["m_per_px"], plan.annotations, name="jog")


@pytest.mark.parametrize("offset", [1.2, 1.3])
@pytest.mark.parametrize("rotation", [0.0, 25.0])
def test_a_jog_through_a_door_across_the_way_is_walked_straight_on(monkeypatch, offset,
                                                                   rotation):
    tr, m = _perceived(monkeypatch, offset, rotation)
    for name in ("105", "106", "107", "108", "109"):
        route = next(r for r in tr["routes"] if r["to"] == name)
        assert len(route["doors_through"]) == 1 and sum(route["turn_angles_deg"]) == \
            pytest.approx(0.0, abs=0.1)
        ans = infer_route(m, entrance_node(m), room_node(m, name), RULES)
        what = f"{name} {offset} m @{rotation}: " + " | ".join(s.text for s in ans.steps)
        assert ans.turns == 0 and not [s for s in ans.steps if s.kind == "turn"], what
        assert ans.steps[1].text.startswith("Go through the door"), what
        td = ans.target_door
        assert (td.side, td.ordinal) == (route["side"], route["ordinal"]), what


# --------------------------------------------------------------------------- hand-made steps

AT_M = [0.0, 10.0, 11.0, 11.5, 20.0, 25.0]     # walked metres to each route position


def _step(i, a, kind="turn", decision=""):
    return Instruction(index=i, node=f"N{i}", angle_deg=a, kind=kind,
                       bends=((f"N{i}", a),), decision=decision)


def _fold(steps, got, at=AT_M):
    asked = []

    def across(x, y, door, lo, hi):
        asked.append((x.index, y.index, door, lo, hi))
        return got

    out = fold_jog_through_door(steps, lambda i: at[i], across, RULES.turning_threshold_deg,
                                lambda a: RULES.band_for(a).merge, 2.0)
    return out, asked


def test_a_turn_at_a_door_and_one_back_are_the_walked_turn():
    out, asked = _fold([_step(1, 107.0, decision="door"), _step(2, -66.0)], (-10.0, 36.0))
    assert asked == [(1, 2, 1, None, None)]
    assert [(x.index, x.kind, x.decision, x.angle_deg) for x in out] == \
        [(1, "turn", "door", 36.0)]
    out, _ = _fold([_step(1, 107.0, decision="door"), _step(2, -66.0)], (-3.0, 5.0))
    assert [(x.index, x.kind, x.decision) for x in out] == [(1, "continue", "door")]


def test_a_door_passed_straight_on_then_a_turn_back():
    steps = [_step(1, 0.5, "continue", "door"), _step(2, -29.0)]
    steps[0] = Instruction(1, "N1", 0.5, "continue", (("N0", 28.0),), "door")
    out, _ = _fold(steps, (2.0, -1.0))
    assert [(x.index, x.kind) for x in out] == [(1, "continue")]
    # the walker turns in the space entered: its choice stays
    out, _ = _fold(steps, (2.0, -40.0))
    assert [(x.index, x.kind) for x in out] == [(1, "continue"), (2, "turn")]


def test_a_side_door_turned_into_and_back_from_keeps_both_turns():
    # (willow room P -> BM: into a door in the corridor's west wall, +89 to its normal, then
    # diagonally across the room and south again: the walked heading ends as it began)
    out, _ = _fold([_step(1, 79.0, decision="door"), _step(2, -75.0)], (89.0, -2.0))
    assert [(x.index, x.kind) for x in out] == [(1, "turn"), (2, "turn")]


def test_turns_the_same_way_far_apart_or_without_a_door_stay():
    same = [_step(1, 90.0, decision="door"), _step(2, 90.0)]
    far = [_step(1, 90.0, decision="door"), _step(4, -90.0)]
    none = [_step(1, 90.0), _step(2, -90.0)]
    for steps in (same, far, none):
        out, asked = _fold(steps, (0.0, 0.0))
        assert out == sorted(steps, key=lambda x: x.index) and not asked
    # the turn steps around bound the chords
    out, asked = _fold([_step(0, 45.0, decision="door"), _step(1, 50.0, decision="door"),
                        _step(2, -50.0), _step(5, 30.0)], (0.0, 0.0))
    assert asked == [(1, 2, 1, 0, 5)]


def test_a_doorway_passed_obliquely_is_no_side_door():
    # (office_a room S -> J: across an open area heading NE to a 0.95 m door 53 degrees off
    # its normal, then north up the corridor beyond; the door's group bent -62, +30 on the
    # centre line, walked +53: "turn normal right through the door and go 1 m / turn normal
    # left" where the walker bears left once, about -32)
    x = Instruction(1, "N1", 53.0, "turn", (("N0", -62.0), ("N1", 30.0)), "door")
    steps = [x, _step(2, -75.0)]
    asked = []

    def oblique(door, to_door):
        asked.append((door, to_door))
        return True

    out = fold_jog_through_door(steps, lambda i: AT_M[i], lambda *a: (53.0, -32.0),
                                RULES.turning_threshold_deg,
                                lambda a: RULES.band_for(a).merge, 2.0, oblique=oblique)
    assert asked == [(1, 53.0)]
    assert [(x.index, x.kind, x.decision, x.angle_deg) for x in out] == \
        [(1, "turn", "door", -32.0)]
    # a doorway the walker cannot pass on that heading (willow P -> BM, 89 degrees off): a
    # side door, both turns kept; so without the oblique check
    for ob in (lambda door, to_door: False, None):
        out = fold_jog_through_door(steps, lambda i: AT_M[i], lambda *a: (53.0, -32.0),
                                    RULES.turning_threshold_deg,
                                    lambda a: RULES.band_for(a).merge, 2.0, oblique=ob)
        assert [(x.index, x.kind) for x in out] == [(1, "turn"), (2, "turn")]


def test_the_doorway_seen_along_the_heading_is_a_shoulder_breadth():
    # directions.toml pass_width_m: a 0.95 m door 53 degrees off is passed on the heading
    # (0.57 m seen that way); a 1.68 m door 89 degrees off is not (0.03 m)
    import math

    w = RULES.decision("pass_width_m")
    assert 0.95 * math.cos(math.radians(53.0)) >= w > 1.68 * math.cos(math.radians(89.0))


def test_the_last_turn_onto_the_targets_corridor_is_not_folded_into_a_door_passed():
    """willow room AM -> BC: through a door south (the centre line +15 at it), -92 onto a
    corridor east 1.6 m on, BC's door 3 m along it; the walked path cuts across to the door,
    its total -1. Folded, "go through the door" left the walker facing south, the door
    counted "on your right" along the corridor they were never told to take. The arrival
    is route position 5 (AT_M: 25 m)."""
    steps = [Instruction(1, "N1", 15.0, "continue", (("N0", 21.0), ("N1", -6.0)), "door"),
             _step(2, -92.0)]
    got = (5.0, -1.0)          # (to the door's normal, total): walked straight on

    def fold(steps, end, walk_turns=None):
        return fold_jog_through_door(steps, lambda i: AT_M[i], lambda *a: got,
                                     RULES.turning_threshold_deg,
                                     lambda a: RULES.band_for(a).merge, 2.0, end=end,
                                     walk_turns=walk_turns)

    assert [(x.index, x.kind) for x in fold(steps, 5)] == [(1, "continue"), (2, "turn")]
    assert [(x.index, x.kind) for x in fold(steps, 5, lambda i: True)] == \
        [(1, "continue"), (2, "turn")]
    # the walked path straight on from the door to the arrival (stage889 room W -> AG, the
    # target's door ahead): the jog's
    assert [(x.index, x.kind) for x in fold(steps, 5, lambda i: False)] == [(1, "continue")]
    # without the arrival known, or with a turn after it before the arrival, it is the jog
    assert [(x.index, x.kind, x.rule) for x in fold(steps, None)] == \
        [(1, "continue", "jog-through-door")]
    later = steps + [_step(4, 90.0)]
    assert [(x.index, x.kind) for x in fold(later, 5)] == [(1, "continue"), (4, "turn")]
    # a centre line jogging back to its heading (bends cancelling) is still one step
    jog = [steps[0], _step(2, -15.0)]
    assert [(x.index, x.kind) for x in fold(jog, 5)] == [(1, "continue")]
