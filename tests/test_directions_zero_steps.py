"""No "go 0 m" steps (issue 11; audit F3, F8 and stage889): a step whose walk is under half a
metre (:data:`kbs.directions.SHORT_WALK_M`) is folded into its neighbour so that what the walker
is told stays true, and ``turns`` = the turn steps = the summary's turnings (docs/angles.md,
"No 0 m steps"):

* a start at a lift whose first move is a turn is one step, "Leave Lift9, turn normal left and
  go 10 m" (kind ``turn``: counted, as the turn on leaving a lift after a ride);
* a door passed through centimetres before a corner is one step, "turn normal left through the
  door and go N m" (kind ``turn``, the door's id), and the door count restarts there;
* a junction or a door passed straight on just before the next instruction or the arrival is
  no step.

Plans: hand-made centre-line graphs (``tests/helpers_graph.make_model``, 0.05 m/px, pixels
``(col, row)``, rows down) whose geometry is the truth: the expected words are the bands of the
angles the walker turns (:func:`cognitive_map.turn_angle_deg`); and the two-level building of
``tests/test_building.py`` perceived and built (its lift's door faces the corridor's south wall:
west is left for a walker stepping out of it).
"""

from __future__ import annotations

import dataclasses
import json
import re

import pytest

from cognitive_map import Door, turn_angle_deg
from helpers_graph import make_model
from kbs import render
from kbs.directions import SHORT_WALK_M, Direction, compose_steps
from kbs.engine import infer_route
from kbs.rulebase import load_rules

RULES = load_rules()
M = 0.05                      # metres per pixel


def _word(angle: float) -> str:
    b = RULES.band_for(abs(angle))
    return b.left if angle < 0 else b.right


def _summary(ans) -> int:
    return int(re.search(r"(\d+) turnings?\.$", ans.text()).group(1))


def _one_truth(ans) -> list:
    """The turn steps, after checking no step walks 0 m and turns = turn steps = JSON =
    summary = the picture's numbered steps."""
    turns = [s for s in ans.steps if s.kind == "turn"]
    assert ans.turns == len(turns) == ans.to_json()["turns"] == _summary(ans), ans.text()
    for s in ans.steps:
        assert not re.search(r"\b0 m\b", s.text), ans.text()
        if s.kind not in ("arrive", "lift", "stairs"):
            assert s.distance_m >= SHORT_WALK_M, ans.text()
    # the picture numbers the steps as the text does: every step but the arrival at a route
    # node, in walking order (kbs.render draws step i at steps[i - 1].node)
    at = [list(ans.nodes).index(s.node) for s in ans.steps[:-1]]
    assert at == sorted(at), ans.text()
    return turns


def _spaced(m, spaces: dict[str, str]):
    """``m`` with node ``id`` in space ``spaces[id]``."""
    nodes = dict(m.nodes)
    for nid, sp in spaces.items():
        nodes[nid] = dataclasses.replace(nodes[nid], space=sp)
    return dataclasses.replace(m, nodes=nodes)


# --------------------------------------------------------------------------- a lift's start

def lift_plan(offset_m: float):
    """A lift (node L, its door) ``offset_m`` south of an east-west corridor's junction J; the
    corridor runs 10 m west to room West's door (north side) and 10 m east to room East's
    (north side). A walker steps out of the lift facing north."""
    off = offset_m / M
    pts = {"L": (500.0, 512.0 + off), "J": (500.0, 512.0), "WD": (300.0, 512.0),
           "ED": (700.0, 512.0), "WE": (200.0, 512.0), "EE": (800.0, 512.0)}
    m = make_model(pts, [("L", "J", {"kind": "doorway"}), ("J", "WD"), ("WD", "WE"), ("J", "ED"),
                         ("ED", "EE")],
                   rooms={"West": ("WD", (300.0, 440.0)), "East": ("ED", (700.0, 440.0))},
                   m_per_px=M, clearance_m=0.9,
                   kinds={"L": "lift", "WE": "dead_end", "EE": "dead_end"})
    nodes = dict(m.nodes)
    nodes["L"] = dataclasses.replace(nodes["L"], name="Lift9")
    return dataclasses.replace(m, nodes=nodes)


