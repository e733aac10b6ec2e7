"""The generated ``suite`` layout (issue 11): a corridor door into a small hall with rooms off
it, and the truth of its routes, checked on the plan's own geometry (the truth file's
polygons, centre lines and door centres), not on the generator's internals.

Contract (a door passed through): the front door of a suite is a door on the route that is
neither the start's nor the target's; its turn is a turn of the route, never merged with the
turn inside the hall; the target's side and ordinal are counted in the hall, after it.
"""

from __future__ import annotations

import hashlib
import json
import math

import pytest

from perception.synth import generate

SEEDS = range(12)


def _unit(a, b):
    d = (b[0] - a[0], b[1] - a[1])
    n = math.hypot(*d)
    return (d[0] / n, d[1] / n)


def _side(a, b, p) -> str:
    """The side of ``p`` for someone walking ``a`` -> ``b`` (pixels, rows down)."""
    cross = (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0])
    return "right" if cross > 0 else "left"


def _offset(p, a, b) -> float:
    """Distance of ``p``'s projection along the line ``a`` -> ``b`` from ``a`` (pixels)."""
    u = _unit(a, b)
    return (p[0] - a[0]) * u[0] + (p[1] - a[1]) * u[1]


def _inside(p, poly) -> bool:
    """Point in polygon (even-odd rule)."""
    x, y = p
    hit = False
    for (x0, y0), (x1, y1) in zip(poly, poly[1:] + poly[:1]):
        if (y0 > y) != (y1 > y) and x < x0 + (y - y0) * (x1 - x0) / (y1 - y0):
            hit = not hit
    return hit


def _suites(tr):
    """Per suite: (front door, hall corridor, its room doors, kind "across"/"along")."""
    doors = {d["id"]: d for d in tr["doors"]}
    corr = {c["id"]: c for c in tr["corridors"]}
    out = []
    for d in tr["doors"]:
        if not d.get("into"):
            continue
        hall = corr[d["into"]]
        h0, h1 = hall["centerline_px"][0], hall["centerline_px"][-1]
        inner = [x for x in doors.values() if x["corridor"] == hall["id"]]
        # across: the hall runs on from the front door (its foot is the hall's first point)
        u = _unit(d["projection_px"], d["centre_px"])
        kind = "across" if abs(u[0] * _unit(h0, h1)[0] + u[1] * _unit(h0, h1)[1]) > 0.99 else "along"
        out.append((d, hall, inner, kind))
    return out


def _route(tr, room_id):
    return next(r for r in tr["routes"] if r["to_room"] == room_id)


def _end_door(hall, inner):
    h1 = hall["centerline_px"][-1]
    return next(x for x in inner if math.dist(x["projection_px"], h1) < 0.01)


def test_layout_sizes_and_structure():
    kinds = set()
    for seed in SEEDS:
        tr = generate("suite", seed=seed).truth
        mpp = tr["m_per_px"]
        suites = _suites(tr)
        assert 2 <= len(suites) <= 4 and len(tr["corridors"]) == len(suites) + 1
        assert {d["side"] for d, _, _, _ in suites} == {"left", "right"}   # either side
        for d, hall, inner, kind in suites:
            kinds.add(kind)
            assert 0.8 <= d["width_m"] <= 1.0
            assert d["corridor"] == tr["corridors"][0]["id"] and d["spaces"] == [d["corridor"], hall["id"]]
            assert d["room"] is None and not any(d["id"] in r["doors"] for r in tr["rooms"])
            assert 1.2 <= hall["width_m"] <= 1.8 and 3.0 <= hall["length_m"] <= 7.0
            assert hall["ends"] == ["dead_end", "dead_end"]
            assert 2 <= len(inner) <= 4
            _end_door(hall, inner)                       # one room at the hall's end
            # the front door is in the corridor's wall, half a wall from both spaces
            gap = math.dist(d["centre_px"], d["projection_px"]) * mpp
            assert gap == pytest.approx(tr["corridors"][0]["width_m"] / 2 + tr["wall_m"] / 2, abs=1e-3)
            if kind == "across":
                assert math.dist(hall["centerline_px"][0], d["centre_px"]) * mpp == \
                    pytest.approx(tr["wall_m"] / 2, abs=1e-3)
        # ordinary rooms off the corridor too; the front doors are no junction or turning
        assert sum(bool(x["corridor"] == tr["corridors"][0]["id"] and x["room"]) for x in tr["doors"]) >= 4
        assert tr["junctions"] == [] and tr["turnings"] == []
    assert kinds == {"across", "along"}


