"""An answer that goes through a door the Open-RMF YAML declares where the drawing shows wall
says so (docs/cli.md, "cogmap route" and "cogmap why"; docs/json.md, ``notes``): a person
following it holds a drawing with a closed wall there.

The building is tests/test_rmf_drawn_doors.py's generated level (0.05 m/px): a corridor
20 m x 2 m with three rooms north of it, each behind one door in the corridor's north wall;
its drawing draws the west door where the YAML declares it, the middle door not at all
(closed wall: perception tags it ``not drawn``) and the east door 1.2 m off (drawn: no
note). The YAML's floors and walls are the plan (the variant robots are driven on).
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from test_rmf_drawn_doors import DOORS, _building

NOT_DRAWN = "mid_door"                      # the door the generated drawing leaves out
DRAWN = [n for n in DOORS if n != NOT_DRAWN]
ROOM_OF = {"west_door": "west_place", "mid_door": "mid_place", "east_door": "east_place"}


def cogmap(db: Path, *args: str) -> subprocess.CompletedProcess:
    r = subprocess.run([sys.executable, "-m", "kbs", *args, "--db", f"sqlite:///{db}"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return r


@pytest.fixture(scope="module")
def kb(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("said")
    db = folder / "kb.db"
    cogmap(db, "build", str(_building(folder, geometry=True)))
    return db


def route_json(kb: Path, origin: str, target: str) -> dict:
    return json.loads(cogmap(kb, "route", "--from", origin, "--to", target, "--json").stdout)


def note_lines(text: str) -> list[str]:
    return [ln for ln in text.splitlines() if ln.startswith("Note:")]


def door_ids(kb: Path) -> dict[str, tuple[str, str | None]]:
    """``{door name: (door id, its node)}`` as stored."""
    from kbs.store import Store

    st = Store(str(kb), create=False)
    model = st.load_model(st.plans()[0])
    return {d.name: (d.id, d.node) for d in model.doors.values() if d.name}


def test_the_tag_answers_look_for_is_the_one_perception_gives():
    from kbs.explain import NOT_DRAWN_TAG as said
    from perception.rmf import NOT_DRAWN_TAG as tagged

    assert said == tagged


def test_a_route_ending_at_the_door_not_drawn_says_so(kb):
    out = cogmap(kb, "route", "--from", "corridor_place", "--to", ROOM_OF[NOT_DRAWN]).stdout
    notes = note_lines(out)
    assert len(notes) == 1, out
    assert NOT_DRAWN in notes[0] and "declared" in notes[0] and "wall" in notes[0]
    # the note comes after the answer's own lines (the steps, the total, the target door)
    lines = out.splitlines()
    assert lines.index(notes[0]) > max(i for i, ln in enumerate(lines) if ln.startswith("Target door"))


def test_the_json_lists_the_door_with_its_id_and_tag(kb):
    ids = door_ids(kb)
    d = route_json(kb, "corridor_place", ROOM_OF[NOT_DRAWN])
    assert d["target_door"]["door"] == ids[NOT_DRAWN][0]
    assert len(d["notes"]) == 1
    n = d["notes"][0]
    assert (n["kind"], n["door"], n["name"], n["tag"], n["target"]) == (
        "door not drawn", ids[NOT_DRAWN][0], NOT_DRAWN, "not drawn", True)
    assert NOT_DRAWN in n["text"]


@pytest.mark.parametrize("door", DRAWN)
def test_a_route_through_a_drawn_door_has_no_note(kb, door):
    """The west door is drawn where declared, the east one 1.2 m off: both drawn."""
    out = cogmap(kb, "route", "--from", "corridor_place", "--to", ROOM_OF[door]).stdout
    assert note_lines(out) == [], out
    d = route_json(kb, "corridor_place", ROOM_OF[door])
    assert d["notes"] == []
    assert d["target_door"]["door"] == door_ids(kb)[door][0]   # it does end at that door
    why = cogmap(kb, "why", "--from", "corridor_place", "--to", ROOM_OF[door], "--door").stdout
    assert "not drawn" not in why and "declared in the building file" not in why


def test_leaving_a_room_by_the_door_not_drawn_is_said_too(kb):
    """From the middle room to the west room: out through the door the drawing does not
    show (not the target's door), in through the drawn west door."""
    d = route_json(kb, ROOM_OF[NOT_DRAWN], ROOM_OF["west_door"])
    assert [(n["name"], n["target"]) for n in d["notes"]] == [(NOT_DRAWN, False)]
    out = cogmap(kb, "route", "--from", ROOM_OF[NOT_DRAWN], "--to", ROOM_OF["west_door"]).stdout
    assert len(note_lines(out)) == 1 and NOT_DRAWN in note_lines(out)[0]


def test_walking_the_corridor_past_the_door_not_drawn_is_no_note(kb):
    """West room to east room along the corridor: the door's node on the corridor's centre
    line is on the route, but the route does not go through the door."""
    d = route_json(kb, ROOM_OF["west_door"], ROOM_OF["east_door"])
    assert door_ids(kb)[NOT_DRAWN][1] in d["nodes"]          # the walk passes its node
    assert d["notes"] == []


def test_why_door_says_the_target_door_is_declared_but_not_drawn(kb):
    why = cogmap(kb, "why", "--from", "corridor_place", "--to", ROOM_OF[NOT_DRAWN], "--door").stdout
    said = [ln for ln in why.splitlines() if "declared in the building file" in ln]
    assert len(said) == 1, why
    assert NOT_DRAWN in said[0] and "not drawn" in said[0] and "wall" in said[0]
    # and the door's count is still explained after it
    assert "Chain of firings" in why


def test_why_route_names_a_door_not_drawn_it_goes_through(kb):
    why = cogmap(kb, "why", "--from", ROOM_OF[NOT_DRAWN], "--to", ROOM_OF["west_door"]).stdout
    assert any(NOT_DRAWN in ln and "does not show" in ln for ln in why.splitlines()), why


def test_the_route_picture_marks_the_door_not_drawn(kb):
    """The picture's mark comes from the same doors (kbs.render.not_drawn_doors)."""
    from kbs import wayfinding
    from kbs.render import not_drawn_doors
    from kbs.store import Store

    st = Store(str(kb), create=False)
    rules = wayfinding.load_rules(None)
    ids = door_ids(kb)
    model = st.load_model(st.plans()[0])
    for target, want in ((ROOM_OF[NOT_DRAWN], [ids[NOT_DRAWN][0]]), (ROOM_OF["west_door"], [])):
        ends = wayfinding.route_ends(st, None, "corridor_place", target)
        answer, _ = wayfinding.answer_route(st, ends, rules=rules)
        assert not_drawn_doors(model, answer) == want


def test_a_route_between_levels_names_each_door_by_its_level():
    """Level by level, in the levels' own ids: door D1 of L2 (left on the way to the lift)
    and door D1 of L1 (the target's) are two doors, both tagged; their notes name the level
    and only L1's is the target's (the answer names it ``L1/D1``)."""
    from types import SimpleNamespace as NS

    from cognitive_map import Door
    from kbs.answer import TargetDoor
    from kbs.explain import NOT_DRAWN_TAG
    from kbs.wayfinding import route_notes

    levels = {  # level -> (node -> space, doors)
        "L2": ({"N1": "S1", "N2": "S1", "N3": "S2", "LIFT": "S2"},
               [Door("D1", (0, 0), (0, 0), 1.0, ("S1", "S2"), node="N2", name="L2_d",
                     tags=frozenset({NOT_DRAWN_TAG}))]),
        "L1": ({"LIFT": "S4", "N5": "S4", "N6": "S4", "N7": "S5"},
               [Door("D1", (0, 0), (0, 0), 1.0, ("S4", "S5"), node="N6", name="L1_d",
                     tags=frozenset({NOT_DRAWN_TAG}))]),
    }
    infos = [NS(level=lv, name=f"b_{lv}") for lv in levels]

    class Store:
        def levels(self, building):
            return infos

        def graph_nodes(self, info):
            return [NS(key=k, space=s) for k, s in levels[info.level][0].items()], []

        def doors_of(self, info, space):
            return [d for d in levels[info.level][1] if space in d.spaces]

    ends = NS(between=True, origin=NS(info=NS(building="b", level="L2")))
    nodes = ["L2/N1", "L2/N2", "L2/N3", "L2/LIFT", "L1/LIFT", "L1/N5", "L1/N6", "L1/N7"]
    answer = NS(nodes=nodes, target_door=TargetDoor("left", 1, "L1/D1", 1))
    notes = route_notes(Store(), ends, answer)
    assert [(n.door, n.name, n.level, n.target) for n in notes] == [
        ("L2/D1", "L2_d", "L2", False), ("L1/D1", "L1_d", "L1", True)]
    assert "(level L1)" in notes[1].text() and "target" in notes[1].text()