@pytest.mark.parametrize("offset_m", [0.3, 0.45])
@pytest.mark.parametrize("room", ["West", "East"])
def test_a_start_at_a_lift_whose_first_move_is_a_turn_is_one_counted_step(room, offset_m):
    m = lift_plan(offset_m)
    ans = infer_route(m, "L", f"R:{room}", RULES)
    turns = _one_truth(ans)
    # truth: stepping out north, then along the corridor to the room's door
    want = _word(turn_angle_deg(m.nodes["L"].px, m.nodes["J"].px, m.nodes[f"{room[0]}D"].px))
    assert want.endswith("left" if room == "West" else "right")
    first = ans.steps[0]
    assert first.text == f"Leave Lift9, turn {want} and go 10 m", ans.text()
    assert first.kind == "turn" and first.direction == want and first.node == "J"
    assert len(turns) == 1 == ans.turns
    assert ans.steps[-1].text == "The target is the 1st door on your " + \
        ("right" if room == "West" else "left")


def test_a_lift_start_walked_a_metre_before_the_turn_keeps_its_start_step():
    # 1.5 m out of the lift before the corridor: a step a person walks, so it stays one
    m = lift_plan(1.5)
    ans = infer_route(m, "L", "R:West", RULES)
    _one_truth(ans)
    assert ans.steps[0].text == "Start at Lift9 and go 2 m" and ans.steps[0].kind == "walk"
    assert ans.steps[1].kind == "turn" and ans.turns == 1


# --------------------------------------------------------------------------- a door at a corner

def corner_door_plan(offset_m: float, north: bool):
    """A corridor C1 east from the entrance E (20 m), past room Before's door (north side, 10
    m), to a door X into corridor C2; C2's corner Y lies ``offset_m`` east of X, and C2 runs 10
    m north (``north``) or south to room Target's door T on its west side, then on 5 m."""
    off = offset_m / M
    s = -1.0 if north else 1.0
    pts = {"E": (100.0, 500.0), "B": (300.0, 500.0), "X": (500.0, 500.0),
           "Y": (500.0 + off, 500.0), "T": (500.0 + off, 500.0 + s * 200.0),
           "Z": (500.0 + off, 500.0 + s * 300.0)}
    m = make_model(pts, [("E", "B"), ("B", "X"), ("X", "Y"), ("Y", "T"), ("T", "Z")],
                   rooms={"Before": ("B", (300.0, 440.0)),
                          "Target": ("T", (440.0, 500.0 + s * 200.0))},
                   m_per_px=M, clearance_m=0.9,
                   kinds={"E": "entrance", "X": "door", "Y": "turning", "Z": "dead_end"})
    m = _spaced(m, {"E": "C1", "B": "C1", "Y": "C2", "T": "C2", "Z": "C2"})
    x = m.nodes["X"].px
    doors = dict(m.doors)
    doors["DX"] = Door("DX", x, m.scale.to_m(x), 0.9, ("C1", "C2"), node="X")
    return dataclasses.replace(m, doors=doors)


@pytest.mark.parametrize("offset_m", [0.2, 0.4])
@pytest.mark.parametrize("north", [True, False])
def test_a_door_passed_through_at_a_corner_is_one_turn_through_the_door(offset_m, north):
    m = corner_door_plan(offset_m, north)
    ans = infer_route(m, "E", "R:Target", RULES)
    turns = _one_truth(ans)
    want = _word(turn_angle_deg(m.nodes["X"].px, m.nodes["Y"].px, m.nodes["T"].px))
    assert want.endswith("left" if north else "right")
    # one step: the turn through the door (no "go through the door and go 0 m" before it)
    assert [s.text for s in ans.steps[:2]] == \
        ["Start at E and go 20 m", f"Turn {want} through the door and go 10 m"], ans.text()
    (turn,) = turns
    assert turn.door == "DX" and turn.direction == want and ans.turns == 1
    assert not any(s.direction == "through" for s in ans.steps)
    # the target's door, west of C2: on the left walking north, on the right walking south;
    # the count restarts through the door (room Before's door, on C1, is not counted)
    side = "left" if north else "right"
    assert ans.steps[-1].text == f"The target is the 1st door on your {side}", ans.text()
    assert (ans.target_door.side, ans.target_door.ordinal) == (side, 1)
    assert dict(render.route_doors(m, ans))["D:Target"] == f"{side[0].upper()}1"


