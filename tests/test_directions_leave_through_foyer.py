"""The turn out of a room whose door opens into a small foyer (issue 11; floor302 unnamed
room AK -> C: "Leave unnamed room AK, turn light right and go 4 m, turn normal right through
the door and go 1 m, turn normal right through the door ..." where the walker steps out of
AK's door heading south, turns right once, walks west through two small rooms and a door
and turns right again, north).

The foyer's node lies 1.3 m past the door, and the leave turn's window (the centre line's
bends within settle_m of the door, kbs.route_walk._leave_window) stopped at a room: the
leave was the door node's own bend (+17, "light right") and the foyer's bend (+73) became
a turn of its own, the walker told to turn right twice for one right turn. Nor was the
walked leave measured: less than a stride of walked path was left between the folded
bends and the next turn.

Hand-made geometry (0.05 m/px, pixels ``(col, row)``, rows down; labels drawn room by
room, walls unlabelled): room O (3 x 3 m) with its door dO (0.7 m) in its south wall onto
the foyer F (3.5 x 2.3 m); F open to room B along its whole west side (an opening as wide
as the rooms, no doorway); B's door dH (1.4 m) in its west wall into room D (5.3 x 7 m);
D's door dT (1 m) in its north wall near its west end into room T. The walker: south out
of dO, right (west) through F, B and dH, right (north) in D to dT, ahead.
"""

from __future__ import annotations


import numpy as np
import pytest

from cognitive_map import Door, Node, PlanModel, Scale
from helpers_graph import labelled_spaces, straight_edge
from kbs.engine import infer_routes
from kbs.rulebase import load_rules

RULES = load_rules()
MPP = 0.05
SHAPE = (260, 360)


def _plan():
    lab = np.zeros(SHAPE, np.int32)

    def box(c0, c1, r0, r1, k):
        lab[r0:r1, c0:c1] = k

    box(240, 300, 40, 100, 1)            # room O, 3 x 3 m
    box(263, 277, 100, 104, 2)           # its door dO, 0.7 m, in the wall row 100-104
    box(230, 300, 104, 150, 2)           # foyer F, 3.5 x 2.3 m
    box(150, 230, 104, 150, 3)           # room B, open to F along F's west side
    box(146, 150, 113, 141, 4)           # dH, 1.4 m, in B's west wall
    box(40, 146, 60, 200, 4)             # room D
    box(60, 80, 56, 60, 5)               # dT, 1 m, in D's north wall
    box(40, 146, 10, 56, 5)              # room T
    pts = {"rO": (270.0, 70.0), "dO": (270.0, 102.0), "rF": (262.0, 128.0),
           "dF": (230.0, 127.0), "rB": (188.0, 127.0), "dH": (148.0, 127.0),
           "rD": (90.0, 130.0), "dT": (70.0, 58.0), "rT": (70.0, 30.0)}
    kinds = {n: ("door" if n.startswith("d") else "room") for n in pts}
    space = {"rO": "S1", "dO": "S2", "rF": "S2", "dF": "S3", "rB": "S3", "dH": "S4",
             "rD": "S4", "dT": "S5", "rT": "S5"}
    clear = {"rO": 1.4, "dO": 0.35, "rF": 1.1, "dF": 1.1, "rB": 1.1, "dH": 0.7,
             "rD": 2.5, "dT": 0.5, "rT": 1.2}
    names = {"rO": "O", "rF": "F", "rB": "B", "rD": "D", "rT": "T"}
    scale = Scale(MPP, SHAPE[0])
    nodes = {n: Node(n, kinds[n], p, scale.to_m(p), clear[n], names.get(n), space[n])
             for n, p in pts.items()}

    order = list(pts)
    edges = {e.id: e for e in (straight_edge(pts, u, v, "doorway", MPP, 0.5)
                               for u, v in zip(order, order[1:]))}
    doors = {
        "DO": Door("DO", pts["dO"], scale.to_m(pts["dO"]), 0.7, ("S1", "S2"), node="dO"),
        "DF": Door("DF", pts["dF"], scale.to_m(pts["dF"]), 2.3, ("S2", "S3"), node="dF"),
        "DH": Door("DH", pts["dH"], scale.to_m(pts["dH"]), 1.4, ("S3", "S4"), node="dH"),
        "DT": Door("DT", pts["dT"], scale.to_m(pts["dT"]), 1.0, ("S4", "S5"), node="dT"),
    }
    spaces = labelled_spaces(lab, [(sid, "room", names[node], k, node) for sid, k, node in
                                   (("S1", 1, "rO"), ("S2", 2, "rF"), ("S3", 3, "rB"),
                                    ("S4", 4, "rD"), ("S5", 5, "rT"))], pts, MPP)
    return PlanModel("foyer", "<test>", SHAPE, scale, 0.25, nodes, edges, doors, spaces,
                     labels=lab)


@pytest.fixture(scope="module")
def answer():
    (ans,) = infer_routes(_plan(), [("rO", "rT")], RULES)
    return ans


def test_the_turn_out_through_the_foyer_is_one_leave_turn(answer):
    """Truth: leave O turning right (south to west: +90, "normal right"), one right turn
    in D (west to north, "normal right"), T's door ahead. Before: "turn light right" out of
    the door and a second right turn at the foyer."""
    what = " | ".join(s.text for s in answer.steps)
    assert list(answer.nodes) == ["rO", "dO", "rF", "dF", "rB", "dH", "rD", "dT", "rT"]
    assert answer.steps[0].text.startswith("Leave O, turn normal right"), what
    turns = [s for s in answer.steps if s.kind == "turn"]
    assert [s.direction for s in turns] == ["normal right"], what
    assert answer.turns == 1, what
    # no step at the foyer: the first step walks on to the door into D
    assert all(s.node not in ("rF", "dF") for s in answer.steps), what
    assert answer.target_door is not None and answer.target_door.side == "ahead", what
