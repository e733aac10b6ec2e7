"""Questions are understood as people phrase them; names never resolve to a wrong room."""

from __future__ import annotations

import pytest

from kbs.errors import UserError
from kbs.names import normalize
from kbs.questions import (parse_position, parse_question, resolve_name, resolve_place,
                           resolve_question)
from kbs.store import Store
from kb_plans import all_answers, all_distances, corridor_plan

ROOMS = ["L2-12", "L2-02", "Kitchen", "Staff kitchen", "Lobby", "Room 05", "Küche",
         "Conference room A", "Conference room B", "Salle d'été"]


@pytest.fixture(scope="module")
def kb(tmp_path_factory):
    db = str(tmp_path_factory.mktemp("q") / "kb.db")
    model = corridor_plan(ROOMS, aliases={"Lobby": ("reception", "front desk"),
                                          "Kitchen": ("tea point",)})
    st = Store(db)
    st.save_plan(model, all_answers(model), all_distances(model), "h1")
    return st, st.plan("test"), model


@pytest.mark.parametrize("text,kind,readings", [
    ("how do I reach room X?", "route", [("room X", None)]),
    ("How do I get to the kitchen from the lobby", "route",
     [("the kitchen", "the lobby"), ("the kitchen from the lobby", None)]),
    ("where is L2-12", "where", [("L2-12", None)]),
    ("Where's room 3?", "where", [("room 3", None)]),
    ("route to room 12 from the entrance", "route",
     [("room 12", "the entrance"), ("room 12 from the entrance", None)]),
    ("from the lobby, how do I get to room 5?", "route", [("room 5", "the lobby")]),
    ("directions from Lobby to Room 5", "route", [("Room 5", "Lobby"), ("Lobby to Room 5", None)]),
    ("how can I get from the lobby to the kitchen", "route",
     [("the kitchen", "the lobby"), ("the lobby to the kitchen", None)]),
    ("take me to #L2-12 please", "route", [("#L2-12", None)]),
    ("what's the shortest way to the Küche?", "route", [("the Küche", None)]),
    ("please tell me how to get to room 4", "route", [("room 4", None)]),
    ("Room 5", "route", [("Room 5", None)]),
    ("navigate to 12!", "route", [("12", None)]),
])
def test_questions_parse(text, kind, readings):
    q = parse_question(text)
    assert q.kind == kind
    assert list(q.readings) == readings


@pytest.mark.parametrize("text", ["", "   ", "?!", "how do I get to?"])
def test_empty_questions_are_user_errors(text):
    with pytest.raises(UserError):
        parse_question(text)


@pytest.mark.parametrize("a,b", [("#L2-12", "l2 12"), ("L2–12.", "L2 12"), ("Room 05", "5"),
                                 ("room 5", "5"), ("KÜCHE", "küche"), ("the Lobby", "lobby"),
                                 ("room12", "Room 12"), ("Café", "cafe")])
def test_normal_form_forgives_case_punctuation_and_prefixes(a, b):
    assert normalize(a) == normalize(b)


@pytest.mark.parametrize("asked,room", [
    ("L2-12", "L2-12"), ("#L2-12", "L2-12"), ("l2 12", "L2-12"), ("12", "L2-12"),
    ("room 12", "L2-12"), ("room 2", "L2-02"), ("Room 5", "Room 05"), ("room 05", "Room 05"),
    ("5", "Room 05"), ("KITCHEN", "Kitchen"), ("the kitchen", "Kitchen"),
    ("tea point", "Kitchen"), ("front desk", "Lobby"), ("Reception!", "Lobby"),
    ("küche", "Küche"), ("kuche", "Küche"), ("salle d'ete", "Salle d'été"),
    ("SALLE D’ÉTÉ", "Salle d'été"),
    ("conference room a", "Conference room A"), ("staff kitchen", "Staff kitchen"),
])
def test_names_match_forgivingly(kb, asked, room):
    st, info, _ = kb
    p = resolve_name(st, info, asked)
    assert (p.kind, p.name) == ("room", room)


@pytest.mark.parametrize("asked,mentions", [
    ("conference", ["Conference room A", "Conference room B"]),  # two rooms contain it
    ("kitchn", ["Kitchen"]),                                      # a typo: suggest, not take
    ("rom 5", ["Room 05"]),
    ("lobbyy", ["Lobby"]),
])
def test_unsure_matches_ask_did_you_mean(kb, asked, mentions):
    st, info, _ = kb
    with pytest.raises(UserError, match="did you mean") as e:
        resolve_name(st, info, asked)
    for m in mentions:
        assert f'"{m}"' in str(e.value)


def test_unknown_place_says_so_and_lists_rooms(kb):
    st, info, _ = kb
    with pytest.raises(UserError, match="no place called 'zzz'.*rooms include"):
        resolve_name(st, info, "zzz")


def test_a_number_does_not_match_inside_another_number(kb):
    st, info, _ = kb
    # "2" is the trailing number of L2-02 only, never the level digit of L2-12
    assert resolve_name(st, info, "2").name == "L2-02"


def test_question_resolution_uses_the_reading_whose_places_exist(kb):
    st, info, _ = kb
    origin, target = resolve_question(st, info, parse_question(
        "how do I get to the kitchen from the lobby"))
    assert (origin.name, target.name) == ("Lobby", "Kitchen")
    origin, target = resolve_question(st, info, parse_question("route to 12 from the entrance"))
    assert (origin.kind, target.name) == ("entrance", "L2-12")
    origin, target = resolve_question(st, info, parse_question("how do I reach room 12?"))
    assert origin is None and target.name == "L2-12"


def test_positions_resolve_to_the_nearest_node_in_the_same_space(kb):
    st, info, model = kb
    # in the corridor, just east of door node ND3
    p = resolve_place(st, info, "px:63,51")
    assert p.node == "ND3" and p.kind == "point"
    # inside room 4 (below the corridor at col 80): its own room node, not a corridor node
    p = resolve_place(st, info, "px:82,88")
    assert p.node == "NR4"
    x, y = model.nodes["NR4"].m
    assert resolve_place(st, info, f"m:{x + 0.3},{y - 0.4}").node == "NR4"
    assert resolve_place(st, info, f"m: {x}, {y}").node == "NR4"


@pytest.mark.parametrize("text,msg", [
    ("px:5,5", "not in free space"),          # a wall
    ("px:-40,50", "outside plan"),
    ("m:1000,2", "outside plan"),
    ("px:12", "px:COL,ROW"),
    ("m:a,b", "px:COL,ROW"),
])
def test_bad_positions_are_user_errors(kb, text, msg):
    st, info, _ = kb
    with pytest.raises(UserError, match=msg):
        resolve_place(st, info, text)


def test_parse_position_leaves_names_alone():
    assert parse_position("px:10,20") == ("px", (10.0, 20.0))
    assert parse_position("M:1.5, -2") == ("m", (1.5, -2.0))
    assert parse_position("Room 5") is None
    assert parse_position("mx: lab") is None


def test_hostile_question_text_cannot_touch_the_kb(kb):
    st, info, _ = kb
    before = st.counts("test")
    for q in ["how do I reach '; DELETE FROM routes; --", 'where is "Lobby" OR 1=1',
              "route to % from _", "how do I reach room 5\x00; DROP TABLE plans"]:
        try:
            resolve_question(st, info, parse_question(q))
        except UserError:
            pass
    assert st.counts("test") == before and st.integrity_check() == "ok"
