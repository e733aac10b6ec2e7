"""Room names a user can rely on (docs/plan-formats.md, "Names"): rooms nobody named get
letters, never numbers; a named place inside a room or in front of its door names that
room, and asking for that name routes into the room, not to the corridor in front of it.

Plans from perception.synth with known truth; the knowledge-base side goes through
kbs.store / kbs.questions as `cogmap ask` does.
"""

from __future__ import annotations

import math
import re
from functools import lru_cache

import numpy as np
import pytest

from kbs.errors import UserError
from kbs.questions import default_origin, resolve_name
from kbs.store import Store
from kb_plans import all_distances
from perception.pipeline import perceive_array, unnamed_name
from perception.synth import generate


def test_fallback_names_are_letters():
    assert [unnamed_name("room", i) for i in (1, 2, 26, 27, 28, 52, 53)] == [
        "unnamed room A", "unnamed room B", "unnamed room Z", "unnamed room AA",
        "unnamed room AB", "unnamed room AZ", "unnamed room BA"]
    assert unnamed_name("corridor", 3) == "corridor C"


@lru_cache(maxsize=None)
def unnamed_plan():
    p = generate("office", style="occupancy", seed=0)
    ann = {k: v for k, v in p.annotations.items() if k not in ("rooms", "doors")}
    return p, perceive_array(p.image, p.truth["m_per_px"], ann)


def test_rooms_nobody_named_carry_no_number():
    p, m = unnamed_plan()
    rooms = [s for s in m.spaces.values() if s.kind == "room"]
    assert len(rooms) == len(p.truth["rooms"])
    for s in m.spaces.values():
        assert not re.search(r"\d", s.name), s.name
    assert all(s.name.startswith("unnamed room ") for s in rooms)
    assert len({s.name for s in m.spaces.values()}) == len(m.spaces)


def _store(model, tmp_path) -> tuple[Store, object]:
    st = Store(str(tmp_path / "kb.db"))
    st.save_plan(model, (), all_distances(model), "h1")
    return st, st.plan(model.name)


def test_a_printed_number_never_finds_an_unnamed_room(tmp_path):
    # half the rooms carry printed labels "#L2-<n>", the others nobody named: "room 12"
    # is the room printed #L2-12, and a number no label shows finds no room at all
    p = generate("office", style="occupancy", seed=0)
    rooms = p.truth["rooms"]
    named = {r["id"]: f"#L2-{30 + i}" for i, r in enumerate(rooms) if i % 2 == 0}
    ann = {k: v for k, v in p.annotations.items() if k != "rooms"}
    ann["rooms"] = [{"name": named[r["id"]], "label_px": r["label_px"]} for r in rooms if r["id"] in named]
    ann["name"] = "printed"
    m = perceive_array(p.image, p.truth["m_per_px"], ann, name="printed")
    st, info = _store(m, tmp_path)
    for r in rooms:
        if r["id"] in named:
            got = resolve_name(st, info, f"room {named[r['id']].split('-')[1]}")
            assert got.kind == "room" and got.name == named[r["id"]]
    for n in range(1, len(rooms) + 1):
        asked = f"room {n}"
        if any(v.endswith(f"-{n}") for v in named.values()):
            continue
        with pytest.raises(UserError):
            resolve_name(st, info, asked)


def _door_front(td: dict, m_per_px: float, depth_m: float) -> tuple[float, float]:
    """A point ``depth_m`` in front of a door, towards its corridor's centre line."""
    c, q = np.asarray(td["centre_px"], float), np.asarray(td["projection_px"], float)
    v = (q - c) / max(float(np.hypot(*(q - c))), 1e-9)
    return tuple(map(float, c + v * depth_m / m_per_px))


@lru_cache(maxsize=None)
def placed(style: str):
    """``straight`` plan, no room names and no doors given; named places: in front of the
    first three doors, inside the fourth door's room, and one in the corridor midway
    between two facing doors (names nothing)."""
    p = generate("straight", style=style, seed=0)
    s = p.truth["m_per_px"]
    doors = p.truth["doors"]
    rooms = {r["id"]: r for r in p.truth["rooms"]}
    places = [{"name": f"front_{td['room']}", "px": list(_door_front(td, s, 0.4))} for td in doors[:3]]
    places.append({"name": f"inside_{doors[3]['room']}", "px": rooms[doors[3]["room"]]["label_px"]})
    a, b = min(((x, y) for x in doors for y in doors if x["side"] != y["side"]),
               key=lambda xy: math.dist(xy[0]["centre_px"], xy[1]["centre_px"]))
    mid = [(a["centre_px"][0] + b["centre_px"][0]) / 2, (a["centre_px"][1] + b["centre_px"][1]) / 2]
    places.append({"name": "between", "px": mid})
    ann = {k: v for k, v in p.annotations.items() if k not in ("rooms", "doors", "entrances")}
    ann["entrances"] = places
    return p, perceive_array(p.image, s, ann, name=f"placed_{style}"), places


def _space_of(m, px) -> str:
    c, r = (int(round(v)) for v in px)
    return f"S{int(m.labels[r, c])}"


@pytest.mark.parametrize("style", ["blueprint", "occupancy"])
def test_named_places_name_the_room_behind_their_door(style):
    p, m, places = placed(style)
    rooms = {r["id"]: r for r in p.truth["rooms"]}
    for pl in places:
        hits = [x for x in m.spaces.values() if x.name == pl["name"]]
        if pl["name"] == "between":
            assert not hits, "a place between two doors names neither room"
            continue
        rid = pl["name"].split("_", 1)[1]
        want = _space_of(m, rooms[rid]["label_px"])
        assert [x.id for x in hits] == [want], (pl["name"], [x.id for x in hits], want)
        assert m.spaces[want].kind == "room"
    # they stay start places
    assert sorted(e.name for e in m.entrances.values()) == sorted(x["name"] for x in places)


@pytest.mark.parametrize("style", ["occupancy"])
def test_asking_for_a_door_front_name_routes_into_the_room(style, tmp_path):
    p, m, places = placed(style)
    st, info = _store(m, tmp_path)
    name = places[0]["name"]
    target = resolve_name(st, info, name, "to")
    assert target.kind == "room" and target.name == name
    # the start place of that name is the room's doorstep: a route starts elsewhere
    origin = default_origin(st, info, target)
    assert origin.kind == "entrance" and origin.name != name
    # "between" names no room and stays a start place
    assert resolve_name(st, info, "between").kind == "entrance"
