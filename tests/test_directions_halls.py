"""Doors in wide halls (issue 11): a hall's centre line has several parallel strands (round a
row of pillars, seating), and a door hangs on the strand nearest it, often not the one the
route follows. The target door's side and ordinal are counted against the walked path, so
they equal the generator's ground truth in the text, the JSON, the picture's L/R labels and
`cogmap why --door`, for doors on both walls; the centre line's weave between strands gives
no turn."""

from __future__ import annotations

import pytest

from kbs import render
from kbs.directions import ordinal
from kbs.engine import infer_routes
from kbs.explain import explain_door
from kbs.rulebase import load_rules


def pillared_hall(width_m: float, pillars: bool = True):
    """A generated straight hall ``width_m`` wide, rooms (one door each) on both walls, and
    (``pillars``) a row of square pillars down its middle every 4 m
    (:func:`perception.synth.halls.pillared_hall`)."""
    from perception.synth.halls import pillared_hall as hall

    return hall(1, width_m, 1 if pillars else 0)


def turn_steps(ans):
    return [s for s in ans.steps if s.kind == "turn"]


@pytest.mark.parametrize("width_m,pillars", [(6.0, True), (8.0, True), (8.0, False),
                                             (10.0, False), (12.0, False)])
def test_doors_on_both_walls_of_a_wide_hall_are_counted_as_the_truth(width_m, pillars):
    """With pillars the centre line has two strands; without, an 8-12 m hall is a room to
    perception (the route crosses it by its centre node): either way the doors are counted
    along the walked path. In the 12 m hall the walk from the entrance, in the middle of the
    end wall, to a door near it crosses the hall at about 47 degrees: the doors of that wall
    before it are still passed (where the walker draws level with them along their wall)."""
    from perception.pipeline import perceive_array

    img, plan = pillared_hall(width_m, pillars=pillars)
    truth = plan.truth
    m = perceive_array(img, truth["m_per_px"], plan.annotations, name="hall")
    entrance = next(e.node for e in m.entrances.values())
    rooms = {s.name: s.node for s in m.spaces.values() if s.kind == "room"}
    routes = [r for r in truth["routes"] if r["to"] in rooms]
    assert len(routes) == len(truth["routes"]) == 20
    answers = infer_routes(m, [(entrance, rooms[r["to"]]) for r in routes], load_rules())
    tdoors = {d["id"]: d for d in truth["doors"]}
    off_route = 0
    sides = set()
    for r, ans in zip(routes, answers):
        td = ans.target_door
        js = ans.to_json()
        # a straight walk along the hall: no turn, however the centre line weaves
        assert ans.turns == 0 == len(turn_steps(ans)) == js["turns"], r["to"]
        assert (td.side, td.ordinal) == (r["side"], r["ordinal_from_turn"]), r["to"]
        assert (js["target_door"]["side"], js["target_door"]["ordinal"]) == (td.side, td.ordinal)
        assert ans.steps[-1].text.endswith(f"{ordinal(td.ordinal)} door on your {td.side}")
        why = explain_door(ans)
        assert f"is the {td.ordinal}" in why and f"door on your {td.side}" in why
        # the picture's labels: the doors on the target's wall up to it are that side's
        # 1st, 2nd, ... in walking order, as the truth orders them along the hall
        labels = dict(render.route_doors(m, ans))
        want = sorted((d for d in tdoors.values() if d["side"] == r["side"]
                       and d["offset_m"] <= tdoors[r["target_door"]]["offset_m"]),
                      key=lambda d: d["offset_m"])
        by_name = {m.doors[k].name: v for k, v in labels.items()}
        assert [by_name.get(d["id"]) for d in want] == \
            [f"{r['side'][0].upper()}{k}" for k in range(1, len(want) + 1)], r["to"]
        # the walked path's labels are those of the doors' own walls, whatever strand
        # their nodes hang on
        for name, lab in by_name.items():
            assert lab[0] == tdoors[name]["side"][0].upper(), (r["to"], name)
            # ... and none on the target's wall beyond it is passed
            if tdoors[name]["side"] == r["side"]:
                assert tdoors[name]["offset_m"] <= tdoors[r["target_door"]]["offset_m"], \
                    (r["to"], name)
        off_route += m.doors[td.door].node not in ans.nodes or any(
            m.doors[k].node not in ans.nodes for k in labels)
        sides.add(td.side)
    assert sides == {"left", "right"}
    # the trace says why a weave of the centre line gave no turn
    if pillars:
        notes = [f.note for a in answers for f in a.firings if f.rule == "route_turns"]
        assert any("the walked path turns" in n for n in notes)
    # the case the walked path is for: doors counted whose nodes are on other strands
    if pillars:
        assert off_route >= 5
