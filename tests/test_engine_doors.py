"""Door ordinals on generated corridors with doors on both sides, walked both ways: the
target door's side for the walker and its rank among the doors on that side, in walking
order. The oracle is the generator's own door record (side relative to the corridor's
drawing direction, offset along it), not the engine's geometry."""

from __future__ import annotations

import pytest

from helpers_truth_graph import entrance_node, model_from_truth
from kbs.engine import infer_routes
from kbs.rulebase import load_rules

FLIP = {"left": "right", "right": "left"}


def expected(doors, origin_door, target_door):
    """(side, ordinal, of) for walking from origin_door's offset (None: the corridor's start)
    to target_door along one straight corridor."""
    t = doors[target_door]
    o = doors[origin_door]["offset_m"] if origin_door else -1.0
    forward = t["offset_m"] > o
    side = t["side"] if forward else FLIP[t["side"]]
    same = [d for d in doors.values() if d["side"] == t["side"] and d["id"] != origin_door]
    if forward:
        before = [d for d in same if o < d["offset_m"] < t["offset_m"]]
        ahead = [d for d in same if d["offset_m"] > t["offset_m"]]
    else:
        before = [d for d in same if t["offset_m"] < d["offset_m"] < o]
        ahead = [d for d in same if d["offset_m"] < t["offset_m"]]
    return side, len(before) + 1, len(before) + 1 + len(ahead)


CASES = [dict(seed=0), dict(seed=3, rotation_deg=37.0), dict(seed=5, rotation_deg=90.0),
         dict(seed=2, rotation_deg=-150.0, rooms_per_side=6)]


@pytest.fixture(scope="module", params=CASES, ids=lambda c: str(c))
def corridor(request):
    from perception.synth import generate

    truth = generate(layout="straight", **request.param).truth
    m = model_from_truth(truth)
    doors = {d["id"]: d for d in truth["doors"]}
    room_door = {d["room"]: d["id"] for d in truth["doors"]}
    assert {d["side"] for d in doors.values()} == {"left", "right"}
    return m, doors, room_door


def check(answers, doors, room_door, origin_door):
    ordinals = {"left": set(), "right": set()}
    for ans in answers:
        td = ans.target_door
        side, n, of = expected(doors, origin_door, room_door[ans.target])
        assert (td.door, td.side, td.ordinal, td.of) == (room_door[ans.target], side, n, of), \
            ans.target
        assert ans.steps[-1].text == f"The target is the {n}{'st' if n == 1 else 'nd' if n == 2 else 'rd' if n == 3 else 'th'} door on your {side}"
        ordinals[side].add((n, of))
    return ordinals


def test_walking_along_the_corridor(corridor):
    m, doors, room_door = corridor
    e = entrance_node(m)
    answers = infer_routes(m, [(e, r) for r in room_door], load_rules())
    ordinals = check(answers, doors, room_door, None)
    for side, seen in ordinals.items():       # first, middle and last on both sides
        (of,) = {o for _, o in seen}
        assert {n for n, _ in seen} == set(range(1, of + 1)) and of >= 3, side


def test_walking_back_from_the_far_end(corridor):
    m, doors, room_door = corridor
    far = max(room_door, key=lambda r: doors[room_door[r]]["offset_m"])
    answers = infer_routes(m, [(far, r) for r in room_door if r != far], load_rules())
    ordinals = check(answers, doors, room_door, room_door[far])
    assert all(ans.turns == 0 for ans in answers)
    for side, seen in ordinals.items():
        ns = {n for n, _ in seen}
        assert 1 in ns and max(ns) >= 3, side


