"""Directions on perceived plans equal the generator's truth route by route (issue 11): the
cases the held-out benchmark (``python -m bench directions``) found wrong, at seeds of their
own. A wide concourse's open end, a walk from a hall's entrance angling at once to a door
near it, a cross drawn at 50 degrees (its junction thinned to two nodes) and a loop whose
side corridor turns parallel to the walk."""

from __future__ import annotations

import math

import numpy as np
import pytest

from kbs.engine import infer_routes
from kbs.rulebase import load_rules
from perception.pipeline import perceive_array
from perception.synth import generate
from perception.synth.halls import pillared_hall, seated_concourse

from helpers_truth_graph import optimal


def _reverses(px) -> bool:
    px = np.asarray(px, dtype=float)
    for i in range(1, len(px) - 1):
        d1, d2 = px[i] - px[i - 1], px[i + 1] - px[i]
        if min(np.hypot(*d1), np.hypot(*d2)) < 1e-9:
            continue
        if abs(math.degrees(math.atan2(d1[0] * d2[1] - d1[1] * d2[0], float(d1 @ d2)))) >= 170:
            return True
    return False


def misses(img, plan, min_length_m: float = 0.0) -> list[str]:
    """Every generated route from the entrance (of at least ``min_length_m``) answered on
    the perceived plan, against the truth: the room perceived, a route found, the number of
    turn steps, the target door's side and ordinal (from the last turn), no reversal of 170
    degrees or more."""
    tr = plan.truth
    m = perceive_array(img, tr["m_per_px"], plan.annotations, name="held-out")
    ent = next(e.node for e in m.entrances.values())
    rooms = {s.name: s.node for s in m.spaces.values() if s.kind == "room"}
    mine = [r for r in tr["routes"] if r["length_m"] >= min_length_m]
    out = [f"{r['to']}: not perceived" for r in mine if r["to"] not in rooms]
    routes = [r for r in mine if r["to"] in rooms]
    answers = infer_routes(m, [(ent, rooms[r["to"]]) for r in routes], load_rules())
    for r, ans in zip(routes, answers):
        want = optimal(r)
        turns = [s for s in ans.steps if s.kind == "turn"]
        if len(turns) != want["turns"] or ans.turns != want["turns"]:
            out.append(f"{r['to']}: {len(turns)} turns, truth {want['turns']}: {ans.text()}")
        td = ans.target_door
        got = (td.side, td.ordinal) if td else None
        if got != (want["side"], want["ordinal_from_turn"]):
            out.append(f"{r['to']}: door {got}, truth {(want['side'], want['ordinal_from_turn'])}")
        if _reverses(ans.waypoints_px):
            out.append(f"{r['to']}: a reversal")
    return out


def test_a_concourse_open_end_keeps_its_centre_line_and_its_doors():
    """The concourse is open for its first 15 m (10 m wide): its centre line reaches the end
    wall there, so rooms 101-108 are reached by their own doors and counted from the
    entrance (the centre line used to be pruned back to the first seating, 17 m from room
    101's door: no route to 107, and 'turn normal right and go 0 m' to 101)."""
    img, plan = seated_concourse(1, 20)
    assert misses(img, plan) == []


def test_bearing_across_a_concourse_to_a_door_beside_the_walk_is_no_turn():
    """On a 10 m concourse with 50 rooms a side the walker passes the last island of seating
    on the south side and bears left across to room 179's door in the north wall, 15 m on:
    the walk has no corner, so 'go 168 m, the 40th door on your left', not 'go 153 m, turn
    normal left and go 15 m, the 4th door on your left'
    (kbs.walked.across_to_door; held-out concourse s115 room 197 the same)."""
    img, plan = seated_concourse(1, 50)
    assert misses(img, plan, min_length_m=150.0) == []


def test_a_walk_from_a_hall_entrance_angling_to_a_near_door_is_no_turn():
    """In an 8 m hall with two rows of pillars the walked path leaves the entrance straight
    for a door 2 m along the side wall: 'go 4 m, the 1st door on your left', with no 'turn
    light right and go 1 m' round the first pillar (the walker faces into the hall at the
    start)."""
    img, plan = pillared_hall(2, 8.0, 2)
    assert misses(img, plan) == []


def test_a_cross_drawn_at_an_angle_turns_once_at_its_junction():
    """A cross at 50 degrees thins to two three-way nodes 0.2 m apart; the route through
    them is one turn the walker makes, not 'turn normal right and go 0 m, turn hard right'
    with a reversal over the stub between them."""
    p = generate(layout="cross", seed=9, rotation_deg=50.0)
    assert misses(p.image, p) == []


@pytest.mark.parametrize("seed", [5, 10])
def test_doors_on_a_loop_are_counted_on_the_walls_walked_past(seed):
    """A loop's short cut leaves the north corridor and turns parallel to it: a door down
    it is not beside the walk along the north corridor (seed 10 counted room 122's door,
    9 m down it, as the 1st on the right); a door at a corner belongs to the leg whose wall
    it is in."""
    p = generate(layout="loop", seed=seed)
    assert misses(p.image, p) == []


def test_crossing_a_concourse_to_a_door_in_its_far_wall_is_no_turn():
    """On the seated concourse s18 the walk to room 135 hugs the south side round the
    seating for 65 m and then crosses over 15 m to the door in the north wall: the walker
    is still passing the doors on their left, and the centre line's junction there is its
    braid round the seating, so 'go 75 m, the 18th door on your left', not 'go 62 m, turn
    normal left and go 14 m, the 3rd door on your left' (kbs.walked.own_wall; held-out
    concourse s123 rooms 131 and 133 the same, crossed at 77 degrees)."""
    img, plan = seated_concourse(18, 20)
    assert misses(img, plan) == []


@pytest.mark.parametrize("seed", [10, 23])
def test_a_door_beside_the_walk_just_inside_a_concourse_is_no_turn(seed):
    """Room 105 of the seated concourse, 12 m from the entrance: its door's wall runs along
    the way walked and it lies ahead, a door beside the walker. The check that such a door
    is in the walker's own wall (kbs.walked.own_wall, for a door at the end of a short arm
    off a junction) was made from the walk's start, the entrance in the concourse's end
    wall, and its line along the door's wall ran inside that wall: "go 8 m, turn normal
    left and go 4 m, the 1st door on your left" for "go 12 m, the 3rd door on your left"
    (held-out s125 the same)."""
    img, plan = seated_concourse(seed, 20)
    near = [x for x in misses(img, plan) if int(x.split(":")[0]) <= 112]
    assert near == []
