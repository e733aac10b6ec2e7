"""The last turn before the arrival is the turn the walker makes onto the target door, not
the centre line's bends there (issue 11; docs/angles.md "The last turn onto the door").
Within a decision distance of the target door no walked chord after the turn fits before
the arrival, so the walked check of kbs.directions.plan_instructions leaves the centre
line's summed bends: where perception draws them hooking round a junction or across a hall
just before the door, their sum is no turn of the walker's. Audit 4: willow AU -> Y, two
bends looping over junctions 2 m before the door summed to "turn hard left (-180)", a
needless reversal, where the walker turns about -100 to face the door ahead; stage889
K -> N, "turn light left (-20)" 1.7 m before a door on the right, where the walker turns
about -70.

Generated plan (perception.synth, a layout of its builder, seed 3, perceived from its
image; metres, x east, y south): a corridor from the entrance east ``A`` m to a corner,
then south ``B`` m; rooms north of the first leg; the target (101) west of the south leg,
its door ``DOOR_M`` past the corner's centre; rooms beyond it. The truth (the generator's
geometry): one right turn, a right angle, and 101 the 1st door on the right.

The perceived centre line is then given a hook at the corner (as perception drew it on the
real plans): from the corner to a node ``X`` in the south leg's free space and back onto the
target door's node, so that the corner's bends sum to the last segment's way, ``hard``
(141 degrees, west-south-west into the door's node; 153 for ``hard, short``) or ``light``
(26, east-south-east).
The walked path, pulled taut, walks straight past the hook; the walker turns right by a
right angle, "normal right"."""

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
from perception.synth.layouts import _Builder, _finish, _number

RULES = load_rules()
A, B = 12.0, 7.0      # metres: the first leg and the leg south of the corner
DOOR_M = 2.2          # metres: the target door past the corner's centre (willow: 2 m)
# the hook's node X relative to the target door's node (metres, x east, y south): the
# corner's bends then sum to the way from X to the door's node
HOOKS = {"hard": (0.5, -0.4), "hard, short": (0.6, -0.3), "light": (-0.8, -0.4)}


def hook_corner(o, rng):
    """The plan of the module docstring (metres, y down)."""
    k = _Builder(o, rng)
    w, t = o.corridor_width_m, o.wall_m
    c = k.corridor("corridor", [(0, 0), (A, 0), (A, B)])
    k.entrance(c, 0)
    # 101 first: its door centred DOOR_M past the corner (room 0.8 m past the corner's
    # inner wall, so its centre lies DOOR_M on)
    s0 = w / 2 + t
    rooms = k.rooms(c, 1, "right", s0, 2.0 * DOOR_M - s0, 1)
    rooms += k.rooms(c, 1, "right", 2.0 * DOOR_M - s0 + t, B, 1)
    rooms += k.rooms(c, 0, "left", 1.0, A - w / 2 - t, 3)
    _number(rooms, 101)
    return _finish(k.b)


@lru_cache(maxsize=1)
def _plan():
    synth._ALL_LAYOUTS.setdefault("hook_corner", hook_corner)
    plan = synth.generate(layout="hook_corner", seed=3)
    tr = plan.truth
    return tr, perceive_array(plan.image, tr["m_per_px"], plan.annotations,
                              name="hook_corner")


def _rooms(m) -> dict[str, str]:
    return {s.name: s.node for s in m.spaces.values() if s.kind == "room"}


def _hooked(m, u: str, v: str, to_px):
    """``m`` with its edge ``u``-``v`` replaced by straight edges ``u``-X-``v``, X a new
    node at pixel ``to_px`` (in the free space)."""
    e = next(x for x in m.edges.values() if {x.u, x.v} == {u, v})
    assert m.labels[int(round(to_px[1])), int(round(to_px[0]))] > 0
    X = Node(id="NX", kind="turning", px=to_px, m=m.scale.to_m(to_px),
             clearance_m=m.nodes[u].clearance_m, space=m.nodes[u].space)

    def edge(eid, p, q):
        pts = (m.nodes[p].px if p != "NX" else to_px, m.nodes[q].px if q != "NX" else to_px)
        return Edge(id=eid, u=p, v=q, length_m=math.dist(*pts) * m.scale.m_per_px,
                    min_clearance_m=e.min_clearance_m, polyline_px=pts, kind=e.kind,
                    corridor=e.corridor, tags=e.tags)

    edges = {k: x for k, x in m.edges.items() if k != e.id}
    edges["EX1"], edges["EX2"] = edge("EX1", u, "NX"), edge("EX2", "NX", v)
    return replace(m, nodes={**m.nodes, "NX": X}, edges=edges)


def _what(ans) -> str:
    return " | ".join(f"{s.text} [{s.angle_deg}]" for s in ans.steps)


@pytest.mark.parametrize("hook", sorted(HOOKS))
def test_a_hook_of_the_centre_line_before_the_door_is_told_as_the_walkers_turn(hook):
    tr, m = _plan()
    rooms = _rooms(m)
    r = next(x for x in tr["routes"] if x["to"] == "101" and x["from"] == "entrance")
    assert [round(a) for a in r["turn_angles_deg"]] == [90]
    assert (r["side"], r["ordinal_from_turn"]) == ("right", 1)
    (plain,) = infer_routes(m, [(entrance_node(m), rooms["101"])], RULES)
    turns = [s for s in plain.steps if s.kind == "turn"]
    # the plain perceived plan: one right turn, a right angle (as the truth)
    assert [s.direction for s in turns] == [band_word(RULES, 90.0)], _what(plain)
    # the hook: from the corner's last node before the door's to X and on to the door's
    k = plain.nodes.index(turns[0].node)
    d = next(i for i in range(k + 1, len(plain.nodes)) if m.nodes[plain.nodes[i]].kind == "door")
    q = m.nodes[plain.nodes[d]].px
    dx, dy = HOOKS[hook]
    to = (q[0] + dx / m.scale.m_per_px, q[1] + dy / m.scale.m_per_px)
    hm = _hooked(m, plain.nodes[d - 1], plain.nodes[d], to)
    (ans,) = infer_routes(hm, [(entrance_node(hm), rooms["101"])], RULES)
    assert "NX" in ans.nodes, _what(ans)                 # the route takes the hook
    got = [s for s in ans.steps if s.kind == "turn"]
    # the walker turns right by a right angle: "normal right" (the centre line's bends
    # summed to the hook's last segment: "hard right" 141, "light right" 26)
    assert [s.direction for s in got] == [band_word(RULES, 90.0)], _what(ans)
    assert all(abs(s.angle_deg) < 170.0 for s in ans.steps), _what(ans)
    assert ans.turns == 1, _what(ans)
    td = ans.target_door
    assert (td.side, td.ordinal) == ("right", 1), _what(ans)