def test_routes_to_corridor_rooms_pass_no_door():
    for seed in SEEDS:
        tr = generate("suite", seed=seed).truth
        main = tr["corridors"][0]["id"]
        doors = {d["id"]: d for d in tr["doors"]}
        for r in tr["routes"]:
            if doors[r["target_door"]]["corridor"] == main:
                assert "doors_through" not in r and r["turns"] == 0


@pytest.mark.parametrize("rotation", [0.0, 27.0])
def test_end_of_an_across_hall_is_turn_through_the_door_then_the_door_ahead(rotation):
    """Hand-checkable: walking east along the corridor, a suite's front door on the left
    (right) is a 90 degree left (right) turn; the hall runs straight on from it to the
    door in its end wall: "turn left through the suite door, then the door ahead"."""
    seen = 0
    for seed in SEEDS:
        tr = generate("suite", seed=seed, rotation_deg=rotation).truth
        for d, hall, inner, kind in _suites(tr):
            if kind != "across":
                continue
            r = _route(tr, _end_door(hall, inner)["room"])
            assert r["doors_through"] == [d["id"]]
            assert r["turns"] == 1
            assert r["turn_angles_deg"] == [pytest.approx(-90.0 if d["side"] == "left" else 90.0, abs=0.01)]
            assert (r["side"], r["ordinal"], r["ordinal_from_turn"], r["ordinal_on_corridor"]) == \
                ("ahead", 1, 1, 1)
            seen += 1
    assert seen >= 10


@pytest.mark.parametrize("rotation", [0.0, 27.0])
def test_end_of_an_along_hall_is_two_turns_never_merged(rotation):
    """A hall beside the corridor: the turn through the front door, then a turn inside the
    hall towards its end (the way the hall runs from the door), then the door ahead; the
    two 90 degree turns, 1-2 m apart, are two turns."""
    seen = 0
    for seed in SEEDS:
        tr = generate("suite", seed=seed, rotation_deg=rotation).truth
        for d, hall, inner, kind in _suites(tr):
            if kind != "along":
                continue
            h0, h1 = hall["centerline_px"][0], hall["centerline_px"][-1]
            r = _route(tr, _end_door(hall, inner)["room"])
            first = -90.0 if d["side"] == "left" else 90.0
            foot = (d["centre_px"][0] * 2 - d["projection_px"][0], d["centre_px"][1] * 2 - d["projection_px"][1])
            inside = 90.0 if _side(d["projection_px"], foot, h1) == "right" else -90.0
            assert r["doors_through"] == [d["id"]]
            assert r["turns"] == 2
            assert r["turn_angles_deg"] == [pytest.approx(first, abs=0.01), pytest.approx(inside, abs=0.01)]
            assert (r["side"], r["ordinal_from_turn"]) == ("ahead", 1)
            seen += 1
    assert seen >= 8


@pytest.mark.parametrize("rotation", [0.0, 27.0])
def test_door_counting_starts_again_in_the_hall(rotation):
    """Side and ordinal of a door off the hall: the walker's side walking the hall from the
    front door towards its end, counting only the hall's doors on that side between the
    front door and the target (never the corridor's, nor the front door)."""
    checked = more_on_corridor = 0
    for seed in SEEDS:
        tr = generate("suite", seed=seed, rotation_deg=rotation).truth
        main = tr["corridors"][0]
        for d, hall, inner, kind in _suites(tr):
            h0, h1 = hall["centerline_px"][0], hall["centerline_px"][-1]
            s_front = _offset(d["centre_px"], h0, h1)
            end = _end_door(hall, inner)
            for t in inner:
                if t is end:
                    continue
                r = _route(tr, t["room"])
                side = _side(h0, h1, t["centre_px"])
                s_t = _offset(t["centre_px"], h0, h1)
                # (a door straight across from the front door, at the turn into the hall,
                # is in the wall along the way on: beside the walker once they have turned,
                # as a door at any corner, docs/ground-truth.md ordinal_from_turn)
                before = [x for x in inner if x is not t and x is not end
                          and _side(h0, h1, x["centre_px"]) == side
                          and s_front - 0.01 <= _offset(x["centre_px"], h0, h1) < s_t]
                if abs(s_t - s_front) * tr["m_per_px"] < 0.5:   # straight across the front door
                    assert (r["side"], r["ordinal_from_turn"]) == ("ahead", 1)
                    continue
                assert (r["side"], r["ordinal"], r["ordinal_from_turn"], r["ordinal_on_corridor"]) == \
                    (side, 1 + len(before), 1 + len(before), 1 + len(before)), (seed, t["id"])
                checked += 1
                # what counting from the corridor would have said: the corridor's doors on
                # the walker's side (left of the corridor for a left turn into the suite ...)
                corridor_side = [x for x in tr["doors"] if x["corridor"] == main["id"]
                                 and x["side"] == d["side"] and x["offset_m"] < d["offset_m"]]
                more_on_corridor += bool(corridor_side)
    assert checked >= 20 and more_on_corridor >= 10


