"""Routes into the generated ``suite`` halls that perception drew wrongly (issue 11, the
``suite`` case; docs/angles.md, "A hall's line as perception draws it").

The ``suite`` layout (``perception.synth``, docs/synth.md): a corridor with front doors into
small halls (1.2-1.8 m wide) with rooms off them. Each case is a generated plan (seeds the
benchmark does not use), perceived as the benchmark does, answered by the rule engine and
checked against the generator's truth (its route with the fewest turns within 1.3x the
shortest, ``bench.directions_truth.optimal``): the turn steps and their band words, the
target door's side and ordinal. Three causes, all in perception:

* seed 1, hall C (1.8 x 5.2 m, beside the corridor, its front door 1 m from its west end):
  the hall's centre line turns from the door into the hall's length, 2.5 m to its dead end
  after the tip's trim. That stretch, shorter than 3 half widths, was dropped as the
  medial axis' tip drawn toward an opening near the end wall
  (``perception.topology.turnings._drop_end_bends``), so the hall was a 2 m stub across it:
  no turn inside the hall, C2's door in the end wall told "on your left".
* seed 37, hall B (1.6 m, beside the corridor): the corridor's junction at the front door
  was moved 0.75 m toward the door's jamb by a line fitted across the hall's corner 1 m
  inside the door (``perception.topology.branches.refine_junctions``); the line from it
  to the door cut the jamb, the straightening fell back to the raw pixels and the door
  turn and the hall's corner were one 67 degree bend 1 m into the hall.
* seed 22, hall B (1.4 m, across the corridor): B3's door in the hall's end wall, a wall
  that goes on beyond it, was closed through a box 0.45 m deep (down to the end of the
  side door's jamb below the wall line), wider than its refill reaches, so the door's
  hall side read no space: the door joined B3 to itself and B3 had no route.
"""

from __future__ import annotations

import numpy as np
import pytest

from bench.directions_truth import answer_all, optimal
from kbs.rulebase import load_rules
from helpers_suite import band_word, suite_plan

RULES = load_rules()


def _answer(seed: int, room: str):
    m, tr = suite_plan(seed)
    route = next(r for r in tr["routes"] if r["to"] == room)
    rooms = {s.name: s.node for s in m.spaces.values() if s.kind == "room"}
    assert room in rooms, f"room {room} not perceived"
    ent = next(e.node for e in m.entrances.values())
    (ans,) = answer_all(m, [(ent, rooms[room])], RULES)
    want = optimal(route)
    what = f"s{seed} {room}: truth {want['turn_angles_deg']} {want['side']} " \
           f"{want['ordinal_from_turn']}; " + \
           (" | ".join(s.text for s in ans.steps) if ans is not None else "no route")
    return ans, want, what


# seed 37's fix (perception/topology/branches.py: a bent branch fits no junction line) was
# taken back: on office_a it left the junction at room T's door off the corridor's line and
# "Leave T, turn normal right" read "turn hard left" (-177); docs/perception.md "Junctions"
S37 = pytest.mark.xfail(strict=True, reason="seed 37 hall B: the junction is pulled 0.75 m "
                        "toward the door's jamb by a line fitted across the hall's corner; "
                        "the fix (STRAIGHT_FIT) broke office_a T's leave turn and was taken back")
CASES = [(1, "C1"), (1, "C2"), pytest.param(37, "B1", marks=S37), (22, "B3")]
IDS = ["s1 C1", "s1 C2", "s37 B1", "s22 B3"]


@pytest.mark.parametrize("seed,room", CASES, ids=IDS)
def test_the_route_into_the_suite_turns_as_the_truth_does(seed, room):
    ans, want, what = _answer(seed, room)
    assert ans is not None, what
    turns = [s for s in ans.steps if s.kind == "turn"]
    # the door's turn and (in a hall beside the corridor) the turn inside the hall, each
    # its band's word, counted in the summary
    assert len(turns) == want["turns"] == ans.turns, what
    assert [s.direction for s in turns] == [band_word(RULES, a) for a in want["turn_angles_deg"]], what


@pytest.mark.parametrize("seed,room", CASES, ids=IDS)
def test_the_target_door_is_told_as_the_truth_has_it(seed, room):
    ans, want, what = _answer(seed, room)
    assert ans is not None, what
    td = ans.target_door
    assert td is not None and (td.side, td.ordinal) == (want["side"],
                                                         want["ordinal_from_turn"]), what


def _hall(tr, name: str) -> dict:
    return next(c for c in tr["corridors"] if c["name"] == name)


def test_a_hall_turned_into_keeps_its_length_as_a_leg():
    """Seed 1's hall C: the centre line runs along the hall to within a half width of its
    east end wall (where C2's door is), not across it to the south wall."""
    m, tr = suite_plan(1)
    c = _hall(tr, "suite C hall")
    (x0, y0), (x1, _) = c["centerline_px"][0], c["centerline_px"][-1]
    half = c["width_m"] / 2 / tr["m_per_px"]
    lab = int(m.labels[int(round(y0)), int(round((x0 + x1) / 2))])
    pts = np.array([p for e in m.edges.values() if e.kind == "corridor"
                    for p in e.polyline_px
                    if int(m.labels[int(round(p[1])), int(round(p[0]))]) == lab])
    assert len(pts), "the hall has no centre line"
    far = max(x0, x1)
    assert float(pts[:, 0].max()) >= far - half, pts.round(1).tolist()
    # ... along the hall's middle, not down to its south wall
    assert float(np.abs(pts[:, 1] - y0).max()) <= half, pts.round(1).tolist()


@S37
def test_a_junction_stays_on_the_corridor_line_by_a_door_into_a_turning_hall():
    """Seed 37: the main corridor's junction at hall B's front door stays where the
    corridor's centre line meets the door's axis, within 0.25 m (an eighth of the 2 m
    corridor's width; it was 0.6 m off, 0.5 m along toward the door's jamb)."""
    m, tr = suite_plan(37)
    main = tr["corridors"][0]
    y = main["centerline_px"][0][1]
    door = next(d for d in tr["doors"] if d.get("into") == _hall(tr, "suite B hall")["id"])
    x = door["centre_px"][0]
    q = 0.25 / tr["m_per_px"]
    near = [n for n in m.nodes.values() if n.kind == "junction"
            and np.hypot(n.px[0] - x, n.px[1] - y) * tr["m_per_px"] <= 1.0]
    assert near and all(abs(n.px[0] - x) <= q and abs(n.px[1] - y) <= q for n in near), \
        [n.px for n in near]


def test_a_door_in_a_hall_end_wall_joins_the_hall_and_the_room():
    """Seed 22: B3's door (in hall B's end wall, a wall going on beyond it) joins two
    spaces, hall B's and B3's."""
    m, tr = suite_plan(22)
    route = next(r for r in tr["routes"] if r["to"] == "B3")
    (cx, cy) = next(d for d in tr["doors"] if d["id"] == route["target_door"])["centre_px"]
    d = min(m.doors.values(), key=lambda x: np.hypot(x.centre_px[0] - cx, x.centre_px[1] - cy))
    assert np.hypot(d.centre_px[0] - cx, d.centre_px[1] - cy) * tr["m_per_px"] < 0.3
    assert len(set(d.spaces)) == 2, d.spaces
    names = {m.spaces[s].name for s in d.spaces}
    assert "B3" in names, names
