"""A noisy scan keeps its corners: under scan noise a door's 1-px swing blurs lighter than
the ink threshold, and a circle fitted through the corner where a corridor meets the outer
wall took the walls for an arc and its leaf. Taken for a door's swing (its hinge inside the
outer wall, its opening along the wall's face), its "threshold" was cut out of the walls
(perception.door_arcs.open_sills): the corridor and the corner room beside its end became
one space, the plan had no corridor, no junction and no turning, and every route past the
corner said no turn (python -m bench directions --seed 105: office noise=0.5 seed 106).

Generated office (perception.synth) at scan noise 0.5, seed 36 (the same fault on main
eaa0566: room 104 beside the corridor's east end); everything against its ground truth."""

from __future__ import annotations

import math
from functools import lru_cache

import pytest

from kbs.engine import infer_routes
from kbs.rulebase import load_rules
from perception.synth import generate

SEED, NOISE = 36, 0.5


@lru_cache(maxsize=None)
def _plan():
    return generate(layout="office", seed=SEED, noise=NOISE)


@lru_cache(maxsize=None)
def _model():
    from perception.pipeline import perceive_array

    p = _plan()
    return perceive_array(p.image, p.truth["m_per_px"], p.annotations, name="office_noisy")


def _optimal(route: dict, tolerance: float = 1.3) -> dict:
    """The generator's route the engine's profile prefers: the fewest turns within
    ``tolerance`` times the shortest (as tests/test_engine_perceived.optimal)."""
    alts = route.get("alternatives") or [route]
    shortest = min(a["length_m"] for a in alts)
    ok = [a for a in alts if a["length_m"] <= tolerance * shortest + 1e-6]
    return min(ok, key=lambda a: (a["turns"], a["length_m"]))


def test_every_swing_found_is_a_door_of_the_truth():
    """A swing the drawing's arcs give lies at one of the truth's doors (within 0.3 m: a
    door's centre is read to a few pixels), never in a wall corner."""
    from perception.pipeline import free_space

    p = _plan()
    s = p.truth["m_per_px"]
    info: dict = {}
    free_space(p.image, s, style=p.annotations.get("style"), info=info)
    doors = [d["centre_px"] for d in p.truth["doors"]]
    for sw in info["interior"].swings:
        near = min(math.dist(sw.centre_px, d) for d in doors) * s
        assert near <= 0.3, f"a swing at {sw.centre_px} is {near:.2f} m from every door"


def test_rooms_stay_apart_from_the_corridors():
    """Every room of the truth is a room of its own, joined to a corridor by its door,
    and the corridors are there."""
    m = _model()
    rooms = [sp for sp in m.spaces.values() if sp.kind == "room"]
    assert sorted(sp.name for sp in rooms) == sorted(r["name"] for r in _plan().truth["rooms"])
    assert any(sp.kind == "corridor" for sp in m.spaces.values())
    kinds = {sp.id: sp.kind for sp in m.spaces.values()}
    joined = {k for d in m.doors.values() if "corridor" in (kinds[d.spaces[0]], kinds[d.spaces[1]])
              for k in d.spaces if kinds[k] == "room"}
    assert joined == {sp.id for sp in rooms}


def test_the_junction_and_the_corner_are_perceived():
    """The truth's junction and its turning each have a node of that kind within 1 m."""
    m = _model()
    t = _plan().truth
    s = t["m_per_px"]
    for kind, places in (("junction", t["junctions"]), ("turning", t["turnings"])):
        assert places
        nodes = [n for n in m.nodes.values() if n.kind == kind]
        for pl in places:
            assert nodes and min(math.dist(n.px, pl["px"]) for n in nodes) * s <= 1.0, \
                f"no {kind} near the truth's {pl['id']} at {pl['px']}"


def test_routes_past_the_corner_turn_and_find_their_door():
    """Every route from the entrance: its turns, the word of each turn (the band its
    truth angle lies in) and the target door's side and ordinal (counted from the last
    turn) are the truth's, the routes through the corner included."""
    m = _model()
    rules = load_rules()
    t = _plan().truth
    entrance = next(e.node for e in m.entrances.values())
    rooms = {sp.name: sp.node for sp in m.spaces.values() if sp.kind == "room"}
    routes = [r for r in t["routes"] if r["from_kind"] == "entrance"]
    assert all(r["to"] in rooms for r in routes)
    # (the plan has routes through the corner: the test would say nothing without them)
    assert sum(1 for r in routes if _optimal(r)["turns"] >= 1) >= 5
    answers = infer_routes(m, [(entrance, rooms[r["to"]]) for r in routes], rules)
    for r, ans in zip(routes, answers):
        want = _optimal(r)
        turns = [st for st in ans.steps if st.kind == "turn"]
        assert len(turns) == want["turns"], (r["to"], [st.text for st in ans.steps])
        for st, a in zip(turns, want["turn_angles_deg"]):
            band = rules.band_for(abs(a))
            assert st.direction == (band.left if a < 0 else band.right), (r["to"], a)
        td = ans.target_door
        assert td is not None, r["to"]
        assert (td.side, td.ordinal) == (want["side"], want["ordinal_from_turn"]), r["to"]


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(pytest.main([__file__, "-q"]))