def test_walking_both_ways_from_the_middle(corridor):
    m, doors, room_door = corridor
    by_offset = sorted(room_door, key=lambda r: doors[room_door[r]]["offset_m"])
    mid = by_offset[len(by_offset) // 2]
    answers = infer_routes(m, [(mid, r) for r in room_door if r != mid], load_rules())
    check(answers, doors, room_door, room_door[mid])
    sides = {(a.target_door.side, doors[room_door[a.target]]["side"]) for a in answers}
    assert ("left", "right") in sides or ("right", "left") in sides   # some walked backwards


def _hand_corridor():
    """Entrance S, a straight corridor east through door nodes P1..P4 (C1 then C2, no turn);
    rooms a (P1, left), b (P2, left, tagged cupboard), c (P3, right), d (P4, left)."""
    from helpers_graph import make_model

    pts = {"S": (0, 300), "P1": (100, 300), "P2": (200, 300), "P3": (300, 300),
           "P4": (400, 300), "X": (500, 300)}
    edges = [("S", "P1"), ("P1", "P2"), ("P2", "P3", {"corridor": "C2"}),
             ("P3", "P4", {"corridor": "C2"}), ("P4", "X", {"corridor": "C2"})]
    rooms = {"a": ("P1", (100, 250)), "b": ("P2", (200, 250), ["cupboard"]),
             "c": ("P3", (300, 350)), "d": ("P4", (400, 250))}
    return make_model(pts, edges, rooms=rooms)


def _doors_rules(tmp_path, **doors):
    import shutil

    from kbs.rulebase import default_rules_dir
    d = tmp_path / "rules"
    shutil.copytree(default_rules_dir(), d)
    p = d / "doors.toml"
    text = p.read_text()
    for key, value in doors.items():
        old = next(ln for ln in text.splitlines() if ln.startswith(f"{key} ="))
        text = text.replace(old, f"{key} = " + repr(value).replace("'", '"'))
    p.write_text(text)
    return load_rules(d)


def test_ignored_tags_and_same_corridor_mode(tmp_path):
    from kbs.engine import infer_route

    m = _hand_corridor()
    default = infer_route(m, "S", "R:d", load_rules()).target_door
    assert (default.side, default.ordinal) == ("left", 3)       # a, b, d
    rb = _doors_rules(tmp_path / "i", ignore_tags=["cupboard"])
    assert infer_route(m, "S", "R:d", rb).target_door.ordinal == 2   # a, d
    assert infer_route(m, "S", "R:b", rb).target_door.ordinal == 2   # the target always counts
    rb = _doors_rules(tmp_path / "s", last_corridor="same_corridor")
    # from C2's first node P2 (a door there counts, as at a turning): b, d
    assert infer_route(m, "S", "R:d", rb).target_door.ordinal == 2
    text = infer_route(m, "S", "R:c", rb).steps[-1].text
    assert text == "The target is the 1st door on your right"


def test_starting_at_the_target_door_or_the_target():
    from kbs.engine import infer_route

    m = _hand_corridor()
    at_door = infer_route(m, "P4", "R:d", load_rules())
    assert at_door.target_door is None
    assert [s.text for s in at_door.steps] == ["You have arrived at d"]
    here = infer_route(m, "S", "S", load_rules())
    assert [s.direction for s in here.steps] == ["arrive"] and here.length_m == 0


def test_a_start_place_inside_a_room_does_not_count_its_own_door():
    # an entrance inside room a (a suite's start place, joined to a's centre by a room
    # edge): the walker leaves through a's door, which is behind, not beside, the way
    import dataclasses
    import math

    from kbs.engine import infer_route
    from cognitive_map import Edge, Node

    m = _hand_corridor()
    room = m.nodes["R:a"]
    q = (room.px[0] - 30, room.px[1] - 20)
    m.nodes["Q"] = Node("Q", "entrance", q, m.scale.to_m(q), 1.0, name="suite", space=room.space)
    m.edges["Wq"] = Edge("Wq", "Q", "R:a", math.dist(q, room.px) * m.scale.m_per_px, 1.0,
                         (q, room.px), kind="room")
    td = infer_route(m, "Q", "R:d", load_rules()).target_door
    assert (td.side, td.ordinal) == ("left", 2)        # b, d; not a, b, d
    assert dataclasses.asdict(infer_route(m, "R:a", "R:d", load_rules()).target_door) == \
        dataclasses.asdict(td)
