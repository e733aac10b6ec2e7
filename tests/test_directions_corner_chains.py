"""One corner, one word (issue 11; audit 3 on the public real plans): a leave turn's folded
corner is not measured again by the next turn's leg; two corners a few metres apart are not
one because a wiggle of a degree started the second's group; one turn split across a door
passed through straight on is one turn, no "go 0 m"; a jog at a junction just before a corner
is judged by the walk up to the corner, not round it.
Truth is the generated geometry: the hand-made centre line's corners (docs/angles.md rules
2, 7 and "No 0 m steps")."""

from __future__ import annotations

import dataclasses
import math

from cognitive_map import Door, Space
from kbs.directions import Instruction, fold_close_turns, plan_instructions
from kbs.engine import infer_routes
from kbs.rulebase import load_rules
from helpers_graph import make_model

RULES = load_rules()


def _word(a: float) -> str:
    b = RULES.band_for(abs(a))
    return b.right if a > 0 else b.left


def _foyer_plan():
    """floor302 room Y -> AB's shape, as an exact graph (0.1 m/px, pixels ``(col, row)``):
    room Y's door opens north onto a foyer's centre line, which runs 1.3 m east (T1), then
    2.4 m south to the corridor's door X (in the corridor's north wall, its node on the
    corridor's centre line), and the corridor runs east 19 m to room T. Out of Y the walker
    faces north and turns right, right (one U within 1.3 m: the leave turn, its second corner
    folded into it); at X, walking south, they turn left (east)."""
    pts = {"D0": (100.0, 100.0), "T1": (113.0, 100.0), "X": (113.0, 124.0),
           "C1": (200.0, 124.0), "TD": (300.0, 124.0)}
    m = make_model(pts, [("D0", "T1"), ("T1", "X"), ("X", "C1"), ("C1", "TD")],
                   rooms={"Y": ("D0", (100.0, 130.0)), "T": ("TD", (300.0, 150.0))},
                   m_per_px=0.1, kinds={"T1": "turning", "X": "door", "C1": "junction"})
    for nid, sp in {"D0": "S:F", "T1": "S:F", "X": "S:C", "C1": "S:C", "TD": "S:C"}.items():
        m.nodes[nid] = dataclasses.replace(m.nodes[nid], space=sp)
    m.spaces["S:F"] = Space("S:F", "corridor", "foyer", 10, (106.0, 100.0), 3.0)
    m.spaces["S:C"] = Space("S:C", "corridor", "corridor", 11, (200.0, 124.0), 30.0)
    dc = (113.0, 121.0)
    m.doors["D:X"] = Door("D:X", dc, m.scale.to_m(dc), 0.9, ("S:F", "S:C"), node="X")
    return m, pts


def test_the_turn_after_a_folded_leave_corner_is_measured_from_that_corner():
    """The leg before the turn at the corridor's door runs back no farther than the leave
    turn's last folded corner: before, it reached back to the room's door and measured the
    -90 at X as -17 (floor302: -81 as -12, "go through the door")."""
    m, pts = _foyer_plan()
    (ans,) = infer_routes(m, [("R:Y", "R:T")], RULES)
    what = " | ".join(s.text for s in ans.steps)
    into, out = (pts["X"][0] - pts["T1"][0], pts["X"][1] - pts["T1"][1]), \
        (pts["C1"][0] - pts["X"][0], pts["C1"][1] - pts["X"][1])
    truth = math.degrees(math.atan2(into[0] * out[1] - into[1] * out[0],
                                    into[0] * out[0] + into[1] * out[1]))
    at_x = [s for s in ans.steps if s.node == "X"]
    assert at_x and at_x[0].kind == "turn", what
    assert at_x[0].direction == _word(truth) == "normal left", what
    assert abs(at_x[0].angle_deg - truth) < 5.0, what
    assert ans.turns == sum(s.kind == "turn" for s in ans.steps), what


def _groups(walked_corner_cut_m: float):
    """willow room Y -> T's bends (degrees, metres along the centre line): a corridor's
    corner +111 at N1 (a junction), a 0.7 degree wiggle 3 m on, then -42 and +93 at the next
    corner 4-6 m on and a door passed through at N5, a last +38 before the arrival. The
    walked path cuts N1's corner, so its station lies ``walked_corner_cut_m`` later."""
    nodes = [f"N{i}" for i in range(9)]
    cum = [0.0, 4.22, 7.19, 8.39, 9.98, 11.84, 13.35, 14.09, 14.09]
    ang = [111.29, 0.71, -42.11, 92.99, 0.0, 38.28, 0.0, 0.0]      # at N1 .. N8
    gap = [2.0, 2.45, 2.55, 2.25, 3.45, 2.0, 2.0, 2.0, 2.0]
    dec = {1: "junction", 4: "junction", 5: "door", 7: "junction"}

    def walked_m(i: int) -> float:
        return cum[i] + (walked_corner_cut_m if i == 1 else 0.0)

    return nodes, cum, ang, gap, dec, walked_m


