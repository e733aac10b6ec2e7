"""A route between levels from a room whose node joins a junction metres from its door
(issue 11): the walker's turn out of the door and the turn at the junction are both told,
each the way the generator's truth turns, and a sharp corner's word is the walked one
(kbs.building.origin_door_far, level_leave, level_walked_angle; docs/angles.md "A
building's door metres before its node").

The real case, the Open-RMF hotel (L2): suite #L2-10's room node joins corridor junction N6
directly by a 13 m doorway edge through its door, 7.4 m west of N6 (the door is no node).
The leave turn was measured at N6 ("Leave #L2-10, turn normal left and go 23 m"), the turn
out of the door itself never measured; and at Lift2 two right-angle bends of the centre
line 2.8 m apart (the corridor's corner, the lobby's junction off which the lift's spur
leaves) summed to +180, "turn hard right", where the walker turns about +120 to the lift.

Generated building (perception.synth, a layout of its builder, seed 3, perceived from its
image; metres, x east, y south): corridor A runs east from x = 0 to 16 at y = 10 (the
entrance at its east end), corridor B north from A at x = 8 to y = 0, then east along a
lobby to x = 14; room 101 lies south of A's west end, its door 1.2 m from A's west end; the
lift (a link of both levels) stands 0.8 m south of the lobby's centre line, 2.5 m east of
B's corner (the hotel's Lift2: a spur off a junction of the lobby). Two levels of it, F0 and
F1. On F0 the centre line west of B is taken away and room 101's node joined to the
junction of A and B by one doorway edge through its door (the hotel's graph): the walker
steps out of 101's door facing north, turns right, walks 6.3 m east and turns left at the
junction, walks north up B and turns right to the lift at B's corner (truth: the bearing
from the corner to the lift, 108 degrees: "normal right")."""

from __future__ import annotations

import copy
import math
from dataclasses import replace
from functools import lru_cache

from cognitive_map import Edge
from helpers_suite import band_word
from kbs.building import join_levels, qualify
from kbs.engine import infer_routes
from kbs.rulebase import load_rules
from perception.pipeline import perceive_array
import perception.synth as synth
from perception.synth.layouts import _Builder, _finish, _number

RULES = load_rules()
# metres: the lift's place off the lobby's centre line, from B's corner (the hotel's Lift2,
# 2.8 m along the lobby, its cabin door 1-1.2 m off the lobby's line)
LIFT_ALONG_M, LIFT_OFF_M = 2.5, 0.8


def far_door(o, rng):
    """The plan of the module docstring (metres, y down)."""
    k = _Builder(o, rng)
    a = k.corridor("corridor A", [(0, 10), (16, 10)])
    k.corridor("corridor B", [(8, 10), (8, 0), (14, 0)])
    k.entrance(a, 1)
    b = k.b.corridors[-1]
    rooms = k.rooms(a, 0, "right", 0, 3.4, 1)          # 101: its door 1.2 m along A
    rooms += k.rooms(a, 0, "right", 9.2, 16, 2)
    rooms += k.rooms(a, 0, "left", 9.2, 16, 2)
    rooms += k.rooms(b, 0, "left", 1.2, 8.8, 2)
    _number(rooms, 101)
    return _finish(k.b)


def _turn(u, v) -> float:
    """Degrees from heading ``u`` to ``v`` (pixels, y down), positive right."""
    return math.degrees(math.atan2(u[0] * v[1] - u[1] * v[0], u[0] * v[0] + u[1] * v[1]))


def _sub(p, q):
    return (p[0] - q[0], p[1] - q[1])


def _rewire(m, room: str, mpp: float):
    """Room ``room``'s node joined to the nearest junction by one doorway edge through its
    door (the door no node), and the centre line beyond that junction on the door's side
    taken away: the Open-RMF hotel's graph at suite #L2-10."""
    sp = next(s for s in m.spaces.values() if s.name == room)
    door = next(d for d in m.doors.values() if sp.id in d.spaces)
    dn = door.node
    j = min((k for k, n in m.nodes.items() if n.kind == "junction"),
            key=lambda k: math.dist(m.nodes[k].px, m.nodes[dn].px))
    jx = m.nodes[j].px[0]
    # (the stub west of the junction: A's end and the door's node on it)
    gone = {k for k, n in m.nodes.items() if n.kind in ("door", "dead_end")
            and n.px[0] < jx - 0.5 / mpp and abs(n.px[1] - m.nodes[j].px[1]) < 0.5 / mpp}
    assert dn in gone
    edges = {k: e for k, e in m.edges.items() if e.u not in gone and e.v not in gone}
    pts = (m.nodes[j].px, door.centre_px, m.nodes[sp.node].px)
    length = sum(math.dist(p, q) for p, q in zip(pts, pts[1:])) * mpp
    edges["EFAR"] = Edge("EFAR", j, sp.node, length, door.width_m / 2, pts, kind="doorway")
    nodes = {k: n for k, n in m.nodes.items() if k not in gone}
    doors = {**m.doors, door.id: replace(door, node=j, edge=None, offset_m=None, side=None)}
    corridors = {k: replace(c, edges=tuple(x for x in c.edges if x in edges))
                 for k, c in m.corridors.items()}
    turnings = {k: t for k, t in m.turnings.items() if t.node in nodes}
    junctions = {k: x for k, x in m.junctions.items() if x.node in nodes}
    return replace(m, nodes=nodes, edges=edges, doors=doors, corridors=corridors,
                   turnings=turnings, junctions=junctions), door, j


