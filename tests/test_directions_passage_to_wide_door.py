"""The turn into a passage whose wide door lies ahead is told (issue 11; floor848 unnamed
room A -> D: "turn normal left and go 8 m, the target is the 1st door on your right" for a
walk north-east across an open area, a left turn of about 50 degrees into a 1.4 m passage
north, and 3 m up it to D's door).

The walked veto asked kbs.walked.across_to_door whether the walk from the passage's mouth
on to the target door is a bearing across the open area to a door in the wall alongside
(no turn: the walker counts the doors on that side as they cross): the bearing from the
walked path's corner at the mouth to the door's CENTRE was 23 degrees off the heading
before, under 45, so it said yes and the turn was dropped. The door is 3 m wide and its
centre lies to the right of the passage; the walked path turns 50 degrees at the mouth and
runs up the passage's left side to the door. The way on is now the walked path's, from the
corner to where it reaches the door.

Hand-made geometry (0.05 m/px, pixels ``(col, row)``, rows down; labels drawn space by
space, walls unlabelled): an open area H (15 x 7.5 m); room O below it, its door dO in H's
south wall; a passage P (1.4 m wide, 1.5 m long) north from H's north wall into a 3 x 3 m
vestibule on its right; room D north of it through door dD, 3 m wide, in the vestibule's
north wall, its centre 0.8 m right of the passage's axis; D's node north-west of the door.
Before: "Leave O, turn normal right and go 18 m, the target is the 1st door on your right",
no turn at the mouth.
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
SHAPE = (380, 360)
MOUTH = (254.0, 152.0)          # the passage's mouth on its axis


def _plan():
    lab = np.zeros(SHAPE, np.int32)

    def box(c0, c1, r0, r1, k):
        lab[r0:r1, c0:c1] = k

    box(20, 320, 150, 300, 1)            # open area H, 15 x 7.5 m
    box(240, 268, 120, 150, 1)           # passage P, 1.4 m wide
    box(240, 300, 60, 120, 1)            # its vestibule, 3 x 3 m
    box(240, 300, 56, 60, 3)             # door dD, 3 m, in the vestibule's north wall
    box(182, 358, 10, 56, 3)             # room D, centred on the door
    box(50, 70, 300, 304, 4)             # door dO, 1 m, in H's south wall
    box(20, 120, 304, 360, 4)            # room O
    pts = {"rO": (70.0, 332.0), "dO": (60.0, 302.0), "m": MOUTH, "dD": (254.0, 58.0),
           "rD": (200.0, 30.0)}
    kinds = {"rO": "room", "dO": "door", "m": "turning", "dD": "door", "rD": "room"}
    space = {"rO": "S4", "dO": "S1", "m": "S1", "dD": "S1", "rD": "S3"}
    clear = {"rO": 1.2, "dO": 0.5, "m": 0.7, "dD": 0.7, "rD": 1.1}
    names = {"rO": "O", "rD": "D"}
    scale = Scale(MPP, SHAPE[0])
    nodes = {n: Node(n, kinds[n], p, scale.to_m(p), clear[n], names.get(n), space[n])
             for n, p in pts.items()}

    chain = [("rO", "dO", "doorway"), ("dO", "m", "corridor"), ("m", "dD", "corridor"),
             ("dD", "rD", "doorway")]
    edges = {e.id: e for e in (straight_edge(pts, u, v, k, MPP, 0.7) for u, v, k in chain)}
    doors = {
        "DO": Door("DO", (60.0, 302.0), scale.to_m((60.0, 302.0)), 1.0, ("S1", "S4"),
                   node="dO"),
        "DD": Door("DD", (270.0, 58.0), scale.to_m((270.0, 58.0)), 3.0, ("S1", "S3"),
                   node="dD"),
    }
    spaces = labelled_spaces(lab, (("S1", "corridor", "hall", 1, None),
                                   ("S3", "room", "D", 3, "rD"), ("S4", "room", "O", 4, "rO")),
                             pts, MPP)
    return PlanModel("passage to a wide door", "<test>", SHAPE, scale, 0.25, nodes, edges,
                     doors, spaces, labels=lab)


@pytest.fixture(scope="module")
def answer():
    (ans,) = infer_routes(_plan(), [("rO", "rD")], RULES)
    return ans


def _heading(a, b) -> float:
    return math.degrees(math.atan2(b[1] - a[1], b[0] - a[0]))


def test_the_turn_into_the_passage_is_told_at_its_mouth(answer):
    """Truth: out of O's door bearing right (north-east across H), a left turn of about 50
    degrees at the passage's mouth ("normal left"), 4.5 m north, D's door ahead."""
    what = " | ".join(f"{s.text} [{s.node}]" for s in answer.steps)
    assert list(answer.nodes) == ["rO", "dO", "m", "dD", "rD"], what
    truth = _heading(MOUTH, (254.0, 58.0)) - _heading((60.0, 302.0), MOUTH)
    assert -60.0 < truth < -45.0
    turns = [s for s in answer.steps if s.kind == "turn"]
    assert [(s.node, s.direction) for s in turns] == [("m", "normal left")], what
    assert answer.turns == 1, what
    # D's door, in the wall across the passage's top, its centre 0.8 m right of the axis
    assert answer.target_door is not None and answer.target_door.side in ("ahead", "right"), \
        what