def test_a_wiggle_after_a_corner_does_not_join_it_to_the_next_corner():
    """Two right turns 4 m apart, the second's group started by a 0.7 degree wiggle 2.2 m
    walked past the first corner: the walked path puts the corners 3.4 m apart (more than
    the decision distance), so they are two turns, not one +163 "hard right" (on willow,
    measured on its legs, "hard left")."""
    nodes, cum, ang, gap, dec, walked_m = _groups(0.8)
    out, _ = plan_instructions(nodes, cum, ang, 0, 8, dec, gap, RULES.turning_threshold_deg,
                               lambda a: RULES.band_for(a).merge, walked_m=walked_m,
                               doors=(5,), settle_m=RULES.decision("settle_m"))
    turns = [x for x in out if x.kind == "turn"]
    assert [x.node for x in turns[:2]] == ["N1", "N5"], out
    assert all(x.angle_deg > 0 for x in turns), out
    assert all(_word(x.angle_deg) == "normal right" for x in turns), out


def test_one_turn_split_across_a_door_passed_straight_through_is_one_turn():
    """willow room AY -> Z's steps: a turn at a room's crossing (+97), the door out of it
    passed straight on at the same station, the next small room's turn (+29) 0.47 m walked
    on: one turn at the door (+126, "normal right through the door"), no "go 0 m"."""
    at = {9: 39.155, 10: 39.155, 11: 39.622, 12: 42.175}
    instr = [Instruction(index=9, node="N9", angle_deg=96.68, kind="turn", bends=(("N9", 96.68),)),
             Instruction(index=10, node="N10", angle_deg=0.0, kind="continue", bends=(),
                         decision="door"),
             Instruction(index=11, node="N11", angle_deg=29.26, kind="turn",
                         bends=(("N11", 29.26),))]
    out, dropped = fold_close_turns(instr, [], lambda i: at[i], RULES.turning_threshold_deg,
                                    lambda a: RULES.band_for(a).merge, end=12)
    assert len(out) == 1 and not dropped, out
    (x,) = out
    assert x.kind == "turn" and x.index == 10 and x.decision == "door", out
    assert abs(x.angle_deg - (96.68 + 29.26)) < 0.01 and _word(x.angle_deg) == "normal right"


def _junction_before_corner_plan():
    """office_a room F -> Q's shape, drawn box by box (0.05 m/px, pixels ``(col, row)``): a
    2.2 m corridor runs south from the entrance; a 2 m side corridor leaves it west 2.9 m
    before its bottom, where it turns east; room T's door is in the east arm's south wall.
    The medial axis jogs towards the side corridor at the junction (-16 degrees, then back),
    2.4 m before the corner; the walker walks straight past the junction to the corner."""
    from helpers_boxes import box_canvas, gapped_model

    free, lab, box = box_canvas((380, 420))
    box(100, 144, 10, 300, 1)          # corridor A, north-south
    box(10, 100, 200, 240, 1)          # the side corridor, west
    box(100, 400, 256, 300, 1)         # the east arm along the bottom
    box(300, 360, 310, 360, 2)         # room T
    m, top, centre, _ = gapped_model(free, lab, [(321, 339, 300, 310, 2)], {0: (1, 2)},
                                     {2: "T"}, {1: ("corridor A", (122.0, 100.0))},
                                     (122.0, 20.0), name="junction before corner",
                                     m_per_px=0.05, robot_m=0.25)
    return m, m.entrances["EN1"].node, top.room_nodes[2]


def test_a_jog_at_a_junction_just_before_a_corner_is_no_turn():
    """The walked check of the junction's jog takes its heading after over the walk up to
    the corner, not round it: before, the chord after reached 0.8 m round the corner and the
    jog was "turn light left and go 2 m", at a junction whose other way leaves to the left."""
    m, start, target = _junction_before_corner_plan()
    (ans,) = infer_routes(m, [(start, target)], RULES)
    what = " | ".join(s.text for s in ans.steps)
    turns = [s for s in ans.steps if s.kind == "turn"]
    # one corner: south, then east (a left turn for a walker heading south)
    assert len(turns) == 1 and turns[0].direction == "normal left", what
    assert ans.turns == 1, what
    assert ans.target_door is not None and ans.target_door.side == "right", what
