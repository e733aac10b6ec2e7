"""Turns where the walker turns, after a door (issue 11): the first choice in an open area
entered through a door passed through is the walker's, judged from the way through the
door (the door's normal into the space), not the medial axis' node bend there; and a turn
held apart from the next by more than settle_m is a turn of its own even when a few
degrees of wiggle follow the corner (docs/angles.md, "The first choice beyond a door").
Truth is the generated geometry: the box plan's door normals and door centres, the hand-made
centre line's corners."""

from __future__ import annotations

import math

import numpy as np
import pytest

from kbs.directions import plan_instructions
from kbs.engine import infer_routes
from kbs.rulebase import load_rules
from helpers_polyline import stations, turn_angles

RULES = load_rules()
M, ROBOT_M = 0.05, 0.25


def _cross(u, v) -> float:
    return u[0] * v[1] - u[1] * v[0]


def _hall_plan():
    """Corridor A runs south (entrance at its north end); a door in its west wall near the
    north end opens into hall H (12.7 x 7.5 m, a corridor space, so it has a medial axis);
    room S lies south of H, its door in H's south wall 2 m west of H's east wall. The
    walker walks south, passes the door and heads south-south-west across the hall to S's
    door. H's medial axis runs from its dead end near the door west along H's middle, S's
    door hung on it 1.6 m west: the centre line bends right (west) at the dead end, where
    the walker bends the other way (their way to S's door is left of the way through the
    door, 15 degrees right of the corridor's own heading). Pixels ``(col, row)``;
    returns ``(model, start node, target node, truth)``."""
    from helpers_boxes import box_canvas, gapped_model

    free, lab, box = box_canvas((330, 340))
    box(284, 320, 10, 320, 1)          # corridor A, 1.8 m wide, north-south
    box(20, 274, 100, 250, 2)          # hall H west of A
    box(200, 274, 260, 320, 3)         # room S south of H
    gaps = [(274, 284, 106, 124, 2), (232, 250, 250, 260, 3)]
    entrance = (302.0, 14.0)
    m, top, centre, _ = gapped_model(free, lab, gaps, {0: (1, 2), 1: (2, 3)}, {3: "S"},
                                     {1: ("corridor A", entrance), 2: ("hall H", (150.0, 175.0))},
                                     entrance, name="hall after door", m_per_px=M,
                                     robot_m=ROBOT_M)
    # truth: the corridor heads south, the hall's door faces west (its wall runs
    # north-south); the walker heads from it for S's door
    truth = {"corridor": (0.0, 1.0), "through": (-1.0, 0.0), "door_h": centre[0],
             "door_s": centre[1]}
    return m, m.entrances["EN1"].node, top.room_nodes[3], truth


def _deg(u, v) -> float:
    """Turn from heading u to v (pixels), degrees, positive right (rows grow downwards)."""
    return math.degrees(math.atan2(_cross(u, v), float(np.dot(u, v))))


def test_the_bend_after_a_door_into_a_hall_is_the_walkers_not_the_medial_axis():
    """office_a room G -> S's shape: "turn normal right and go 7 m" after the door into the
    west open area, where the walker bears left to S's door. The first choice beyond the
    door is judged by the walked path (from the way through the door), whatever the leg
    from it to the target's door node."""
    m, start, target, truth = _hall_plan()
    (ans,) = infer_routes(m, [(start, target)], RULES)
    what = " | ".join(s.text for s in ans.steps)
    thr = RULES.turning_threshold_deg
    to_s = np.subtract(truth["door_s"], truth["door_h"])
    # the walker's way to S's door: left of the way through the door, a few degrees right
    # of the corridor's heading: whatever the walker faces after the door (between the
    # two), the way on is no turn right by more than that offset and the threshold
    off = _deg(truth["corridor"], to_s)
    assert _deg(truth["through"], to_s) < -thr and 0.0 < off < 2.0 * thr
    doors = [k for k, s in enumerate(ans.steps) if s.door is not None]
    assert doors, what                 # the door passed through is a step
    later = ans.steps[doors[0] + 1:]
    assert not any(s.kind == "turn" and s.angle_deg >= off + thr for s in later), what
    # the summary counts what the steps tell
    assert ans.turns == sum(s.kind == "turn" for s in ans.steps), what


@pytest.mark.parametrize("wiggle_deg", [0.0, 6.0, -6.0])
def test_a_turn_held_past_settle_m_then_the_other_way_is_two_turns(wiggle_deg):
    """willow room AH -> AY's shape: out of a door south 4 m, right (west) 3.5 m, left
    (south) 6 m. The right corner's group also holds a few degrees of wiggle 1.7 m past
    the corner (a junction where the hall's strands meet); the heading held between the
    right and the left is measured from the corner, where the heading settled (3.5 m, over
    settle_m), not from the wiggle (1.8 m): two turns, right then left, with the distance
    between them. Centre line in metres (x east, y south, as pixels)."""
    settle = RULES.decision("settle_m")
    w = math.radians(wiggle_deg)
    p2 = (-1.7, 4.0)
    p3 = (p2[0] - 1.8 * math.cos(w), p2[1] - 1.8 * math.sin(w))
    pts = [(0.0, 0.0), (0.0, 4.0), p2, p3, (p3[0], p3[1] + 6.0)]
    if abs(wiggle_deg) < 1e-9:
        pts = [pts[0], pts[1], pts[3], pts[4]]
    ang = np.round(turn_angles(pts), 2)
    cum = stations(pts)
    nodes = [f"N{i}" for i in range(len(pts))]
    gap = [2.5] * len(pts)             # a corridor 1.25 m wide each side (willow's ~2.5 m)
    held = cum[-2] - cum[1]
    assert held > settle
    out, _ = plan_instructions(nodes, cum, ang, 0, len(pts) - 1, {}, gap,
                               RULES.turning_threshold_deg,
                               lambda a: RULES.band_for(a).merge, settle_m=settle)
    turns = [x for x in out if x.kind == "turn"]
    assert [("right" if x.angle_deg > 0 else "left") for x in turns] == ["right", "left"], out
    assert all(75.0 <= abs(x.angle_deg) <= 105.0 for x in turns), out
    # the right turn is at the corner, the left one where the centre line turns south
    assert turns[0].node == "N1" and turns[1].node == nodes[-2], out
    assert cum[turns[1].index] - cum[turns[0].index] > settle, out
