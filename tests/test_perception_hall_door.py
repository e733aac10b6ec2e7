"""A suite's front door in the side of a hall that perception reads as a corridor (issue 11,
the generated ``suite`` layout's case (b); docs/perception.md, "A door a centre line runs
through").

The hall runs along the main corridor behind its wall, its front door in its side near its
start wall. Both spaces are corridors, and the medial axis runs from the corridor's line
through the opening to the hall's line. Hung on the nearest line of one space, the door node
sat at the hall's turning or at the corridor's junction, beside the branch the route takes:
the route went corridor -> hall with no door passed through, the turn in and the turn along
the hall cancelled ("continue straight past the junction") and the target's door was counted
from the main corridor ("the 5th door on your right", truth the 1st). The door node must sit
in the opening, between the two spaces, and the answer must turn twice, the first time
through that door, and count the target's door in the hall.

Everything is checked against the generator's truth (``perception.synth``), at seeds of this
test's own (the held-out benchmark uses 101 and up).
"""

from __future__ import annotations

import math

import pytest

from kbs.engine import infer_routes
from kbs.rulebase import load_rules
from perception.pipeline import perceive_array
from perception.synth import generate

from helpers_truth_graph import optimal

#: seeds whose plans have halls beside the corridor read as corridors (checked below: the
#: test fails if they have none); seed 6 has two halls across read as corridors, the first
#: with a door 1.4 m past its front door (counted after the door passed through)
SEEDS = (4, 9, 6)


def _along(tr, door) -> bool:
    """Whether the front door ``door`` opens into the side of its hall (the hall runs
    beside the corridor) rather than its end (the hall runs on from the door)."""
    c = next(x for x in tr["corridors"] if x["id"] == door["into"])
    (x0, y0), (x1, y1) = c["centerline_px"][0], c["centerline_px"][-1]
    (a0, b0), (a1, b1) = door["projection_px"], door["centre_px"]
    cos = ((x1 - x0) * (a1 - a0) + (y1 - y0) * (b1 - b0)) / (
        math.hypot(x1 - x0, y1 - y0) * math.hypot(a1 - a0, b1 - b0))
    return abs(cos) < 0.5


def _space_at(m, px):
    """The perceived space at pixel ``px`` ``(col, row)``, or None."""
    lab = int(m.labels[int(round(px[1])), int(round(px[0]))])
    return next((sp for sp in m.spaces.values() if sp.label == lab), None)


def _hall_cases(seed):
    """The perceived plan, its truth and the front doors of suite halls that perception reads
    as a corridor space: (truth door, main corridor space, hall space, beside the corridor)."""
    plan = generate("suite", seed=seed)
    tr = plan.truth
    m = perceive_array(plan.image, tr["m_per_px"], plan.annotations, name="hall-door")
    main = tr["corridors"][0]
    out = []
    for d in tr["doors"]:
        if not d.get("into"):
            continue
        hall = next(x for x in tr["corridors"] if x["id"] == d["into"])
        (x0, y0), (x1, y1) = hall["centerline_px"][0], hall["centerline_px"][-1]
        h = _space_at(m, ((x0 + x1) / 2, (y0 + y1) / 2))
        c = _space_at(m, d["projection_px"])
        if h is not None and h.kind == "corridor":
            out.append((d, c, h, _along(tr, d)))
    assert main["name"] == "main corridor"
    return m, tr, out


@pytest.fixture(scope="module")
def cases():
    got = {seed: _hall_cases(seed) for seed in SEEDS}
    assert sum(along for v in got.values() for *_, along in v[2]) >= 2, \
        "no hall beside the corridor read as a corridor: the seeds no longer test this case"
    return got


def test_the_front_door_is_a_door_node_in_the_opening_between_corridor_and_hall(cases):
    """The perceived door at the truth's front door joins the main corridor's space and the
    hall's, and its node (where the route passes it) is in the opening: within 0.3 m of the
    door's centre (test_perception_truth's tolerance for a door), not on the hall's or the
    corridor's line a metre off."""
    for seed, (m, tr, found) in cases.items():
        s = tr["m_per_px"]
        for d, corr, hall, _ in found:
            near = min(m.doors.values(), key=lambda x: math.dist(x.centre_px, d["centre_px"]))
            assert math.dist(near.centre_px, d["centre_px"]) * s <= 0.3, (seed, d["id"])
            assert set(near.spaces) == {corr.id, hall.id}, (seed, d["id"], near.spaces)
            node = m.nodes[near.node]
            assert math.dist(node.px, d["centre_px"]) * s <= 0.3, \
                (seed, d["id"], node.px, d["centre_px"])


def test_a_route_into_the_hall_turns_through_the_door_and_counts_in_the_hall(cases):
    """Every route to a room of such a hall: the truth's turns (beside the corridor two,
    into the door and along the hall; across one), the first at the front door passed
    through with the truth's sign, and the target's door side and ordinal counted in the
    hall, after the door."""
    rules = load_rules()
    checked = {True: 0, False: 0}
    for seed, (m, tr, found) in cases.items():
        ent = next(e.node for e in m.entrances.values())
        rooms = {sp.name: sp.node for sp in m.spaces.values() if sp.kind == "room"}
        front = {d["id"]: (d, along) for d, _, _, along in found}
        routes = [r for r in tr["routes"]
                  if r.get("doors_through") and r["doors_through"][-1] in front]
        assert all(r["to"] in rooms for r in routes), seed
        answers = infer_routes(m, [(ent, rooms[r["to"]]) for r in routes], rules)
        for r, ans in zip(routes, answers):
            want = optimal(r)
            d, along = front[r["doors_through"][-1]]
            door = min(m.doors.values(), key=lambda x: math.dist(x.centre_px, d["centre_px"]))
            turns = [st for st in ans.steps if st.kind == "turn"]
            label = (seed, r["to"], ans.text())
            assert want["turns"] == (2 if along else 1), label
            assert len(turns) == want["turns"] and ans.turns == want["turns"], label
            assert [math.copysign(1, t.angle_deg) for t in turns] == \
                [math.copysign(1, a) for a in want["turn_angles_deg"]], label
            assert turns[0].door == door.id, label
            td = ans.target_door
            assert td is not None and (td.side, td.ordinal) == \
                (want["side"], want["ordinal_from_turn"]), label
            checked[along] += 1
    assert checked[True] >= 4 and checked[False] >= 4, checked
