"""Questions always resolve (issue 12, part 5): every "did you mean" suggestion, asked as
written, is exactly the place it stands for; the count said is the count listed; a name
several entrances share starts at the one nearest to the target and the answer says so;
"room 12 on L2", "#L2-12", "L2 12" and "the kitchen" are understood.

A hand-made corridor plan (tests/kb_plans.py) with clashing names: two rooms called
"Procedure", a door called "Procedure" too, and three entrances.
"""

from __future__ import annotations

import re
from dataclasses import replace

import pytest

from kbs.cli import main
from kbs.errors import UserError
from kbs.questions import (AmbiguousPlace, default_origin, origin_note, parse_question,
                           resolve_name, resolve_question)
from kbs.store import Store
from kb_plans import all_answers, all_distances, corridor_plan
from cognitive_map import Entrance

ROOMS = ["#L2-12", "#L2-02", "Procedure", "Kitchen", "Procedure", "Staff kitchen", "Lobby",
         "#L2-14"]


def clashing_plan():
    m = corridor_plan(ROOMS, name="L2")
    doors = dict(m.doors)
    doors["D4"] = replace(doors["D4"], name="Procedure")
    ents = {"EN1": Entrance("EN1", "West door", (0.0, 50.0), "NE"),
            "EN2": Entrance("EN2", "East door", m.nodes["NX"].px, "NX"),
            "EN3": Entrance("EN3", "Lift", m.nodes["ND4"].px, "ND4")}
    return replace(m, doors=doors, entrances=ents)


@pytest.fixture(scope="module")
def kb(tmp_path_factory):
    db = str(tmp_path_factory.mktemp("qr") / "kb.db")
    m = clashing_plan()
    st = Store(db)
    st.save_plan(m, all_answers(m), all_distances(m), "h1", level="L2")
    return st, st.plan("L2"), m, db


def _suggestions(message: str) -> list[str]:
    tail = message.split("did you mean", 1)[1]
    return re.findall(r'"([^"]+)"', tail)


ASKED = ["procedure", "Procedure", "kitchen", "kitchn", "entrance", "door", "l2", "L2-1",
         "proc", "lobbby", "1", "4", "staff", "12", "#L2-13", "east", "D4", "Lift"]


@pytest.mark.parametrize("asked", ASKED)
def test_every_suggestion_resolves_to_the_place_it_stands_for(kb, asked):
    st, info, _, _ = kb
    try:
        resolve_name(st, info, asked)
        return  # unique: nothing suggested
    except UserError as e:
        msg = str(e)
        if "did you mean" not in msg:
            return
        said = _suggestions(msg)
    assert said, msg
    got = []
    for s in said:
        p = resolve_name(st, info, s)  # must not raise: asked as written, it resolves
        got.append((p.kind, p.key))
        assert s.startswith(p.name), (s, p)
    assert len(set(got)) == len(got), f"two suggestions mean one place: {said}"
    m = re.search(r"(?:may mean|is part of the names of) (\d+) places", msg)
    if m:
        assert int(m.group(1)) == len(said), msg


def test_ambiguous_name_lists_each_place_once_and_counts_them(kb):
    st, info, _, _ = kb
    with pytest.raises(AmbiguousPlace) as e:
        resolve_name(st, info, "procedure")
    said = _suggestions(str(e.value))
    # two rooms and a door called Procedure: three places, three suggestions
    assert "3 places" in str(e.value) and len(said) == 3
    kinds = sorted(resolve_name(st, info, s).kind for s in said)
    assert kinds == ["door", "room", "room"]


def test_entrance_means_the_nearest_entrance_to_the_target(kb):
    st, info, m, _ = kb
    # R8 (#L2-14) is at the east end: East door is nearest; R1 (#L2-12) at the west end
    origin, target = resolve_question(st, info, parse_question("route to #L2-14 from the entrance"))
    assert target.key == "R8" and origin.name == "East door" and origin.match == "nearest"
    assert "nearest of 3 entrances" in origin_note(st, info, origin, target)
    origin, target = resolve_question(st, info,
                                      parse_question("how do I reach L2-12 from entrance"))
    assert origin.name == "West door"
    # no origin at all: the same choice, and it is said
    o = default_origin(st, info, resolve_name(st, info, "#L2-14"))
    assert o.name == "East door" and origin_note(st, info, o, target)
    # a named entrance is the one named, and no note is added
    origin, target = resolve_question(st, info, parse_question("route to #L2-14 from west door"))
    assert origin.name == "West door" and origin_note(st, info, origin, target) is None


def test_entrance_as_target_is_the_nearest_to_the_origin(kb):
    st, info, _, _ = kb
    origin, target = resolve_question(st, info, parse_question(
        "how do I get to the entrance from #L2-14"))
    assert origin.key == "R8" and target.name == "East door"


@pytest.mark.parametrize("asked", ["room 12 on L2", "#L2-12", "L2 12", "L2-12", "room 12",
                                   "12 on level 2", "room 12 on level L2"])
def test_level_qualified_and_printed_forms_find_the_room(kb, asked):
    st, info, _, _ = kb
    p = resolve_name(st, info, asked)
    assert (p.kind, p.name) == ("room", "#L2-12")


def test_another_level_is_said_not_guessed(kb):
    st, info, _, _ = kb
    with pytest.raises(UserError, match="level L2, not L3"):
        resolve_name(st, info, "room 12 on L3")


def test_the_kitchen_is_the_kitchen_not_the_staff_kitchen(kb):
    st, info, _, _ = kb
    assert resolve_name(st, info, "the kitchen").name == "Kitchen"


def test_cli_says_which_entrance_it_starts_from(kb, capsys):
    _, _, _, db = kb
    assert main(["ask", "how do I reach room 14 on L2", "--db", db]) == 0
    out = capsys.readouterr().out
    assert out.startswith("From East door (the nearest of 3 entrances to #L2-14) to #L2-14")
    assert main(["ask", "how do I reach procedure", "--db", db]) == 2
    err = capsys.readouterr().err
    for s in _suggestions(err):
        assert main(["ask", f"where is {s}", "--db", db]) == 0, s
        capsys.readouterr()


def test_the_rooms_an_unknown_name_lists_can_each_be_asked(kb):
    st, info, _, _ = kb
    with pytest.raises(UserError) as e:
        resolve_name(st, info, "zzz")
    listed = re.findall(r'"([^"]+)"', str(e.value).split("rooms include", 1)[1].split(" (`")[0])
    assert len(listed) >= 5
    got = {(resolve_name(st, info, s).kind, resolve_name(st, info, s).key) for s in listed}
    assert len(got) == len(listed)  # both rooms called Procedure, each by its own handle


def test_room_said_means_a_room_not_a_corridor_of_the_same_letter(tmp_path):
    """'room B' is part of "unnamed room B" and of "corridor B": the asker said room."""
    m = corridor_plan(["unnamed room A", "unnamed room B"], name="p")
    spaces = dict(m.spaces)
    corr = next(k for k, s in spaces.items() if s.kind == "corridor")
    spaces[corr] = replace(spaces[corr], name="corridor B")
    m = replace(m, spaces=spaces)
    st = Store(str(tmp_path / "kb.db"))
    st.save_plan(m, all_answers(m), all_distances(m), "h1")
    info = st.plan("p")
    assert resolve_name(st, info, "room B").name == "unnamed room B"
    with pytest.raises(AmbiguousPlace):   # without "room", both stay candidates
        resolve_name(st, info, "B")