@lru_cache(maxsize=1)
def _building():
    synth._ALL_LAYOUTS.setdefault("far_door", far_door)
    plan = synth.generate(layout="far_door", seed=3)
    tr = plan.truth
    mpp = tr["m_per_px"]
    b = next(c for c in tr["corridors"] if c["name"] == "corridor B")["centerline_px"]
    lift = [b[1][0] + LIFT_ALONG_M / mpp, b[1][1] + LIFT_OFF_M / mpp]
    levels = []
    for lv in ("F0", "F1"):
        ann = copy.deepcopy(plan.annotations)
        ann["links"] = [{"id": "S", "kind": "lift", "name": "Lift S", "px": lift}]
        levels.append(replace(perceive_array(plan.image, mpp, ann, name=f"far_{lv}"), level=lv))
    f0, door, j = _rewire(levels[0], "101", mpp)
    levels[0] = f0
    return tr, levels, join_levels("tower", levels), door, j, b, lift


def _truth(tr, b, lift):
    """The truth's turns from room 101 to the lift: out of its door (facing from the door
    into the corridor) onto A east, at the junction onto B north, at B's corner to the
    lift."""
    d = next(x for x in tr["doors"] if x["id"] == "D1")
    out = _sub(d["projection_px"], d["centre_px"])
    east = _sub(b[0], d["projection_px"])
    north = _sub(b[1], b[0])
    return _turn(out, east), _turn(east, north), _turn(north, _sub(lift, b[1]))


def test_the_turn_out_of_the_door_and_at_the_junction_are_both_told():
    tr, levels, model, door, j, b, lift = _building()
    leave, at_j, corner = _truth(tr, b, lift)
    assert band_word(RULES, leave) == "normal right" and band_word(RULES, at_j) == "normal left"
    room = qualify("F0", next(s.node for s in levels[0].spaces.values() if s.name == "101"))
    target = qualify("F1", next(s.node for s in levels[1].spaces.values() if s.name == "103"))
    ans = infer_routes(model, [(room, target)], RULES)[0]
    kinds = [s.kind for s in ans.steps]
    assert "lift" in kinds, ans.text()
    lower = ans.steps[:kinds.index("lift")]
    # the start step says the turn out of the door ...
    assert lower[0].direction == "start" and band_word(RULES, lower[0].angle_deg) == \
        band_word(RULES, leave), ans.text()
    # ... then the junction's turn, and the corner's, each the truth's word
    turns = [s for s in lower if s.kind == "turn"]
    assert [s.direction for s in turns] == [band_word(RULES, at_j), band_word(RULES, corner)], \
        ans.text()
    assert turns[0].node == qualify("F0", j), ans.text()
    # the walk to the junction: out of the room to the door and 6.3 m on (not a 0 m step)
    assert lower[0].distance_m > 6.0, ans.text()
    assert ans.turns == len([s for s in ans.steps if s.kind == "turn"]), ans.text()


def test_the_sharp_corner_to_the_lift_is_said_as_walked():
    """The corner to the lift (truth 108 degrees, "normal right") is drawn as the corridor's
    right angle and the lobby junction's right angle onto the lift's spur, 2.5 m apart: told
    as their sum, +180 "hard right", it sent the walker back the way they came."""
    tr, levels, model, door, j, b, lift = _building()
    corner = _truth(tr, b, lift)[2]
    assert band_word(RULES, corner) == "normal right"
    # from the entrance on F0 (no origin door): the corner alone is checked
    ent = next(qualify("F0", e.node) for e in levels[0].entrances.values() if not e.link)
    target = qualify("F1", next(s.node for s in levels[1].spaces.values() if s.name == "103"))
    ans = infer_routes(model, [(ent, target)], RULES)[0]
    kinds = [s.kind for s in ans.steps]
    lower = [s for s in ans.steps[:kinds.index("lift")] if s.kind == "turn"]
    assert lower and lower[-1].direction == band_word(RULES, corner), ans.text()
