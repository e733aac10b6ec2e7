"""Names read from the plan's own text (issue 12): the name rules, names printed on
generated plans ending up on their rooms, text that is no name never becoming one, and a
label printed across a doorway not closing it.

Plans from perception.synth with ``lettering=True`` (truth of every printed text); the
OCR tests need Debian's tesseract-ocr (`make ocr`) and are skipped without it.
"""

from __future__ import annotations

import json
from functools import lru_cache
from pathlib import Path

import cv2
import numpy as np
import pytest

from kbs.names import normalize
from kbs.rulebase import check_rules, default_rules_dir, load_rules
from perception.pipeline import perceive_array
from perception.synth import generate
from perception.text import NameRules, classify, engine, read_text

needs_ocr = pytest.mark.skipif(engine() is None, reason="tesseract-ocr is not installed")


@lru_cache(maxsize=None)
def rules() -> NameRules:
    return NameRules.from_data(load_rules().names)


@pytest.mark.parametrize("text,want", [
    ("#L2-12", ("number", "#L2-12")), ("L2-12", ("number", "L2-12")),
    ("104", ("number", "104")), ("12A", ("number", "12A")), ("B.104", ("number", "B.104")),
    ("Li-10", ("number", "L1-10")),  # OCR's 1/i confusion undone
    ("CONSULT. RM.", ("name", "CONSULT. RM")), ("WAITING", ("name", "WAITING")),
    ("Staff kitchen", ("name", "Staff kitchen")), ("Meeting 2", ("name", "Meeting 2")),
    ("WC", ("name", "WC")),
    ("SCALE", None), ("SCALE 1:100", None), ("N", None), ("Not to Scale", None),
    ("Level 2", None), ("FLOOR PLAN", None), ("3.60", None), ("3,600", None),
    ("12'-6\"", None), ("4 m", None), ("2400 x 1200", None), ("1:100", None), ("aa", None),
    ("|", None), ("25%", None), ("4", None), ("#7", None),
])
def test_name_rules_take_names_and_numbers_and_nothing_else(text, want):
    assert classify(text, rules()) == want


def test_a_broken_names_file_is_named_with_its_line(tmp_path):
    d = tmp_path / "rules"
    d.mkdir()
    for f in default_rules_dir().glob("*.toml"):
        (d / f.name).write_text(f.read_text(encoding="utf-8"), encoding="utf-8")
    text = (d / "names.toml").read_text(encoding="utf-8")
    lines = text.splitlines()
    at = next(i for i, ln in enumerate(lines) if ln.strip().startswith("'#?"))
    lines[at] = "    '#?(\\d{1,3}',"
    lines = [ln.replace("min_confidence = 0.5", "min_confidence = 5") for ln in lines]
    (d / "names.toml").write_text("\n".join(lines) + "\n", encoding="utf-8")
    got = {(ln, msg.split("`")[1]) for f, ln, msg in check_rules(d) if f.endswith("names.toml")}
    conf_line = next(i for i, ln in enumerate(lines, 1) if ln.startswith("min_confidence"))
    assert (at + 1, "number_patterns") in got and (conf_line, "min_confidence") in got
    # and a rule directory made before names.toml existed still works (the packaged one)
    (d / "names.toml").unlink()
    assert check_rules(d) == [] and load_rules(d).names == load_rules().names


PLANS = [("office", 1, {}), ("T", 2, {}), ("office", 3, {"rotation_deg": 15}),
         ("L", 4, {"noise": 0.3}), ("straight", 5, {"m_per_px": 0.03}), ("office", 6, {}),
         ("T", 7, {"rotation_deg": 90}), ("L", 8, {})]


def _without_room_names(p) -> dict:
    return {k: v for k, v in p.annotations.items() if k != "rooms"}


@lru_cache(maxsize=None)
def lettered(i: int):
    layout, seed, kw = PLANS[i]
    p = generate(layout, style="blueprint", seed=seed, lettering=True, **kw)
    m = perceive_array(p.image, p.truth["m_per_px"], _without_room_names(p),
                       names=load_rules().names)
    return p, m


