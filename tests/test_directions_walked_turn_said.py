"""The turn told is the turn the walker makes (issue 11, audit 4 pattern B): where the
walked path's heading change over a group of centre-line bends, or out of the origin's
door, disagrees with the centre line's in side or by a band, the walked one is said
(kbs.directions.walked_said; docs/angles.md "The walked turn is said").

Audit 4: willow AU -> Y, a centre-line loop over a junction summed to "turn hard left
(-179.9)", a needless reversal, where the walker turns about -100; willow K -> S, a loop
north through a junction beside a door summed to "turn hard left (-154)" for about -55;
office_a S -> F, "leave S, turn normal left" where the walker walks straight on north: the
centre line from the opening ran off 4.8 m west to a junction in the hall beside it.

Generated plan (perception.synth, a layout of its builder, seed 3, perceived from its
image; metres, x east, y south): a main corridor runs north from y = 18 to 0; a side
corridor leaves it west at y = 12 (the junction) to the entrance 9 m west; room 101 lies
south of the main corridor's end, its door in the end wall; rooms 102-105 beside the main
corridor north of the junction (102, 103 east, 104, 105 west). The truth (the generator's
geometry): from the entrance the walker turns left (north) at the junction, a right angle;
out of 101's door they walk straight north past the junction to the other rooms.

The perceived centre line is then given the loop perception draws at a junction on the
real plans (two cases, each a loop in the corridors' free space, which the walked path,
pulled taut, walks straight past): at the junction, on into the arm opposite the way on
and back (``LOOP_M``), or from 101's door up to the junction, on west along the side
corridor to a node ``DETOUR_M`` away and back."""

from __future__ import annotations

import math
from dataclasses import replace
from functools import lru_cache

import pytest

import perception.synth as synth
from cognitive_map import Edge, Node
from helpers_suite import band_word
from helpers_truth_graph import entrance_node
from kbs.engine import infer_routes
from kbs.rulebase import load_rules
from perception.pipeline import perceive_array
from perception.synth.building import Door, Room
from perception.synth.layouts import _Builder, _finish, _number

RULES = load_rules()
# metres: the loop at the junction on into the main corridor's south arm (willow AU -> Y's
# loop ran about 3 m past the junctions), farther than settle_m (2 m): its own group
LOOP_M = 3.0
# metres: the detour from 101's door along the side corridor (office_a S -> F's, 4.8 m),
# the centre line leaving the door 39 degrees off the corridor's line
DETOUR_M = 5.0


def end_room(o, rng):
    """The plan of the module docstring (metres, y down)."""
    k = _Builder(o, rng)
    t, D = o.wall_m, o.room_depth_m
    main = k.corridor("main corridor", [(0, 18), (0, 0)])
    side = k.corridor("side corridor", [(0, 12), (-9, 12)])
    k.entrance(side, 1)
    y0 = 18 + t
    end = Room(f"R{len(k.b.rooms) + 1}", "", [(-2, y0), (2, y0), (2, y0 + D), (-2, y0 + D)],
               (0, y0 + D / 2))
    k.b.rooms.append(end)
    k.b.doors.append(Door(f"D{len(k.b.doors) + 1}", main.id, end.id, (0, 18 + t / 2),
                          o.door_width_m, (1, 0), (0, 1), 1))
    rooms = [end]
    rooms += k.rooms(main, 0, "right", 8.5, 17.5, 2)
    rooms += k.rooms(main, 0, "left", 8.5, 17.5, 2)
    _number(rooms, 101)
    return _finish(k.b)


@lru_cache(maxsize=1)
def _plan():
    synth._ALL_LAYOUTS.setdefault("end_room", end_room)
    plan = synth.generate(layout="end_room", seed=3)
    tr = plan.truth
    return tr, perceive_array(plan.image, tr["m_per_px"], plan.annotations, name="end_room")


def _rooms(m) -> dict[str, str]:
    return {s.name: s.node for s in m.spaces.values() if s.kind == "room"}


