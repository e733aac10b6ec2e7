"""Landmarks a person can use (issue 11 item 5; the audit of the real plans, F10).

floor302 (mlstruct) said "turn normal left at the DEPTO": "DEPTO" (a flat) is printed on every
flat, seven rooms are called so, and the name names none of them; and "turn hard left at the
ilk", a misreading OCR was 0.54 sure of. A room's name is a landmark only when no other space
of the plan is called by it (directions.toml [landmarks] ``unique``) and, read by OCR, at
least ``min_ocr_confidence`` sure (docs/rules.md, "Landmarks a person can use").

The plan is built by hand (pixels ``(col, row)``, rows down, 0.05 m/px): an entrance A, a
corridor east 10 m to a corner B (a left turn, north), 10 m north to a junction C (a right turn,
east), on to the target 10 m east. Beside B, 0.5 m before it, the door of a room called
"kitchen"; beside C, on a 1 m stub, the door of a room called "library"; far off (more than
``within_m`` from any turn) a second room whose name decides whether "kitchen" is unique.
"""

from __future__ import annotations

import copy
from dataclasses import replace

import pytest

from cognitive_map import NameSource
from helpers_graph import make_model
from kbs.engine import infer_route
from kbs.rulebase import load_rules

RULES = load_rules()


def _model(other_name: str):
    pts = {"A": (0, 500), "K": (190, 500), "B": (200, 500), "C": (200, 300), "Y": (185, 285),
           "F": (330, 300), "D": (400, 300)}
    m = make_model(pts, [("A", "K"), ("K", "B"), ("B", "C"), ("C", "F"), ("F", "D"),
                         ("C", "Y")],
                   m_per_px=0.05, kinds={"A": "entrance", "B": "turning", "C": "junction"},
                   rooms={"kitchen": ("K", (190, 600)), "library": ("Y", (120, 285)),
                          "other": ("F", (330, 200)), "meeting room": ("D", (500, 300))})
    # the far room's name (its door 6.5 m from C: no landmark of any turn itself)
    m.spaces["S:other"] = replace(m.spaces["S:other"], name=other_name)
    return m


def _steps(m, rules=RULES):
    ans = infer_route(m, "A", "R:meeting room", rules)
    (f,) = [f for f in ans.firings if f.rule == "compose_steps"]
    return [s.text for s in ans.steps], f.note


def test_a_name_two_rooms_share_is_no_landmark_the_unique_one_is():
    """"kitchen" is also the far room's name (written "Kitchen "): the turn beside the
    kitchen's door names nothing, and the trace says why; the library, a name no other
    space has, names the turn beside its door."""
    texts, note = _steps(_model("Kitchen "))
    assert texts[1].startswith("Turn normal left and go"), texts
    assert texts[2].startswith("Turn normal right at the library and go"), texts
    assert "C at the library" in note and "B at the" not in note, note
    assert "the kitchen (2 spaces on the plan are called so" in note, note


def test_the_same_turn_names_the_kitchen_when_no_other_room_is_called_so():
    """The control: the far room called "pantry", the kitchen's name is unique and names
    the turn beside its door (so it was the shared name that kept it out)."""
    texts, note = _steps(_model("pantry"))
    assert texts[1].startswith("Turn normal left at the kitchen and go"), texts
    assert texts[2].startswith("Turn normal right at the library and go"), texts
    assert "not landmarks" not in note, note


def test_unique_off_gives_the_shared_name_back():
    """``unique = false`` in [landmarks]: any room name names its turn, as before."""
    rules = copy.deepcopy(RULES)
    rules.data["directions.toml"].setdefault("landmarks", {})["unique"] = False
    texts, _ = _steps(_model("Kitchen"), rules)
    assert texts[1].startswith("Turn normal left at the kitchen and go"), texts


@pytest.mark.parametrize("confidence,named", [(0.54, False), (0.84, False), (0.85, True),
                                              (0.93, True), (None, True)])
def test_a_name_read_by_ocr_must_be_read_surely(confidence, named):
    """The library's name read off the plan by OCR at ``confidence`` (None: from an
    annotation): under min_ocr_confidence (0.85) it is no landmark and the trace gives the
    confidence; at or above it, or not from OCR, it names the turn."""
    m = _model("pantry")
    src = NameSource("library", "annotation") if confidence is None \
        else NameSource("library", "ocr", confidence)
    m.spaces["S:library"] = replace(m.spaces["S:library"], names=(src,))
    texts, note = _steps(m)
    assert texts[2].startswith("Turn normal right at the library and go") is named, texts
    if not named:
        assert texts[2].startswith("Turn normal right and go"), texts
        assert f"read by OCR at confidence {confidence:.2f}" in note, note


def test_the_names_and_their_confidence_come_back_from_the_knowledge_base(tmp_path):
    """A plan stored and loaded again keeps each space's names with their sources, so an
    answer derived from the knowledge base (cogmap route after a rule change) applies the
    OCR floor too."""
    from kbs.store import Store

    m = _model("pantry")
    m.spaces["S:library"] = replace(m.spaces["S:library"],
                                    names=(NameSource("library", "ocr", 0.54),))
    st = Store(str(tmp_path / "kb.db"))
    st.save_plan(m)
    with st.snapshot():
        back = st.load_model(m.name)
    assert back.spaces["S:library"].names == (NameSource("library", "ocr", 0.54),)
    texts, _ = _steps(back)
    assert texts[2].startswith("Turn normal right and go"), texts
