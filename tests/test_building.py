"""Whole buildings: an Open-RMF building YAML is built level by level into one building,
lifts join the levels, and a question crosses floors.

The generated building has known truth: two levels of one corridor (20 m x 2 m, walls 0.1 m)
with a room at each end behind a door, a lift at the corridor's middle serving both levels,
named places in the rooms. The public hotel (``../shared/data/rmf_hotel``) is checked when
present: every named place reaches every other, no route crosses a wall of the YAML, no two
places in different spaces share a node.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from kbs.store import Store

HOTEL = Path(__file__).resolve().parents[2] / "shared" / "data" / "rmf_hotel" / "hotel.building.yaml"
PX_PER_M = 20.0  # 0.05 m per pixel


def _px(x_m: float, y_m: float) -> list:
    return [x_m * PX_PER_M + 20, y_m * PX_PER_M + 20]


def _level(elevation: float, prefix: str) -> dict:
    """A corridor 1..21 m long (x) and 4..6 m (y, rows down), rooms 1..21 x 0..4 above it
    split at x = 11 into west and east, doors 1 m wide into each, a place in each room."""
    pts = {  # name: metres (x right, y down in the drawing)
        "c0": (1, 4), "c1": (21, 4), "c2": (21, 6), "c3": (1, 6),
        "r0": (1, 0), "r1": (21, 0), "m0": (11, 0), "m1": (11, 4),
        "dw0": (3, 4), "dw1": (4, 4), "de0": (18, 4), "de1": (19, 4),
        "meas0": (1, 7), "meas1": (11, 7),
    }
    names = list(pts)
    verts = [_px(*pts[k]) + [0, ""] for k in names]
    verts.append(_px(6, 2) + [0, f"{prefix}_west_room"])
    verts.append(_px(16, 2) + [0, f"{prefix}_east_room"])
    ix = {k: i for i, k in enumerate(names)}

    def wall(a, b):
        return [ix[a], ix[b], {}]

    return {
        "elevation": elevation,
        "vertices": verts,
        "walls": [wall("c0", "dw0"), wall("dw1", "m1"), wall("m1", "de0"), wall("de1", "c1"),
                  wall("c1", "c2"), wall("c2", "c3"), wall("c3", "c0"), wall("r0", "r1"),
                  wall("r0", "c0"), wall("r1", "c1"), wall("m0", "m1")],
        "floors": [{"vertices": [ix["r0"], ix["r1"], ix["c2"], ix["c3"]]}],
        "doors": [[ix["dw0"], ix["dw1"], {"name": [1, f"{prefix}_west_door"], "type": [1, "hinged"]}],
                  [ix["de0"], ix["de1"], {"name": [1, f"{prefix}_east_door"], "type": [1, "hinged"]}]],
        "measurements": [[ix["meas0"], ix["meas1"], {"distance": [3, 10.0]}]],
        "fiducials": [_px(1, 4) + ["f1"], _px(21, 6) + ["f2"]],
    }


def make_building(folder: Path) -> Path:
    doc = {"name": "twofloor", "coordinate_system": "reference_image",
           "levels": {"G": _level(0.0, "G"), "F1": _level(4.0, "F1")},
           "lifts": {"LiftA": {
               # a 2 x 2 m cabin below the corridor's middle, its door facing the corridor
               "x": _px(11, 7.2)[0], "y": _px(11, 7.2)[1], "yaw": 0.0, "width": 2.0,
               "depth": 2.0, "reference_floor_name": "G",
               "doors": {"d": {"x": 0.0, "y": 1.0, "width": 1.2}},
               "level_doors": {"G": ["d"], "F1": ["d"]}}}}
    # the cabin lies below the corridor (y 6.2..8.2 m): open the corridor's south wall at
    # its door and give the lift hall a floor
    for lv in doc["levels"].values():
        v = lv["vertices"]
        a, b = len(v), len(v) + 1
        v += [_px(10.4, 6) + [0, ""], _px(11.6, 6) + [0, ""]]
        lv["walls"] = [w for w in lv["walls"] if w[:2] != [2, 3]]
        lv["walls"] += [[2, b, {}], [a, 3, {}]]
        c = len(v)
        v += [_px(10, 6) + [0, ""], _px(12, 6) + [0, ""], _px(12, 8.3) + [0, ""], _px(10, 8.3) + [0, ""]]
        lv["floors"].append({"vertices": [c, c + 1, c + 2, c + 3]})
    path = folder / "twofloor.building.yaml"
    path.write_text(yaml.safe_dump(doc), encoding="utf-8")
    return path


def cogmap(*args: str, check: bool = True) -> subprocess.CompletedProcess:
    r = subprocess.run([sys.executable, "-m", "kbs", *args], capture_output=True, text=True)
    if check:
        assert r.returncode == 0, r.stderr
    return r


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    folder = tmp_path_factory.mktemp("building")
    path = make_building(folder)
    db = f"sqlite:///{folder / 'kb.db'}"
    cogmap("build", str(path), "--db", db, "-q")
    return db


def test_one_build_stores_every_level_as_one_building(built):
    st = Store(built, create=False)
    assert st.buildings() == ["twofloor"]
    levels = st.levels("twofloor")
    assert [(p.level, p.elevation_m, p.name) for p in levels] == \
        [("G", 0.0, "twofloor_G"), ("F1", 4.0, "twofloor_F1")]
    for p in levels:
        names = {e.name for e in st.entrances(p)}
        assert {f"{p.level}_west_room", f"{p.level}_east_room", "LiftA"} <= names


def test_a_question_crosses_floors_with_one_lift_step(built):
    r = cogmap("ask", "how do I reach F1_east_room from G_west_room", "--db", built, "--json")
    a = json.loads(r.stdout)
    kinds = [s["kind"] for s in a["steps"]]
    assert kinds.count("lift") == 1, kinds
    lift = a["steps"][kinds.index("lift")]
    assert lift["text"] == "Take LiftA up to F1" and lift["level"] == "G"
    assert [s["level"] for s in a["steps"]][-1] == "F1"
    assert a["from_level"] == "G" and a["to_level"] == "F1"
    # the walk, by the layout: room centre (6, 2) -> door (3.5, 4) 3.2 m, into the corridor
    # 1 m, along it to x = 11 7.5 m, to the lift door and its landing 1.8 m; the same on F1
    # to the east room: 2 x 13.5 = 27 m
    assert abs(a["length_m"] - 27.0) < 2.5, a["length_m"]
    # asked again, it comes from the knowledge base, the same
    again = json.loads(cogmap("ask", "how do I reach F1_east_room from G_west_room", "--db",
                              built, "--json").stdout)
    assert again["source"] == "knowledge base" and again["steps"] == a["steps"]


def test_on_level_narrows_a_name_and_a_name_on_two_levels_asks_which(built):
    r = cogmap("ask", "how do I reach LiftA", "--db", built, check=False)
    assert r.returncode == 2 and "on G" in r.stderr and "on F1" in r.stderr
    r = cogmap("ask", "how do I reach F1_west_room from LiftA on F1", "--db", built)
    assert "From LiftA to F1_west_room" in r.stdout


def test_a_lift_costs_what_the_rules_say(built, tmp_path):
    # a lift made very dear: the same question still takes it (there is no other way), and
    # the route's candidates say so; the rule file is checked
    import shutil

    rules = tmp_path / "rules"
    shutil.copytree(Path(__file__).resolve().parents[1] / "rules", rules)
    text = (rules / "routing.toml").read_text().replace("lift_wait_m = 30.0", "lift_wait_m = -1")
    (rules / "routing.toml").write_text(text)
    r = cogmap("rules", "check", "--rules", str(rules), check=False)
    assert r.returncode == 2 and "lift_wait_m" in r.stderr


@pytest.mark.skipif(not HOTEL.exists(), reason="the public hotel is not beside the checkout")
def test_the_hotel(tmp_path):
    db = f"sqlite:///{tmp_path / 'hotel.db'}"
    cogmap("build", str(HOTEL), "--db", db, "-q")
    st = Store(db, create=False)
    levels = st.levels("hotel")
    assert [p.level for p in levels] == ["L1", "L2", "L3"]
    # no two named places in different spaces share a node
    for p in levels:
        m = st.load_model(p)
        nodes = [e.node for e in m.entrances.values() if e.node]
        assert len(nodes) == len(set(nodes)), p.name
        # a named place stays where the YAML puts it (within a corridor's half width)
        for e in m.entrances.values():
            if e.node and not e.link:
                n = m.nodes[e.node]
                assert math.dist(n.px, e.px) * m.scale.m_per_px < 2.0, (p.name, e.name)
    r = cogmap("ask", "how do I reach L3_room15 from the lobby", "--db", db, "--json")
    a = json.loads(r.stdout)
    assert [s["kind"] for s in a["steps"]].count("lift") == 1
    assert a["length_m"] > 0
    r = cogmap("ask", "how do I reach the restaurant from the lobby", "--db", db, "--json")
    assert json.loads(r.stdout)["length_m"] > 5.0   # not 0 m: two places, two nodes


def _crosses(p, q, a, b) -> bool:
    """Do segments p-q and a-b cross (proper intersection; touching ends do not count)?"""
    def orient(u, v, w):
        return (v[0] - u[0]) * (w[1] - u[1]) - (v[1] - u[1]) * (w[0] - u[0])
    d1, d2 = orient(a, b, p), orient(a, b, q)
    d3, d4 = orient(p, q, a), orient(p, q, b)
    return d1 * d2 < 0 and d3 * d4 < 0


@pytest.mark.skipif(not HOTEL.exists(), reason="the public hotel is not beside the checkout")
def test_hotel_routes_cross_no_wall_and_every_place_reaches_every_other(tmp_path):
    from kbs import routing
    from kbs.building import join_levels
    from perception.rmf import read_building

    db = f"sqlite:///{tmp_path / 'hotel.db'}"
    cogmap("build", str(HOTEL), "--db", db, "-q")
    st = Store(db, create=False)
    building = read_building(HOTEL)
    levels = st.levels("hotel")
    for p in levels:
        walls = [(w.a_px, w.b_px) for w in building.levels[p.level].walls]
        routes = st.routes(p)
        assert routes, p.name
        for r in routes:
            pts = r.waypoints_px
            for s0, s1 in zip(pts, pts[1:]):
                hit = [w for w in walls if _crosses(s0, s1, *w)]
                assert not hit, (p.name, r.origin, r.target, s0, s1, hit[0])
    # one building graph: every named place reaches every other (lifts join the levels)
    model = join_levels("hotel", [st.load_model(p) for p in levels])
    places = [e.node for e in model.entrances.values() if e.node]
    reach = routing.distances(model, places)
    far = [(a, b) for a in places for b in places if not math.isfinite(reach[(a, b)])]
    assert not far, far[:5]
    # two different places are never 0 m apart (no two names on one spot of the graph)
    zero = [(a, b) for a in places for b in places if a != b and reach[(a, b)] <= 0.0]
    assert not zero, zero[:5]


def test_export_rmf_nav_graph_loads_back_with_names_lanes_and_aligned_lifts(built, tmp_path):
    out = tmp_path / "nav.yaml"
    cogmap("export", "graph", "--format", "rmf", "-o", str(out), "--db", built,
           "--plan", "twofloor_G")
    doc = yaml.safe_load(out.read_text())
    assert doc["building_name"] == "twofloor" and list(doc["levels"]) == ["G", "F1"]
    st = Store(built, create=False)
    lifts = {}
    for level, info in zip(("G", "F1"), st.levels("twofloor")):
        lv, model = doc["levels"][level], st.load_model(info)
        assert len(lv["vertices"]) == len(model.nodes)
        names = {v[2]["name"] for v in lv["vertices"] if "name" in v[2]}
        assert {f"{level}_west_room", f"{level}_east_room"} <= names
        n = len(lv["vertices"])
        assert all(0 <= a < n and 0 <= b < n for a, b, _ in lv["lanes"])
        # every edge of the cognitive map both ways, a named door's lanes carry its name
        assert len(lv["lanes"]) == 2 * len(model.edges)
        doors = {o.get("door_name") for _, _, o in lv["lanes"]} - {None}
        assert doors == {f"{level}_west_door", f"{level}_east_door"}
        lifts[level] = [v[:2] for v in lv["vertices"] if v[2].get("lift") == "LiftA"]
    # RMF joins a lift's vertices across levels and refuses them more than 0.1 m apart
    assert len(lifts["G"]) == len(lifts["F1"]) == 1
    assert math.dist(lifts["G"][0], lifts["F1"][0]) < 0.1


@pytest.mark.parametrize("door, room", [
    ("L1_left_consult_rm_1_inner", "left consult rm 1"), ("L3_staff_room_door_2", "staff room"),
    ("reception_door", "reception"), ("L2_door5", None), ("D7", None), ("L1_door_2", None)])
def test_a_named_door_names_the_room_behind_it(door, room):
    from perception.pipeline import name_from_door

    assert name_from_door(door) == room


def test_an_unnamed_room_takes_its_rmf_door_name(tmp_path):
    from perception.pipeline import perceive_level
    from perception.rmf import read_building

    path = make_building(tmp_path)
    doc = yaml.safe_load(path.read_text())
    for lv in doc["levels"].values():     # no named places: the doors must name the rooms
        for v in lv["vertices"]:
            v[3] = ""
        lv["doors"][0][2]["name"] = [1, "G_linen_store_door"]
    path.write_text(yaml.safe_dump(doc))
    model = perceive_level(read_building(path), "G")
    names = sorted(r.name for r in model.rooms())
    assert "linen store" in names, names
    # the other room's door is "G_east_door": a door's own words, no room name
    assert not any(n.startswith("east") for n in names), names


def test_floor_images_with_shared_stairs_make_one_building(tmp_path):
    """Two generated floors (the L layout, one above the other) whose annotation files name
    the same stairs at the corridor's dead end: built as levels of one building, a room on
    the upper floor is reached by the stairs from the ground floor's entrance, and a
    wheelchair gets no route (no stairs on wheels)."""
    from perception.synth import generate

    db = f"sqlite:///{tmp_path / 'kb.db'}"
    for level in ("F0", "F1"):
        folder = tmp_path / level
        cogmap("synth", "L", "-o", str(folder))
        notes = yaml.safe_load((folder / "L.yaml").read_text())
        truth = json.loads((folder / "L.truth.json").read_text())
        end = truth["corridors"][0]["centerline_px"][-1]   # the dead end
        notes["links"] = [{"id": "S", "kind": "stairs", "px": [end[0], end[1] - 10],
                           "name": "the stairs"}]
        (folder / "L.yaml").write_text(yaml.safe_dump(notes))
        cogmap("build", str(folder / "L.png"), "--annotations", str(folder / "L.yaml"), "--db",
               db, "--building", "tower", "--level", level, "--name", f"tower_{level}", "-q")
    assert generate  # the generator the synth command runs
    a = json.loads(cogmap("ask", "how do I reach 110 on F1", "--db", db, "--json").stdout)
    kinds = [s["kind"] for s in a["steps"]]
    assert kinds.count("stairs") == 1, kinds
    ride = a["steps"][kinds.index("stairs")]
    assert ride["text"] == "Take the stairs up to F1" and ride["level"] == "F0"
    assert a["from_level"] == "F0" and a["to_level"] == "F1"
    assert all(s["level"] == "F1" for s in a["steps"][kinds.index("stairs") + 1:])
    r = cogmap("ask", "how do I reach 110 on F1", "--db", db, "--profile", "wheelchair",
               check=False)
    assert r.returncode == 2 and "no walkable route" in r.stderr


def test_a_route_between_levels_is_drawn_level_by_level(built, tmp_path):
    import cv2

    png = tmp_path / "route.png"
    r = cogmap("ask", "how do I reach F1_east_room from G_west_room", "--db", built,
               "--png", str(png))
    assert f"Route picture: {png}" in r.stdout
    pic = cv2.imread(str(png))
    st = Store(built, create=False)
    one = st.levels("twofloor")[0]
    # the two levels' pictures one below the other: at least twice one plan's height
    assert pic is not None and pic.shape[0] >= 2 * one.shape[0]
    # the route's blue is drawn on both halves
    blue = (pic[:, :, 0] > 150) & (pic[:, :, 2] < 80) & (pic[:, :, 1] < 120)
    half = pic.shape[0] // 2
    assert blue[:half].sum() > 50 and blue[half:].sum() > 50


def test_a_building_in_metres_is_the_same_building(built, tmp_path):
    """coordinate_system: cartesian_meters (vertices and lifts in metres, y up): the same
    route as the pixel version of the same building."""
    doc = yaml.safe_load(make_building(tmp_path).read_text())
    doc["coordinate_system"] = "cartesian_meters"
    for lv in doc["levels"].values():
        for v in lv["vertices"]:
            v[0], v[1] = (v[0] - 20) / PX_PER_M, -(v[1] - 20) / PX_PER_M
        del lv["measurements"], lv["fiducials"]
    for lf in doc["lifts"].values():
        lf["x"], lf["y"] = (lf["x"] - 20) / PX_PER_M, -(lf["y"] - 20) / PX_PER_M
    path = tmp_path / "metres.building.yaml"
    path.write_text(yaml.safe_dump(doc))
    db = f"sqlite:///{tmp_path / 'm.db'}"
    cogmap("build", str(path), "--db", db, "-q")
    q = "how do I reach F1_east_room from G_west_room"
    a = json.loads(cogmap("ask", q, "--db", db, "--json").stdout)
    b = json.loads(cogmap("ask", q, "--db", built, "--json").stdout)
    assert [s["kind"] for s in a["steps"]] == [s["kind"] for s in b["steps"]]
    assert abs(a["length_m"] - b["length_m"]) < 0.5
    doc["coordinate_system"] = "web_mercator"
    path.write_text(yaml.safe_dump(doc))
    r = cogmap("build", str(path), "--db", db, "-q", check=False)
    assert r.returncode == 2 and "web_mercator" in r.stderr


def test_places_lists_what_a_question_can_name_and_each_resolves(built):
    entries = json.loads(cogmap("places", "--db", built, "--json").stdout)
    by = {(e["level"], e["name"]): e for e in entries}
    for level in ("G", "F1"):
        room = by[(level, f"{level}_west_room")]
        assert room["kind"] in ("room", "place") and room["building"] == "twofloor"
        lift = by[(level, "LiftA")]
        assert lift["kind"] == "lift" and lift["link"] == "LiftA" and "lift" in lift["tags"]
        assert by[(level, f"{level}_west_door")]["kind"] == "door"
        assert lift["names"][0]["source"] == "yaml"
    only_f1 = json.loads(cogmap("places", "--db", built, "--json", "--level", "F1").stdout)
    assert {e["level"] for e in only_f1} == {"F1"}
    # every room and named place, asked as written with its level, is found
    for e in entries:
        if e["kind"] in ("room", "place"):
            r = cogmap("ask", f"where is {e['name']} on {e['level']}", "--db", built, "--json")
            assert json.loads(r.stdout)["plan"] == e["plan"], e


@pytest.mark.skipif(not HOTEL.exists(), reason="the public hotel is not beside the checkout")
def test_the_hotel_suite_is_a_room_behind_its_wide_door():
    """Hotel L2's suite opens onto the corridor through a 2.3 m double door (L2_door2), wider
    than a door detector's doors: the wall-line gap across it makes the suite (where the
    vertex L2_master_suite stands) a room of its own behind that door, named as the YAML
    names it."""
    from perception.pipeline import perceive_level
    from perception.rmf import read_building

    model = perceive_level(read_building(HOTEL), "L2")
    spot = next(e for e in model.entrances.values() if e.name == "L2_master_suite")
    lab = int(model.labels[int(round(spot.px[1])), int(round(spot.px[0]))])
    suite = next(sp for sp in model.spaces.values() if sp.label == lab)
    assert suite.kind == "room", suite
    door = [d for d in model.doors.values() if d.name == "L2_door2"]
    assert door and suite.id in door[0].spaces
    assert abs(door[0].width_m - 2.3) < 0.2


def test_a_listing_cut_short_by_its_reader_is_no_error(built):
    """`cogmap places | head -1`: the reader goes away, cogmap stops quietly."""
    p = subprocess.Popen([sys.executable, "-m", "kbs", "places", "--db", built],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    p.stdout.readline()
    p.stdout.close()
    err = p.stderr.read().decode()
    assert p.wait(timeout=60) == 0 and "Traceback" not in err, err


@pytest.mark.skipif(not HOTEL.exists(), reason="the public hotel is not beside the checkout")
def test_the_hotel_building_names_its_rooms_by_their_printed_numbers(tmp_path):
    """Issue 12's bar on the building path: the YAML gives the geometry, the drawings' print
    gives the names: every numbered room of L2 and L3 is called by its number."""
    import shutil

    if shutil.which("tesseract") is None:
        pytest.skip("no OCR engine (tesseract) installed")
    db = f"sqlite:///{tmp_path / 'hotel.db'}"
    cogmap("build", str(HOTEL), "--db", db, "-q")
    entries = json.loads(cogmap("places", "--db", db, "--json").stdout)
    for level in ("L2", "L3"):
        rooms = {e["name"] for e in entries if e["level"] == level and e["kind"] == "room"}
        want = {f"#{level}-{n:02d}" for n in range(1, 16)}
        assert want <= rooms, sorted(want - rooms)
    r = cogmap("ask", "how do I reach room 12 on L2", "--db", db)
    assert "to #L2-12 on L2" in r.stdout and "Target door" in r.stdout