@needs_ocr
def test_generated_room_names_end_up_on_their_rooms_and_nothing_else_is_a_name():
    right = total = on_fill = right_on_fill = 0
    missed = []
    for i in range(len(PLANS)):
        p, m = lettered(i)
        rooms = {r["id"]: r for r in p.truth["rooms"]}
        by_label = {s.label: s for s in m.spaces.values()}
        ocr_names = {normalize(n.name) for s in m.spaces.values() for n in s.names
                     if n.source == "ocr"}
        ocr_names |= {normalize(n.name) for d in m.doors.values() for n in d.names
                      if n.source == "ocr"}
        for t in p.truth["texts"]:
            if t["room"] is None:
                # a north arrow, a scale, a title, a dimension: never a name
                assert normalize(t["text"]) not in ocr_names, (PLANS[i], t["text"])
                continue
            total += 1
            c, r = (int(round(v)) for v in rooms[t["room"]]["label_px"])
            s = by_label.get(int(m.labels[r, c]))
            ok = s is not None and any(n.source == "ocr" and normalize(n.name) ==
                                       normalize(t["text"]) for n in s.names)
            on_fill += t["fill"] is not None
            right_on_fill += ok and t["fill"] is not None
            if ok:
                right += 1
            else:
                missed.append((PLANS[i][:2], t["text"], t["angle_deg"], t["font"],
                               s.names if s else None))
    assert total >= 60
    assert right >= 0.95 * total, (right, total, missed)
    # names printed on a grey tag are read as well (at most one missed)
    assert on_fill >= 5 and right_on_fill >= on_fill - 1, (right_on_fill, on_fill)


@needs_ocr
def test_names_come_with_their_source_and_confidence():
    p, m = lettered(0)
    named = [s for s in m.rooms() if s.names and s.names[0].source == "ocr"]
    assert len(named) >= 0.9 * len(p.truth["rooms"])
    for s in named:
        assert s.name == s.names[0].name and 0.5 <= s.names[0].confidence <= 1.0
    unnamed = [s for s in m.rooms() if s.names[0].source == "generated"]
    assert all(s.name.startswith("unnamed room ") for s in unnamed)


def _label_across_doors(p, text: str = "DOOR LABEL") -> np.ndarray:
    """The plan with a bold label (strokes as thick as a wall) across every door opening."""
    img = p.image.copy()
    h_px = 0.5 / p.truth["m_per_px"]
    thick = max(2, int(round(0.2 / p.truth["m_per_px"])))  # as thick as a wall
    for d in p.truth["doors"]:
        (w, h), _ = cv2.getTextSize(text, cv2.FONT_HERSHEY_SIMPLEX, h_px / 22, thick)
        c, r = d["centre_px"]
        cv2.putText(img, text, (int(c - w / 2), int(r + h / 2)), cv2.FONT_HERSHEY_SIMPLEX,
                    h_px / 22, 30, thick, cv2.LINE_AA)
    return img


@needs_ocr
def test_a_label_across_a_doorway_does_not_close_it():
    p = generate("office", style="blueprint", seed=2, labels=False)
    img = _label_across_doors(p)
    ann = {k: v for k, v in p.annotations.items() if k not in ("rooms", "doors")}
    n_rooms = len(p.truth["rooms"])
    # read as drawing, the labels are wall: rooms are cut or cut off (what erasing prevents)
    plain = perceive_array(img, p.truth["m_per_px"], ann)
    assert len(plain.rooms()) != n_rooms or any(not s.node for s in plain.rooms())
    m = perceive_array(img, p.truth["m_per_px"], ann, names=load_rules().names)
    assert len(m.rooms()) == n_rooms and all(s.node for s in m.rooms())
    assert len(m.doors) >= len(p.truth["doors"])


HOTEL = (Path(__file__).resolve().parents[2] / "shared" / "data" / "rmf_hotel"
         / "hotel.building.yaml")


