"""The turn through a door onto a corridor, along it at once, is the walker's whole turn
(issue 11; floor302 unnamed room AV -> S: "Turn light left through the door and go 5 m"
where the walker comes north out of a room into a corridor and turns west along it, about
-90: the centre line bends -107 at the door's node on the corridor's centre line).

At a door passed through, the walked angle said was the turn from the walker's heading
before to the door's normal into the space entered (the walker passes a doorway facing along
it, kbs.walked.through_doorway): right for a door into a room, walked on along its normal,
but a walker stepping into a corridor and turning along it keeps no heading along the
normal. Heading 26 degrees right of the normal, that turn was -26, "light left", for a left
turn of -110 along the corridor.

Hand-made geometry (0.05 m/px, pixels ``(col, row)``, rows down; labels drawn space by
space, walls unlabelled): corridor C (2 m, east-west); room R (5 x 5 m) south of it, its
door dR (0.9 m) in C's south wall near R's east side, dR's node on C's centre line; room O
south of R through door dO near R's west side; room T north of C, 9 m west, its door dT in
C's north wall. The route: O, dO, R's node, dR, along C west, dT, T.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from cognitive_map import Door, Node, PlanModel, Scale
from helpers_graph import labelled_spaces, straight_edge
from kbs.engine import infer_routes
from kbs.rulebase import load_rules

RULES = load_rules()
MPP = 0.05
SHAPE = (270, 400)
DR = (271.0, 82.0)          # door dR's centre, in C's south wall
DO = (221.0, 186.0)         # door dO's centre, in R's south wall


def _plan():
    lab = np.zeros(SHAPE, np.int32)

    def box(c0, c1, r0, r1, k):
        lab[r0:r1, c0:c1] = k

    box(0, 400, 40, 80, 1)               # corridor C, 2 m
    box(262, 281, 80, 84, 2)             # dR, 0.9 m
    box(200, 300, 84, 184, 2)            # room R, 5 x 5 m
    box(212, 231, 184, 188, 3)           # dO, 0.9 m
    box(150, 260, 188, 260, 3)           # room O
    box(80, 99, 36, 40, 4)               # dT, 0.9 m, in C's north wall
    box(40, 140, 0, 36, 4)               # room T
    pts = {"rO": (200.0, 225.0), "dO": DO, "rR": (240.0, 134.0), "dR": (271.0, 60.0),
           "dT": (89.0, 60.0), "rT": (90.0, 18.0)}
    kinds = {n: ("door" if n.startswith("d") else "room") for n in pts}
    space = {"rO": "S3", "dO": "S2", "rR": "S2", "dR": "S1", "dT": "S1", "rT": "S4"}
    clear = {"rO": 1.5, "dO": 0.45, "rR": 2.4, "dR": 1.0, "dT": 1.0, "rT": 0.9}
    names = {"rO": "O", "rR": "R", "rT": "T"}
    scale = Scale(MPP, SHAPE[0])
    nodes = {n: Node(n, kinds[n], p, scale.to_m(p), clear[n], names.get(n), space[n])
             for n, p in pts.items()}

    chain = [("rO", "dO", "doorway"), ("dO", "rR", "doorway"), ("rR", "dR", "doorway"),
             ("dR", "dT", "corridor"), ("dT", "rT", "doorway")]
    edges = {e.id: e for e in (straight_edge(pts, u, v, k, MPP, 0.45) for u, v, k in chain)}
    doors = {
        "DO": Door("DO", DO, scale.to_m(DO), 0.9, ("S2", "S3"), node="dO"),
        "DR": Door("DR", DR, scale.to_m(DR), 0.9, ("S1", "S2"), node="dR"),
        "DT": Door("DT", (89.5, 38.0), scale.to_m((89.5, 38.0)), 0.9, ("S1", "S4"),
                   node="dT"),
    }
    spaces = labelled_spaces(lab, (("S1", "corridor", "corridor C", 1, None),
                                   ("S2", "room", "R", 2, "rR"), ("S3", "room", "O", 3, "rO"),
                                   ("S4", "room", "T", 4, "rT")), pts, MPP)
    return PlanModel("door onto a corridor", "<test>", SHAPE, scale, 0.25, nodes, edges,
                     doors, spaces, labels=lab)


@pytest.fixture(scope="module")
def answer():
    (ans,) = infer_routes(_plan(), [("rO", "rT")], RULES)
    return ans


def test_the_turn_through_the_door_onto_the_corridor_is_its_whole_turn(answer):
    """Truth: across R north-north-east to dR, through it and left (west) along C, about
    -110 ("normal left"), then T's door, the 1st on the right."""
    what = " | ".join(f"{s.text} [{s.node}]" for s in answer.steps)
    assert list(answer.nodes) == ["rO", "dO", "rR", "dR", "dT", "rT"], what
    heading_in = math.degrees(math.atan2(DR[1] - DO[1], DR[0] - DO[0]))
    assert -70.0 < heading_in < -60.0           # 20-30 degrees right of north
    at_dr = [s for s in answer.steps if s.door == "DR"]
    assert len(at_dr) == 1 and at_dr[0].kind == "turn", what
    assert at_dr[0].direction == "normal left" and at_dr[0].angle_deg < -80.0, what
    assert answer.turns == len([s for s in answer.steps if s.kind == "turn"]), what
    td = answer.target_door
    assert td is not None and (td.side, td.ordinal) == ("right", 1), what