@pytest.mark.parametrize("rotation", [0.0, 27.0])
def test_route_polyline_goes_through_the_door_centres(rotation):
    """The route's waypoints run from the corridor through the front door's centre into the
    hall and on to the target door's centre and the room's label point."""
    for seed in SEEDS:
        tr = generate("suite", seed=seed, rotation_deg=rotation).truth
        spaces = {c["id"]: c["space_polygon_px"] for c in tr["corridors"]}
        doors = {x["id"]: x for x in tr["doors"]}
        for r in tr["routes"]:
            if "doors_through" not in r:
                continue
            (fid,) = r["doors_through"]
            f, t = doors[fid], doors[r["target_door"]]
            way = [tuple(p) for p in r["waypoints_px"]]
            i = way.index(tuple(f["centre_px"]))
            assert _inside(way[i - 1], spaces[f["corridor"]])
            assert _inside(way[i + 1], spaces[f["into"]]) or tuple(way[i + 1]) == tuple(t["projection_px"])
            assert way[-2] == tuple(t["centre_px"]) and t["corridor"] == f["into"]
            assert r["min_width_m"] <= f["width_m"]
            assert fid in r["doors_passed"]     # its projection lies on the corridor walked


def test_bench_directions_has_the_suite_case():
    from bench.directions_truth import plan_cases

    names = [n for n, _ in plan_cases(101)]
    assert [n for n in names if n.startswith("suite")] == ["suite"]
    _, plan = dict(plan_cases(101))["suite"]()
    assert plan.truth["layout"] == "suite"
    assert any(r.get("doors_through") for r in plan.truth["routes"])


#: sha1 of (image bytes, truth JSON with sorted keys) of existing layouts, measured at
#: 51558e0 (before the suite layout): adding it changed none of them
BEFORE = [
    ("straight", 0, {}, "7f00cd48e8675a4274e668b575190d959a3a5129", "dd71ae66dbc1fcf85c91a86fe837298bd6d086da"),
    ("L", 3, {"rotation_deg": 33.0}, "35791af0877f898a5ebd8b61448bb10898b1f0d6", "82e94c9f652b724386a5edfbe4ef1d3b674e5fb5"),
    ("T", 1, {"style": "occupancy"}, "13a05a40ea3d4c969df8e940cd814b95d37eb260", "335aab799308261e326ec83b2bcde0b6ba722863"),
    ("office", 0, {}, "7bf787f54c8ad6fbf3d56fe88467e001ecae76f0", "a8faa22508c1804b1cd3b0b6fcd2ddd0f198cd19"),
    ("floor", 2, {"n_rooms": 24}, "2628e9e057ce135284442353ef4ef43bd13f840b", "f105d99028f7be4dcc932a22373ae29997eb5e7f"),
    ("loop", 5, {"style": "lines"}, "8d3dc81231a33f341114b15ccb40687fdfab6bfe", "199d9e5f1cc19469c74eb95ffb7468771e57e9d0"),
    ("openings", 0, {}, "0fa8ade0073efea6a99eeea5d8e95977376f4bcb", "fed8b7fc1c8677ca6aeff1a3ee31af7b65a0b570"),
]


@pytest.mark.parametrize("layout,seed,opts,image_sha1,truth_sha1", BEFORE,
                         ids=[f"{b[0]}-{b[1]}" for b in BEFORE])
def test_existing_layouts_unchanged(layout, seed, opts, image_sha1, truth_sha1):
    p = generate(layout=layout, seed=seed, **opts)
    assert hashlib.sha1(p.image.tobytes()).hexdigest() == image_sha1
    assert hashlib.sha1(json.dumps(p.truth, sort_keys=True).encode()).hexdigest() == truth_sha1
    assert not any("doors_through" in r for r in p.truth["routes"])
    assert not any("into" in d for d in p.truth["doors"])