def test_a_door_a_walker_goes_through_a_metre_before_the_corner_keeps_its_step():
    m = corner_door_plan(1.5, True)
    ans = infer_route(m, "E", "R:Target", RULES)
    _one_truth(ans)
    assert [s.direction for s in ans.steps[1:3]] == ["through", "normal left"], ans.text()
    assert ans.steps[1].text == "Go through the door and go 2 m"


# --------------------------------------------------------------------------- composing steps

def test_short_continues_fold_away_and_never_a_turn():
    """compose_steps on a walk whose distances are given (metres): a junction 0.3 m before a
    turn and a door 0.2 m before the arrival are no steps; a turn 0.3 m before the next is
    kept (folding it would change the turns)."""
    nodes = ["S", "A", "B", "C", "D", "E", "F"]
    cum = [0.0, 8.0, 8.3, 15.0, 15.3, 22.0, 22.2]
    dirs = [Direction(1, "A", "straight", 2.0, True, kind="continue", decision="junction"),
            Direction(2, "B", "normal left", -90.0, False),
            Direction(3, "C", "normal right", 90.0, False),
            Direction(4, "D", "normal left", -90.0, False),
            Direction(5, "E", "straight", 1.0, True, kind="continue", decision="door", door="D1")]
    steps = compose_steps(nodes, cum, 6, dirs, RULES, "room 1")
    assert [s.text for s in steps] == ["Start at room 1 and go 8 m",
                                       "Turn normal left and go 7 m",
                                       "Turn normal right and go 1 m",
                                       "Turn normal left and go 7 m"]
    assert [s.node for s in steps] == ["S", "B", "C", "D"]
    # a door straight on 0.3 m before a junction: one "through" step walked on past it
    dirs = [Direction(1, "A", "straight", 0.0, True, kind="continue", decision="door", door="D2"),
            Direction(2, "B", "straight", 0.0, True, kind="continue", decision="junction")]
    steps = compose_steps(nodes[:4], [0.0, 5.0, 5.3, 12.0], 3, dirs, RULES, "room 1")
    assert [s.text for s in steps] == ["Start at room 1 and go 5 m",
                                       "Go through the door and go 7 m"]
    assert steps[1].door == "D2"


def test_a_door_at_the_far_side_of_a_doorway_turned_through_is_no_step():
    """A turn through a door and a door passed straight on at the same station (a thick wall
    drawn as two doors: floor302 D48 and D41, "turn light left through the door and go 0 m /
    go through the door and go 3 m"): one step, the turn through the doorway walked on over
    its other side."""
    nodes = ["S", "A", "B", "C", "D"]
    cum = [0.0, 8.0, 8.0, 11.0, 14.0]
    dirs = [Direction(1, "A", "light left", -25.0, False, kind="turn", decision="door",
                      door="D48"),
            Direction(2, "B", "straight", 0.0, True, kind="continue", decision="door",
                      door="D41"),
            Direction(3, "C", "normal right", 86.0, False)]
    steps = compose_steps(nodes, cum, 4, dirs, RULES, "room 1")
    assert [s.text for s in steps] == ["Start at room 1 and go 8 m",
                                       "Turn light left through the door and go 3 m",
                                       "Turn normal right and go 3 m"]
    assert steps[1].door == "D48"


# --------------------------------------------------------------------------- the building's lift

@pytest.fixture(scope="module")
def twofloor(tmp_path_factory):
    from test_building import cogmap, make_building

    folder = tmp_path_factory.mktemp("zero_steps")
    db = f"sqlite:///{folder / 'kb.db'}"
    cogmap("build", str(make_building(folder)), "--db", db, "-q")
    return db


@pytest.mark.parametrize("room,word", [("G_west_room", "left"), ("G_east_room", "right")])
def test_the_building_lift_start_is_left_turning_into_the_corridor(twofloor, room, word):
    from test_building import cogmap

    a = json.loads(cogmap("route", "--db", twofloor, "--plan", "twofloor_G", "--from", "LiftA",
                          "--to", room, "--json").stdout)
    steps = a["steps"]
    assert steps[0]["text"].startswith("Leave LiftA, turn ") and \
        steps[0]["direction"].endswith(word), steps
    assert steps[0]["kind"] == "turn"
    assert a["turns"] == sum(s["kind"] == "turn" for s in steps)
    assert not any(re.search(r"\b0 m\b", s["text"]) for s in steps)