def _looped(m, u: str, v: str, to_px, via_u: bool):
    """``m`` with its edge ``u``-``v`` replaced by ``u``-X-``v``, X a new node at pixel
    ``to_px``: the polylines run u -> X and X -> u's place -> v (``via_u``), or u -> v's
    place -> X and X -> v; straight, in the free space."""
    e = next(x for x in m.edges.values() if {x.u, x.v} == {u, v})
    a, b = m.nodes[u].px, m.nodes[v].px
    assert m.labels[int(round(to_px[1])), int(round(to_px[0]))] > 0
    at = m.nodes[u] if via_u else m.nodes[v]
    X = Node(id="NX", kind="turning", px=to_px, m=m.scale.to_m(to_px),
             clearance_m=at.clearance_m, space=at.space)

    def edge(eid, p, q, pts):
        L = sum(math.dist(s, t) for s, t in zip(pts[:-1], pts[1:])) * m.scale.m_per_px
        return Edge(id=eid, u=p, v=q, length_m=L, min_clearance_m=e.min_clearance_m,
                    polyline_px=tuple(pts), kind=e.kind, corridor=e.corridor, tags=e.tags)

    first, second = ((a, to_px), (to_px, a, b)) if via_u else ((a, b, to_px), (to_px, b))
    edges = {k: x for k, x in m.edges.items() if k != e.id}
    edges["EX1"], edges["EX2"] = edge("EX1", u, "NX", first), edge("EX2", "NX", v, second)
    return replace(m, nodes={**m.nodes, "NX": X}, edges=edges)


def _what(ans) -> str:
    return " | ".join(f"{s.text} [{s.angle_deg}]" for s in ans.steps)


@pytest.mark.parametrize("target", ["102", "103", "104", "105"])
def test_a_centre_line_loop_at_the_junction_is_told_as_the_walkers_right_angle(target):
    tr, m = _plan()
    rooms = _rooms(m)
    (plain,) = infer_routes(m, [(entrance_node(m), rooms[target])], RULES)
    # the plain perceived plan: one left turn at the junction, a right angle (as the truth)
    turns = [s for s in plain.steps if s.kind == "turn"]
    assert [s.direction for s in turns] == [band_word(RULES, -90.0)], _what(plain)
    # the loop: from the junction 3 m on south (the way the walker came from the west, the
    # corridor's arm opposite the way on north) and back
    k = plain.nodes.index(turns[0].node)
    j = m.nodes[plain.nodes[k]].px
    dm = _looped(m, plain.nodes[k], plain.nodes[k + 1],
                 (j[0], j[1] + LOOP_M / m.scale.m_per_px), via_u=True)
    (ans,) = infer_routes(dm, [(entrance_node(dm), rooms[target])], RULES)
    assert "NX" in ans.nodes, _what(ans)                 # the route takes the loop
    got = [s for s in ans.steps if s.kind == "turn"]
    # the walker turns left by a right angle: "normal left", no reversal (the centre line's
    # bends summed to -180, "hard left")
    assert [s.direction for s in got] == [band_word(RULES, -90.0)], _what(ans)
    assert all(abs(s.angle_deg) < 170.0 for s in ans.steps), _what(ans)
    assert ans.turns == 1 and ans.steps[-1].text == plain.steps[-1].text, _what(ans)


@pytest.mark.parametrize("target", ["102", "103", "104", "105"])
def test_a_leave_turn_the_walker_does_not_make_is_not_told(target):
    tr, m = _plan()
    rooms = _rooms(m)
    (plain,) = infer_routes(m, [(rooms["101"], rooms[target])], RULES)
    # the truth: out of 101's door (the end wall) the corridor runs straight on north
    door = next(d for d in tr["doors"] if d["id"] == tr["rooms"][0]["doors"][0])
    out = (door["projection_px"][0] - door["centre_px"][0],
           door["projection_px"][1] - door["centre_px"][1])
    assert abs(out[0]) < 0.1 * abs(out[1]) and out[1] < 0        # facing north
    assert plain.steps[0].text.startswith("Start at 101 and go"), _what(plain)
    # the detour: from the door's node up to the junction, 5 m west and back
    k = next(i for i, n in enumerate(plain.nodes) if m.nodes[n].kind == "door")
    assert m.nodes[plain.nodes[k + 1]].kind == "junction"
    j = m.nodes[plain.nodes[k + 1]].px
    dm = _looped(m, plain.nodes[k], plain.nodes[k + 1],
                 (j[0] - DETOUR_M / m.scale.m_per_px, j[1]), via_u=False)
    (ans,) = infer_routes(dm, [(rooms["101"], rooms[target])], RULES)
    assert "NX" in ans.nodes, _what(ans)
    # out of the door the walker walks straight on: no leave turn ("turn normal left",
    # -40, the centre line's way to the detour)
    assert ans.steps[0].text.startswith("Start at 101 and go"), _what(ans)
    assert [s.direction for s in ans.steps] == [s.direction for s in plain.steps], \
        (_what(plain), _what(ans))
