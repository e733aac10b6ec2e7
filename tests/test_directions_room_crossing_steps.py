"""Step distances and step places at a room passed through (issue 11: "its length is what
the step distances report"; "the route picture numbers the same steps at the same places";
docs/angles.md, "Where a turn inside a room is told").

A room the route passes through (in by one door, out by another) is a node at the room's
label point with a star of edges to its doors. The walker does not walk to that point: they
walk in through the door and turn where the walk turns inside the room
(kbs.route_walk.room_crossing_px, _crossings_on_walk). The steps' distances and the picture's
step numbers were taken at the label point's foot on the walked path: in stage889 AB -> F
"go 14 m, turn normal left and go 7 m" where the walk turns 8.3 m in, the number drawn at
the label point, off the route; with the name printed on the far leg, beside the exit door,
the turn was told at that door ("turn normal right through the door", 7 m after the corner).

Generated box plans (tests/helpers_boxes.gapped_model, the real perception stages on a
drawn free space), the truth drawn with them:

* a big L-shaped room entered at the foot of one leg and left from the end of the other:
  the walk must go round the L's inner corner, a point of the plan. The walked corner is
  the vertex of the answer's walked path (waypoints_px) nearest that inner corner; the turn
  step starts there: the steps before it sum to its walked distance, and its number is
  drawn there, within TOL_M. Whatever point the room's name is printed at.
* a narrow hall entered through its long side and walked along (the generated ``suite``'s
  "along" hall): the taut path turns round the door's jamb, the door's turn and the hall's
  centimetres apart; the two are two steps, the first walking into the hall (at least a
  stride, issue 11's "no 0 m steps"), and the hall's turn is told inside the hall.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import pytest

from kbs.directions import SHORT_WALK_M
from kbs.rulebase import load_rules

RULES = load_rules()
M = 0.05           # metres per pixel of the drawn plans
ROBOT_M = 0.25

# The walked path is pulled taut between samples of the centre line 0.25 m apart
# (kbs.walked.SAMPLE_M): a corner it rounds over two or three vertices has them within about
# a metre, and the turn's station (the vertex where its turning is half done,
# kbs.doors.walked_corner) is within half of that of the vertex turning most. 0.5 m is also
# SHORT_WALK_M, half the metre the text rounds to: a step told within it reads the walked
# figure. The label point's foot, on a leg 4 m wide and 9 m long, is metres off.
TOL_M = 0.5


def _walked(ans):
    wp = np.asarray(ans.waypoints_px, dtype=float)
    cum = np.r_[0.0, np.cumsum(np.hypot(*np.diff(wp, axis=0).T))] * M
    return wp, cum


def _turn_deg(a, b, c) -> float:
    """The heading change (degrees, positive right, rows down) at ``b`` of ``a -> b -> c``."""
    u, v = np.asarray(b) - np.asarray(a), np.asarray(c) - np.asarray(b)
    return float(np.degrees(np.arctan2(u[0] * v[1] - u[1] * v[0], u @ v)))


def _step_start_m(ans, k: int) -> float:
    """The walked distance (metres) at which step ``k`` (0-based) begins: the sum of the
    distances of the steps before it."""
    return float(sum(s.distance_m for s in ans.steps[:k]))


# ---------------------------------------------------------------- a big L room walked round

LABELS = {"centroid": None, "far leg": (200.0, 100.0), "near the door": (370.0, 215.0),
          "at the corner": (345.0, 125.0)}


@lru_cache(maxsize=8)
def _big_l(label: str):
    """Corridor A (east from the entrance) -> a door in its north wall at the foot of room
    R's east leg (4 m wide, 9.3 m long, north) -> R's north leg (4 m deep, 13.5 m long, west)
    -> a door in its west end -> corridor C (north-south) -> room T, off C's west wall north
    of R. Returns ``(model, answer, inner corner px, R's label)``."""
    from helpers_boxes import box_canvas, gapped_model
    from kbs.engine import infer_routes

    free, lab, box = box_canvas((300, 460))
    box(60, 450, 250, 286, 1)          # corridor A, 19.5 x 1.8 m
    box(330, 410, 60, 246, 3)          # room R, the east leg
    box(140, 410, 60, 140, 3)          # room R, the north leg
    box(100, 136, 20, 240, 2)          # corridor C, 1.8 m wide
    box(20, 96, 20, 70, 4)             # room T
    gaps = [(361, 379, 246, 250, 3), (136, 140, 91, 109, 3), (96, 100, 36, 54, 4)]
    entrance = (64.0, 268.0)
    m, top, _, _ = gapped_model(
        free, lab, gaps, {0: (1, 3), 1: (2, 3), 2: (2, 4)}, {3: "R", 4: "T"},
        {1: ("corridor A", entrance), 2: ("corridor C", (118.0, 150.0))}, entrance,
        name="big L", m_per_px=M, robot_m=ROBOT_M,
        label_px=None if LABELS[label] is None else {3: LABELS[label]})
    (ans,) = infer_routes(m, [(m.entrances["EN1"].node, top.room_nodes[4])], RULES)
    return m, ans, (330.0, 140.0), top.room_nodes[3]


@pytest.mark.parametrize("label", list(LABELS))
def test_the_turn_inside_a_room_is_told_at_the_walked_corner(label):
    from kbs.render import step_places

    m, ans, apex, room = _big_l(label)
    what = f"R's name at {label}: " + " | ".join(f"{s.text} [{s.distance_m}]"
                                                 for s in ans.steps)
    assert room in ans.nodes, what
    # the turn inside R: a turn step at R's node, not through a door (left, west)
    inside = [k for k, s in enumerate(ans.steps) if s.node == room]
    assert len(inside) == 1, what
    k = inside[0]
    step = ans.steps[k]
    assert step.kind == "turn" and step.door is None and step.angle_deg < 0, what
    # the step before is the turn through R's door
    assert ans.steps[k - 1].door is not None, what
    # the walked corner: the vertex of the walked path (the answer's waypoints, the picture's
    # line) turning most within 2 m of the L's inner corner (the walk turns round it there)
    wp, cum = _walked(ans)
    near = [q for q in range(1, len(wp) - 1) if np.hypot(*(wp[q] - apex)) * M <= 2.0]
    assert near, what
    j = max(near, key=lambda q: abs(_turn_deg(wp[q - 1], wp[q], wp[q + 1])))
    assert _turn_deg(wp[j - 1], wp[j], wp[j + 1]) < -45.0, what      # left, round R's corner
    corner_m = float(cum[j])
    # the step before the turn ends there, the turn's step begins there
    start = _step_start_m(ans, k)
    assert abs(start - corner_m) <= TOL_M, f"{what}: turn told at {start:.2f} m, " \
                                           f"walked corner at {corner_m:.2f} m"
    assert abs(ans.steps[k - 1].distance_m - (corner_m - _step_start_m(ans, k - 1))) <= TOL_M
    # ... and walks on from there: the steps after reach the target door at the walk's end
    assert abs(sum(s.distance_m for s in ans.steps[k:]) - (_step_start_m(ans, len(ans.steps))
                                                           - corner_m)) <= TOL_M, what
    # the picture's number 'k + 1' is drawn at the corner, not at R's label point
    at = step_places(m, ans)[k]
    assert at is not None and np.hypot(*(np.asarray(at) - wp[j])) * M <= TOL_M, \
        f"{what}: number at {at}, corner at {wp[j]}"


def test_the_turn_place_does_not_depend_on_where_the_room_is_named():
    starts = {label: _step_start_m(a, next(k for k, s in enumerate(a.steps) if s.node == room))
              for label in LABELS for _, a, _, room in [_big_l(label)]}
    texts = {label: [s.text for s in _big_l(label)[1].steps] for label in LABELS}
    assert max(starts.values()) - min(starts.values()) <= TOL_M, starts
    assert len({tuple(t) for t in texts.values()}) == 1, texts


# ---------------------------------------------------------------- a narrow hall along the way

@lru_cache(maxsize=4)
def _hall(width_px: int):
    """Corridor A (west to east from the entrance) -> a door in its north wall near A's east
    end -> hall H, a room ``width_px`` pixels wide (rows), 12 m long, along A -> the door in
    H's west end wall into room T. The walker turns left through the door, steps into H and
    turns left along it; T's door is ahead. Returns ``(model, answer, H's node, H's rows)``."""
    from helpers_boxes import box_canvas, gapped_model
    from kbs.engine import infer_routes

    r1 = 180
    r0 = r1 - width_px
    free, lab, box = box_canvas((240, 320))
    box(10, 310, 190, 226, 1)          # corridor A, 15 x 1.8 m
    box(60, 300, r0, r1, 3)            # hall H
    box(10, 56, r0 - 20, r1, 4)        # room T, west of H
    mid = (r0 + r1) // 2
    gaps = [(251, 269, r1, 190, 3), (56, 60, mid - 9, mid + 9, 4)]
    entrance = (12.0, 208.0)
    m, top, _, _ = gapped_model(
        free, lab, gaps, {0: (1, 3), 1: (3, 4)}, {3: "H", 4: "T"},
        {1: ("corridor A", entrance)}, entrance, name="hall", m_per_px=M, robot_m=ROBOT_M)
    (ans,) = infer_routes(m, [(m.entrances["EN1"].node, top.room_nodes[4])], RULES)
    return m, ans, top.room_nodes[3], (r0, r1)


@pytest.mark.parametrize("width_px", [26, 30, 36], ids=["1.3 m", "1.5 m", "1.8 m"])
def test_a_hall_turned_along_keeps_the_door_turn_and_the_hall_turn_apart(width_px):
    from kbs.render import step_places

    m, ans, hall, (r0, r1) = _hall(width_px)
    what = " | ".join(f"{s.text} [{s.distance_m}]" for s in ans.steps)
    turns = [k for k, s in enumerate(ans.steps) if s.kind == "turn"]
    # through the door (left), then along the hall (left): two steps
    assert len(turns) == 2 == ans.turns, what
    d, h = (ans.steps[k] for k in turns)
    assert d.door is not None and h.door is None and h.node == hall, what
    assert d.angle_deg < 0 and h.angle_deg < 0, what
    # the step through the door walks into the hall: at least a stride, and no farther
    # than the door node (on A's centre line) to the hall's far wall
    far_m = (208.0 - r0) * M
    assert SHORT_WALK_M <= d.distance_m <= far_m, what
    # the hall's turn is told (and numbered) inside the hall, between its walls
    at = step_places(m, ans)[turns[1]]
    assert at is not None and r0 <= at[1] <= r1 and 251 - 20 <= at[0] <= 269 + 20, \
        f"{what}: number at {at}"
