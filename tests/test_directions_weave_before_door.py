"""A centre line weaving before a door the walker walks straight through is no turn at the
door (issue 11; audit 3 F8, willow room AE -> room J: "Turn normal right through the door
and go 2 m" where the walked path runs one straight line through door D53).

Hand-made geometry (0.05 m/px, pixels ``(col, row)``, rows down; labels drawn box by box,
walls unlabelled), after willow's corridor E: room O's door opens north into a hall 6.5 m
wide; the hall's door D, 1.5 m wide, in its north wall, 19.6 m on, leads into corridor B
(2 m, east-west); room T's door is in B's north wall 5 m east of D. The walker walks
straight north from O's door through D and turns right in B. The hall's centre line
(its medial axis, drawn between furniture: 1 m from it, so its turns group over
``settle_m``) zigzags as willow's does: +22 for 4.2 m, -54, 4.1 m, +70, 0.74 m, -38,
1.5 m straight to D's node in the doorway; the +70 and -38 (+32) are D's group, a
"normal right" on the centre line, all of it in the hall before the door.

A side door as control: the way before is a 2 m corridor running east along D's wall, its
centre line turning north 1.1 m before D's node; beyond D a 2 m corridor runs north to
room T's door in its east wall. The walker turns left into the doorway (D's node's own
bend is 0 as in the weave, the turn is drawn before it), and the turn must stand."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cognitive_map import Door, Edge, Node, PlanModel, Scale, Space
from kbs.engine import infer_routes
from kbs.rulebase import load_rules

RULES = load_rules()
MPP = 0.05
SHAPE = (820, 520)
DOOR = (200.0, 298.0)      # door D's centre (and node), in the hall's north wall
C = (200.0, 276.0)         # corridor B's centre line north of D
TD = (300.0, 276.0)        # room T's door node on B's centre line
T_DOOR = (300.0, 254.0)    # room T's door centre


def _word(a: float) -> str:
    b = RULES.band_for(abs(a))
    return b.right if a > 0 else b.left


def _turn(h0, h1) -> float:
    """Degrees from heading ``h0`` to ``h1`` (pixel vectors), positive right (rows down)."""
    return math.degrees(math.atan2(h0[0] * h1[1] - h0[1] * h1[0], h0[0] * h1[0] + h0[1] * h1[1]))


def _back(p, heading_deg: float, d_px: float):
    """The point ``d_px`` pixels back from ``p`` along heading ``heading_deg`` (0 north,
    positive right)."""
    h = math.radians(heading_deg)
    return (p[0] - d_px * math.sin(h), p[1] + d_px * math.cos(h))


def _weave_line():
    """The hall's zigzag, back from D: 1.5 m north, 0.74 m at +38, 4.1 m at -32, 4.2 m at
    +22 (headings from north, 20 px a metre): P3, P2, P1, P0."""
    p3 = _back(DOOR, 0.0, 30.0)
    p2 = _back(p3, 38.0, 14.8)
    p1 = _back(p2, -32.0, 82.0)
    p0 = _back(p1, 22.0, 84.0)
    return p0, p1, p2, p3


def _plan(variant: str):
    """``(model, origin door centre px)``: the weave (``"weave"``: the hall, door D,
    corridor B east-west, room T's door 5 m east) or the side door (``"side"``: a corridor
    along D's wall, door D, a corridor north from it, room T's door in its east wall 8.4 m
    on)."""
    lab = np.zeros(SHAPE, np.int32)

    def box(c0, c1, r0, r1, k):
        lab[r0:r1, c0:c1] = k

    box(185, 215, 296, 300, 2)          # door D's doorway (1.5 m)
    pts = {"D": DOOR}
    if variant == "weave":
        p0, p1, p2, p3 = _weave_line()
        x0 = round(p0[0])
        box(140, 270, 300, 696, 1)      # the hall
        box(x0 - 50, x0 + 50, 704, 800, 3)   # room O
        box(x0 - 10, x0 + 10, 696, 704, 3)   # O's doorway (1 m)
        box(100, 500, 256, 296, 2)      # corridor B
        box(250, 350, 150, 252, 4)      # room T
        box(290, 310, 252, 256, 4)      # T's doorway
        o_door, t_door = (float(x0), 700.0), T_DOOR
        pts.update({"rO": (float(x0), 752.0), "dO": (p0[0], 690.0), "P0": p0, "P1": p1,
                    "P2": p2, "P3": p3, "C": C, "TD": TD, "rT": (300.0, 201.0)})
        chain = ["rO", "dO", "P0", "P1", "P2", "P3", "D", "C", "TD", "rT"]
    else:
        box(60, 300, 300, 340, 1)       # the way before: a 2 m corridor along D's wall
        box(10, 56, 290, 400, 3)        # room O, at its west end
        box(56, 60, 310, 330, 3)        # O's doorway (1 m)
        box(180, 220, 100, 296, 2)      # corridor B2, north from D
        box(224, 320, 100, 180, 4)      # room T, east of B2
        box(220, 224, 120, 140, 4)      # T's doorway
        o_door, t_door = (58.0, 320.0), (222.0, 130.0)
        pts.update({"rO": (33.0, 345.0), "dO": (70.0, 320.0), "K": (200.0, 320.0),
                    "TD": (200.0, 130.0), "rT": (272.0, 140.0)})
        chain = ["rO", "dO", "K", "D", "TD", "rT"]
    space = {n: "S1" for n in pts}
    space.update({"rO": "S3", "C": "S2", "TD": "S2", "rT": "S4"})
    kinds = {n: "turning" for n in pts}
    kinds.update({"rO": "room", "rT": "room", "dO": "door", "D": "door", "TD": "door"})
    scale = Scale(MPP, SHAPE[0])
    # the hall's centre line runs between furniture, 1 m clear (a 2 m corridor's too)
    clear = {"D": 0.75}
    nodes = {n: Node(n, kinds[n], p, scale.to_m(p), clear.get(n, 1.0),
                     {"rO": "O", "rT": "T"}.get(n), space[n]) for n, p in pts.items()}

    def edge(u, v):
        a, b = pts[u], pts[v]
        k = max(1, round(math.dist(a, b)))
        poly = tuple((a[0] + (b[0] - a[0]) * i / k, a[1] + (b[1] - a[1]) * i / k)
                     for i in range(k + 1))
        kind = "doorway" if "r" in (u[0], v[0]) else "corridor"
        return Edge(f"{u}-{v}", u, v, math.dist(a, b) * MPP, 0.75, poly, kind, "C1")

    edges = {e.id: e for e in (edge(u, v) for u, v in zip(chain, chain[1:]))}
    doors = {
        "DO": Door("DO", o_door, scale.to_m(o_door), 1.0, ("S1", "S3"), node="dO", name="O"),
        "DD": Door("DD", DOOR, scale.to_m(DOOR), 1.5, ("S1", "S2"), node="D"),
        "DT": Door("DT", t_door, scale.to_m(t_door), 1.0, ("S2", "S4"), node="TD", name="T"),
    }
    spaces = {}
    for sid, kind, name, k, node in (("S1", "corridor", "way before", 1, None),
                                     ("S2", "corridor", "corridor B", 2, None),
                                     ("S3", "room", "O", 3, "rO"), ("S4", "room", "T", 4, "rT")):
        rows, cols = np.nonzero(lab == k)
        spaces[sid] = Space(sid, kind, name, k, (float(cols.mean()), float(rows.mean())),
                            float(len(rows)) * MPP ** 2, node=node)
    m = PlanModel(f"weave before a door ({variant})", "<test>", SHAPE, scale, 0.25, nodes,
                  edges, doors, spaces, labels=lab)
    return m, o_door


def _bend(m, a: str, b: str, c: str) -> float:
    pa, pb, pc = (np.asarray(m.nodes[n].px) for n in (a, b, c))
    return _turn(pb - pa, pc - pb)


def test_geometry_is_the_case():
    """As built: the hall's centre line bends at P0..P3 (no two within settle_m but P2 and
    P3), runs straight through D's node, and P2 + P3 sum to a normal right turn; the walker's
    way from O's door to D runs north, within a degree of D's normal (north)."""
    m, o_door = _plan("weave")
    settle = RULES.decision("settle_m")
    chain = ["dO", "P0", "P1", "P2", "P3", "D", "C"]
    bends = {b: _bend(m, a, b, c) for a, b, c in zip(chain, chain[1:], chain[2:])}
    assert abs(bends["D"]) < 1e-6
    assert _word(bends["P2"] + bends["P3"]) == "normal right"
    for a, b in (("P0", "P1"), ("P1", "P2")):
        assert math.dist(m.nodes[a].px, m.nodes[b].px) * MPP > settle
    assert math.dist(m.nodes["P2"].px, m.nodes["D"].px) * MPP > settle
    way = np.subtract(DOOR, o_door)
    assert abs(_turn(way, (0.0, -1.0))) < 1.0


def test_a_weave_before_a_door_walked_straight_through_is_no_turn():
    """The walker walks straight from O's door through D (their heading is D's normal to
    within a degree: truth, no turn) and turns right into corridor B at C (north -> east):
    "Go through the door", then one turn, "normal right"; before, the weave's +32 was
    "Turn normal right through the door and go 1 m", two turns."""
    m, o_door = _plan("weave")
    (ans,) = infer_routes(m, [("rO", "rT")], RULES)
    what = " | ".join(s.text for s in ans.steps)
    truth_d = _turn(np.subtract(DOOR, o_door), (0.0, -1.0))
    truth_c = _turn((0.0, -1.0), np.subtract(TD, C))
    assert abs(truth_d) < RULES.turning_threshold_deg and _word(truth_c) == "normal right"
    at_d = [s for s in ans.steps if s.door == "DD"]
    assert len(at_d) == 1, what
    assert at_d[0].kind == "continue" and at_d[0].direction == "through", what
    assert at_d[0].text.startswith("Go through the door"), what
    turns = [s for s in ans.steps if s.kind == "turn"]
    assert [s.direction for s in turns] == [_word(truth_c)], what
    assert ans.turns == len(turns) == 1, what
    assert ans.target_door is not None and ans.target_door.side == "left", what


def test_a_turn_into_a_side_door_drawn_before_its_node_stands():
    """Control: the way before runs east along D's wall and its centre line turns north
    1.1 m before D's node (whose own bend is 0, as in the weave): the walker turns left
    into the doorway (east -> D's normal, north: -90) and walks on north to T's door on
    the right."""
    m, o_door = _plan("side")
    (ans,) = infer_routes(m, [("rO", "rT")], RULES)
    what = " | ".join(s.text for s in ans.steps)
    truth_d = _turn((1.0, 0.0), (0.0, -1.0))
    at_d = [s for s in ans.steps if s.door == "DD"]
    assert len(at_d) == 1 and at_d[0].kind == "turn", what
    assert at_d[0].direction == _word(truth_d) == "normal left", what
    turns = [s for s in ans.steps if s.kind == "turn"]
    assert [s.direction for s in turns] == [_word(truth_d)], what
    assert ans.turns == len(turns) == 1, what
    assert ans.target_door is not None and ans.target_door.side == "right", what


@pytest.mark.parametrize("variant", ["weave", "side"])
def test_the_walked_path_is_pulled(variant):
    """The case needs the walked path (the veto rests on it): the plan has free space and
    the walk from O to T is pulled taut through both doorways."""
    m, _ = _plan(variant)
    (ans,) = infer_routes(m, [("rO", "rT")], RULES)
    assert len(ans.waypoints_px) >= 3