@needs_ocr
@pytest.mark.skipif(not HOTEL.exists(), reason="shared/data/rmf_hotel is not here")
@pytest.mark.parametrize("level", ["L2", "L3"])
def test_hotel_rooms_answer_to_their_printed_numbers(tmp_path, capsys, level):
    """The bar of issue 12: every numbered room of hotel L2 and L3 is named by the number
    printed in it, and "how do I reach room 12" is answered."""
    from kbs.cli import main
    from kbs.questions import resolve_name
    from kbs.store import Store

    db = str(tmp_path / "kb.db")
    # the drawing with the building YAML as its annotations: perceived from the drawing
    # (a build of the YAML itself perceives its geometry; tests/test_building.py)
    drawing = HOTEL.parent / f"hotel_{level}.png"
    assert main(["build", str(drawing), "--annotations", str(HOTEL), "--name", level,
                 "--level", level, "--db", db, "-q"]) == 0
    st = Store(db, create=False)
    info = st.plan(level)
    sources = st.name_sources(info)
    for n in range(1, 16):
        printed = f"#{level}-{n:02d}"
        for asked in (printed, f"room {n}", f"{level} {n}", f"room {n} on {level}"):
            p = resolve_name(st, info, asked)
            assert p.kind == "room", (asked, p)
            names = [x for x in sources[("room", p.key)] if x.name == printed]
            assert names and names[0].source == "ocr" and names[0].confidence >= 0.5
    # the Open-RMF named vertices and doors keep their names, from the YAML
    assert {x[0].source for k, x in sources.items() if k[0] == "entrance"} == {"yaml"}
    assert "yaml" in {x[0].source for k, x in sources.items() if k[0] == "door"}
    capsys.readouterr()
    assert main(["ask", "how do I reach room 12", "--db", db]) == 0
    out = capsys.readouterr().out
    assert f"to #{level}-12 (plan {level})" in out and "Target door" in out
    # where the suite's names come from: printed twice (number and "Suite"), and its vertex
    assert main(["ask", "where is suite", "--db", db, "--json"]) == 0
    names = json.loads(capsys.readouterr().out)["names"]
    assert names[0] == {"name": f"#{level}-10", "source": "ocr",
                        "confidence": names[0]["confidence"]}
    assert {(n["name"], n["source"]) for n in names[1:]} == {
        ("Suite", "ocr"), (f"{level}_master_suite", "yaml")}


def test_a_room_nobody_named_keeps_its_generated_name_when_others_get_names():
    p = generate("office", style="occupancy", seed=0)
    ann = {k: v for k, v in p.annotations.items() if k not in ("rooms", "doors")}
    before = perceive_array(p.image, p.truth["m_per_px"], ann)
    rooms = p.truth["rooms"]
    ann2 = dict(ann, rooms=[{"name": f"Named {i}", "label_px": r["label_px"]}
                            for i, r in enumerate(rooms) if i % 2 == 0])
    after = perceive_array(p.image, p.truth["m_per_px"], ann2)
    was = {s.label: s.name for s in before.rooms()}
    kept = [s for s in after.rooms() if s.names[0].source == "generated"]
    assert kept and len(kept) < len(was)
    for s in kept:
        assert s.name == was[s.label] and s.name.startswith("unnamed room ")
    for s in after.rooms():
        if s.names[0].source == "annotation":
            assert s.name.startswith("Named ")


@needs_ocr
def test_a_name_printed_in_a_doorway_names_the_door():
    p = generate("office", style="blueprint", seed=2, labels=False, door_width_m=1.6,
                 door_arcs=False)
    img = p.image.copy()
    d = p.truth["doors"][3]
    (w, h), _ = cv2.getTextSize("EXIT", cv2.FONT_HERSHEY_SIMPLEX, 0.4, 1)
    c, r = d["centre_px"]
    cv2.putText(img, "EXIT", (int(c - w / 2), int(r + h / 2)), cv2.FONT_HERSHEY_SIMPLEX,
                0.4, 30, 1, cv2.LINE_AA)
    ann = {k: v for k, v in p.annotations.items() if k not in ("rooms", "doors")}
    m = perceive_array(img, p.truth["m_per_px"], ann, names=load_rules().names)
    door = min(m.doors.values(),
               key=lambda x: (x.centre_px[0] - c) ** 2 + (x.centre_px[1] - r) ** 2)
    assert door.name == "EXIT" and door.names[0].source == "ocr"
    assert not any(n.name == "EXIT" for s in m.spaces.values() for n in s.names)


IPA = HOTEL.parents[1] / "ipa"


@needs_ocr
@pytest.mark.skipif(not IPA.exists(), reason="shared/data/ipa is not here")
def test_furniture_is_never_read_as_a_name():
    # scanned maps with chairs, tables and beds drawn in: shapes OCR reads as "4" or "6"
    # (the three of the ipa maps where furniture reads as digits: 13 lone digits)
    for f in (IPA / f"{m}_furnitures.png" for m in ("Freiburg101_scan", "NLB", "lab_a_scan")):
        gray = cv2.imread(str(f), cv2.IMREAD_GRAYSCALE)
        names = [b.text for b in read_text(gray)
                 if b.confidence >= rules().min_confidence and classify(b.text, rules())]
        assert names == [], (f.name, names)
