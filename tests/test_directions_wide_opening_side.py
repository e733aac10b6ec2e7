"""A wide opening walked into off head-on (issue 11 point 3, audit F1: floor848, room E ->
room A). The walker heads along a hall with the room on their right and bears into its 2.8 m
opening about 40 degrees off head-on, crossing it near its near end: the opening's centre
lies more than 0.5 m LEFT of their line, although their line goes through the opening and
the room is on their right. The target door's side is the side of the walker the room lies
on for their walking direction there, the same in the text, the JSON, `cogmap why --door`
and the picture's label; it was "the 1st door on your left" (the facing-door rule of audit
F1b took the side of the opening's centre).

The plan is generated (:func:`perception.synth.generate`, layout ``straight``): an 8 m hall
with rooms 6 m wide on both walls, each with a 2.8 m opening, perceived as the benchmark does
(:func:`perception.pipeline.perceive_array`); the truth is the generator's (the side of the
door for the hall's way, :mod:`perception.synth.truth`). From the entrance, in the middle of
the hall's end wall, the walk to the first rooms crosses the hall at 20-40 degrees off their
openings' normals.
"""

from __future__ import annotations

import math
from functools import lru_cache

import pytest

from cognitive_map import side_of
from kbs import render
from kbs.directions import ordinal
from kbs.engine import infer_routes
from kbs.explain import explain_door
from kbs.rulebase import load_rules

DOOR_M = 2.8


@lru_cache(maxsize=2)
def _hall(seed: int):
    """``(plan model, truth, answers)``: every truth route from the entrance, answered."""
    from perception.pipeline import perceive_array
    from perception.synth import generate

    plan = generate(layout="straight", seed=seed, corridor_width_m=8.0, door_width_m=DOOR_M,
                    room_width_m=6.0)
    tr = plan.truth
    m = perceive_array(plan.image, tr["m_per_px"], plan.annotations, name="wide openings")
    entrance = next(e.node for e in m.entrances.values())
    rooms = {s.name: s.node for s in m.spaces.values() if s.kind == "room"}
    routes = [r for r in tr["routes"] if r["to"] in rooms]
    assert len(routes) == len(tr["routes"])
    answers = infer_routes(m, [(entrance, rooms[r["to"]]) for r in routes], load_rules())
    return m, tr, list(zip(routes, answers))


def _crossing(waypoints, door, m_per_px):
    """Where the walked path (pixels) crosses the truth door's wall line (the generator's
    doors are in walls along the hall, rows fixed): ``(metres along the wall from the door's
    centre, degrees off the opening's normal, the side of the centre for that segment)``."""
    c = door["centre_px"]
    w = [tuple(p) for p in waypoints]
    for a, b in zip(w, w[1:]):
        if (a[1] - c[1]) * (b[1] - c[1]) < 0:
            t = (c[1] - a[1]) / (b[1] - a[1])
            x = a[0] + t * (b[0] - a[0])
            deg = math.degrees(math.atan2(abs(b[0] - a[0]), abs(b[1] - a[1])))
            return (x - c[0]) * m_per_px, deg, side_of(a, b, c)
    return None


@pytest.mark.parametrize("seed", [2, 4])
def test_a_wide_opening_walked_into_off_head_on_is_on_the_side_its_room_lies(seed):
    m, tr, answered = _hall(seed)
    doors = {d["id"]: d for d in tr["doors"]}
    # the case: room 102 lies on the walker's right; their path goes into its opening more
    # than 15 degrees (a turn) and less than 45 (its wall faces them) off head-on, within
    # the opening, with its centre more than 0.5 m (the door ahead's line) on their LEFT
    r, ans = next((r, a) for r, a in answered if r["to"] == "102")
    assert r["side"] == "right"
    cross = _crossing(ans.waypoints_px, doors[r["target_door"]], tr["m_per_px"])
    assert cross is not None, ans.waypoints_px
    along_m, deg, centre_side = cross
    assert 0.5 < abs(along_m) < DOOR_M / 2 and 15.0 < deg < 45.0, cross
    assert centre_side == "left", cross
    for r, ans in answered:
        td = ans.target_door
        js = ans.to_json()
        assert (td.side, td.ordinal) == (r["side"], r["ordinal_from_turn"]), \
            (r["to"], ans.text())
        assert (js["target_door"]["side"], js["target_door"]["ordinal"]) == \
            (td.side, td.ordinal)
        assert ans.steps[-1].text.endswith(f"{ordinal(td.ordinal)} door on your {td.side}"), \
            ans.steps[-1].text
        why = explain_door(ans)
        assert f"is the {td.ordinal}" in why and f"door on your {td.side}" in why, why
        labels = {m.doors[k].name: v for k, v in dict(render.route_doors(m, ans)).items()}
        assert labels.get(r["target_door"]) == f"{td.side[0].upper()}{td.ordinal}", \
            (r["to"], labels)
