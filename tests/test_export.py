"""Exports a user hands to other tools: the Nav2 GeoJSON graph, GraphML, the room labels."""

from __future__ import annotations

import json
import math
import xml.etree.ElementTree as ET

import cv2
import numpy as np
import pytest

from kbs import export
import _handplan


@pytest.fixture(scope="module")
def plan():
    return _handplan.build()


def _graph_features(doc):
    nodes = [f for f in doc["features"] if f["geometry"]["type"] == "Point"]
    edges = [f for f in doc["features"] if f["geometry"]["type"] in ("LineString",
                                                                     "MultiLineString")]
    return nodes, edges


def test_geojson_holds_the_models_nodes_and_edges(plan):
    _, model, _ = plan
    doc = json.loads(json.dumps(export.to_geojson(model)))  # what a reader of the file gets
    nodes, edges = _graph_features(doc)
    assert {f["properties"]["cogmap_id"] for f in nodes} == set(model.nodes)
    assert len(nodes) == len(model.nodes)
    for f in nodes:
        n = model.nodes[f["properties"]["cogmap_id"]]
        assert f["properties"]["kind"] == n.kind and f["properties"]["name"] == n.name
    # each undirected edge is two directed Nav2 edges between the same node ids
    by_edge: dict[str, list] = {}
    for f in edges:
        by_edge.setdefault(f["properties"]["cogmap_id"], []).append(f["properties"])
    assert set(by_edge) == set(model.edges)
    id_of = {f["properties"]["cogmap_id"]: f["properties"]["id"] for f in nodes}
    for eid, props in by_edge.items():
        e = model.edges[eid]
        assert sorted((p["startid"], p["endid"]) for p in props) == sorted(
            [(id_of[e.u], id_of[e.v]), (id_of[e.v], id_of[e.u])])
        for p in props:
            assert p["length_m"] == pytest.approx(e.length_m, abs=1e-5)
            assert p["min_clearance_m"] == pytest.approx(e.min_clearance_m, abs=1e-5)
            assert p["metadata"]["length_m"] == p["length_m"]
    # Nav2 requires every id unique, nodes and edges together
    ids = [f["properties"]["id"] for f in doc["features"]]
    assert len(ids) == len(set(ids))


def test_geojson_coordinates_are_map_metres_that_convert_back_to_pixels(plan):
    _, model, _ = plan
    doc = export.to_geojson(model)
    geo = doc["cogmap"]
    res, (ox, oy), h = geo["resolution"], geo["origin"], geo["height_px"]

    def to_px(x, y):  # the ROS map_server convention, written out independently
        return (x - ox) / res - 0.5, h - (y - oy) / res - 0.5

    nodes, edges = _graph_features(doc)
    for f in nodes:
        c, r = to_px(*f["geometry"]["coordinates"])
        want = model.nodes[f["properties"]["cogmap_id"]].px
        assert abs(c - want[0]) < 0.5 and abs(r - want[1]) < 0.5
    for f in edges:
        e = model.edges[f["properties"]["cogmap_id"]]
        line = f["geometry"]["coordinates"]
        poly = e.polyline_px if f["properties"]["direction"] == "forward" else e.polyline_px[::-1]
        assert len(line) == len(poly)
        for (x, y), (wc, wr) in zip(line, poly):
            c, r = to_px(x, y)
            assert math.hypot(c - wc, r - wr) < 0.5
    # y is up: the entrance row 100 lies above the turning's row 172 in metres
    ent = next(f for f in nodes if f["properties"]["cogmap_id"] == "E")
    turn = next(f for f in nodes if f["properties"]["cogmap_id"] == "T")
    assert ent["geometry"]["coordinates"][1] > turn["geometry"]["coordinates"][1]


def test_geojson_metadata_has_no_nulls_nav2_would_reject(plan):
    _, model, _ = plan
    for f in export.to_geojson(model)["features"]:
        assert all(v is not None for v in f["properties"]["metadata"].values())


def test_graphml_parses_with_the_same_nodes_and_edges(plan):
    _, model, _ = plan
    root = ET.fromstring(export.to_graphml(model).encode())
    ns = {"g": "http://graphml.graphdrawing.org/xmlns"}
    graph = root.find("g:graph", ns)
    nodes = graph.findall("g:node", ns)
    edges = graph.findall("g:edge", ns)
    assert {n.get("id") for n in nodes} == set(model.nodes)
    assert {(e.get("id"), e.get("source"), e.get("target")) for e in edges} == {
        (e.id, e.u, e.v) for e in model.edges.values()}
    keys = {k.get("id"): k.get("attr.name") for k in root.findall("g:key", ns)}
    e4 = next(e for e in edges if e.get("id") == "e4")
    vals = {keys[d.get("key")]: d.text for d in e4.findall("g:data", ns)}
    assert float(vals["length_m"]) == pytest.approx(model.edges["e4"].length_m, abs=1e-5)


def test_label_png_holds_the_models_spaces_with_their_areas(plan, tmp_path):
    _, model, _ = plan
    path = tmp_path / "rooms.png"
    path.write_bytes(export.rooms_label_png(model))
    img = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    assert img.dtype == np.uint16 and img.shape == tuple(model.shape)
    ids, counts = np.unique(img[img > 0], return_counts=True)
    assert set(ids.tolist()) == {s.label for s in model.spaces.values()}
    labels = np.asarray(model.labels)
    for k, n in zip(ids.tolist(), counts.tolist()):
        assert n == int((labels == k).sum())
        space = next(s for s in model.spaces.values() if s.label == k)
        assert n * model.scale.m_per_px ** 2 == pytest.approx(space.area_m2)


def test_rooms_geojson_outlines_each_space_in_metres(plan):
    _, model, _ = plan
    doc = json.loads(json.dumps(export.rooms_geojson(model)))
    assert {f["properties"]["id"] for f in doc["features"]} == {
        s.label for s in model.spaces.values()}
    for f in doc["features"]:
        space = model.spaces[f["properties"]["space_id"]]
        assert f["properties"]["kind"] == space.kind and f["properties"]["name"] == space.name
        ring = f["geometry"]["coordinates"][0]
        assert ring[0] == ring[-1]
        # counter-clockwise exterior (RFC 7946): positive shoelace area in x-right y-up
        a2 = sum(p[0] * q[1] - q[0] * p[1] for p, q in zip(ring, ring[1:]))
        assert a2 > 0
        # the outline runs through boundary pixel centres: half a pixel short on each side
        xs, ys = [p[0] for p in ring], [p[1] for p in ring]
        lab = np.asarray(model.labels) == space.label
        rows, cols = np.nonzero(lab)
        res = model.scale.m_per_px
        assert max(xs) - min(xs) == pytest.approx((cols.max() - cols.min()) * res)
        assert max(ys) - min(ys) == pytest.approx((rows.max() - rows.min()) * res)


@pytest.fixture(scope="module")
def kb(plan, tmp_path_factory):
    """A knowledge base holding the hand-drawn plan, as `cogmap build` leaves it."""
    from kbs.store import Store

    img, model, answer = plan
    d = tmp_path_factory.mktemp("kb")
    cv2.imwrite(str(d / "handplan.png"), img)
    Store(str(d / "kb.db")).save_plan(model, [answer], rules_hash="test",
                                      image_path=str(d / "handplan.png"))
    return d / "kb.db"


def test_export_commands_write_what_the_knowledge_base_holds(plan, kb, tmp_path, capsys):
    from kbs.cli import main

    _, model, _ = plan
    out = tmp_path / "office_graph.geojson"
    assert main(["export", "graph", "-o", str(out), "--db", str(kb)]) == 0
    doc = json.loads(out.read_text())
    nodes, edges = _graph_features(doc)
    assert {f["properties"]["cogmap_id"] for f in nodes} == set(model.nodes)
    assert {f["properties"]["cogmap_id"] for f in edges} == set(model.edges)

    gml = tmp_path / "g.graphml"
    assert main(["export", "graph", "--format", "graphml", "-o", str(gml), "--db", str(kb)]) == 0
    assert len(ET.parse(gml).getroot()[-1].findall(
        "{http://graphml.graphdrawing.org/xmlns}edge")) == len(model.edges)

    png = tmp_path / "rooms.png"
    assert main(["export", "rooms", "-o", str(png), "--db", str(kb)]) == 0
    back = cv2.imread(str(png), cv2.IMREAD_UNCHANGED)
    assert back.dtype == np.uint16 and np.array_equal(back, np.asarray(model.labels))


def test_export_refuses_a_format_it_cannot_write(kb, tmp_path, capsys):
    from kbs.cli import main

    out = tmp_path / "rooms.graphml"
    assert main(["export", "rooms", "-o", str(out), "--db", str(kb)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "png or geojson" in err
    assert not out.exists()
    assert main(["export", "graph", "-o", str(tmp_path / "g.txt"), "--db", str(kb)]) == 2
    assert "--format" in capsys.readouterr().err


# --- on generated plans, through `cogmap build` and `cogmap export` -------------------------

@pytest.fixture(scope="module")
def generated(tmp_path_factory):
    """An occupancy map from the generator, with a map origin away from (0, 0), built into a
    knowledge base: (truth, db, store model)."""
    from kbs.cli import main
    from kbs.store import Store
    from perception.synth import generate

    d = tmp_path_factory.mktemp("gen")
    plan = generate(layout="T", style="occupancy", seed=3, origin_m=(-12.5, 3.25))
    files = plan.write(d, "t_map")
    db = str(d / "kb.db")
    assert main(["build", files["map_yaml"], "--annotations", files["annotations"],
                 "--db", db, "--name", "t_map", "-q"]) == 0
    return plan.truth, db, Store(db, create=False).load_model("t_map", labels=True)


def test_exported_graph_is_the_knowledge_base_graph_in_map_metres(generated, tmp_path):
    from kbs.cli import main

    truth, db, model = generated
    out = tmp_path / "g.geojson"
    assert main(["export", "graph", "--format", "geojson", "-o", str(out), "--db", db]) == 0
    doc = json.loads(out.read_text())
    nodes, edges = _graph_features(doc)
    assert len(nodes) == len(model.nodes) > 5
    assert {f["properties"]["cogmap_id"] for f in edges} == set(model.edges)
    assert {f["properties"]["kind"] for f in nodes} >= {"junction", "door", "room"}
    # the map YAML's numbers, not the export's own, turn metres back into pixels
    res, (ox, oy) = truth["m_per_px"], truth["origin_m"]
    rows = truth["shape"][0]
    for f in nodes:
        x, y = f["geometry"]["coordinates"]
        n = model.nodes[f["properties"]["cogmap_id"]]
        assert abs((x - ox) / res - 0.5 - n.px[0]) < 0.5
        assert abs(rows - (y - oy) / res - 0.5 - n.px[1]) < 0.5
        assert (x, y) == pytest.approx(n.m, abs=1e-5)  # the metres the knowledge base holds
    for f in edges:
        e = model.edges[f["properties"]["cogmap_id"]]
        assert f["properties"]["length_m"] == pytest.approx(e.length_m, abs=1e-5)
        line = f["geometry"]["coordinates"]
        # the line really is the edge: its length in metres is the edge's length
        walked = sum(math.dist(a, b) for a, b in zip(line, line[1:]))
        assert walked == pytest.approx(e.length_m, rel=0.02, abs=0.05)


def test_exported_labels_are_the_knowledge_base_rooms_on_the_plan(generated, tmp_path):
    from kbs.cli import main

    truth, db, model = generated
    out = tmp_path / "rooms.png"
    assert main(["export", "rooms", "--format", "png", "-o", str(out), "--db", db]) == 0
    img = cv2.imread(str(out), cv2.IMREAD_UNCHANGED)
    assert img.dtype == np.uint16 and img.shape == tuple(truth["shape"])
    ids, counts = np.unique(img[img > 0], return_counts=True)
    by_label = {s.label: s for s in model.spaces.values()}
    assert set(ids.tolist()) == set(by_label)
    for k, n in zip(ids.tolist(), counts.tolist()):
        assert n * truth["m_per_px"] ** 2 == pytest.approx(by_label[k].area_m2, rel=1e-6)
    # registered with the plan: each generated room's label point lies in a room space
    inside = 0
    for room in truth["rooms"]:
        c, r = (int(round(v)) for v in room["label_px"])
        k = int(img[r, c])
        inside += k in by_label and by_label[k].kind == "room"
    assert inside >= 0.9 * len(truth["rooms"])

    gj = tmp_path / "rooms.geojson"
    assert main(["export", "rooms", "-o", str(gj), "--db", db]) == 0
    feats = json.loads(gj.read_text())["features"]
    assert {f["properties"]["id"] for f in feats} == set(by_label)


def test_room_polygons_keep_holes_and_pieces(plan):
    """A room with a pillar in it is a polygon with a hole; a space in two pieces is a
    MultiPolygon: GIS tools then measure the same area as the label image."""
    import dataclasses

    _, model, _ = plan
    labels = np.asarray(model.labels).copy()
    a = model.spaces["room-a"].label
    b = model.spaces["room-b"].label
    labels[50:60, 50:60] = 0          # a pillar inside room A
    labels[150:170, 110:130] = b      # a detached piece of room B (was wall)
    m2 = dataclasses.replace(model, labels=labels)
    feats = {f["properties"]["id"]: f for f in export.rooms_geojson(m2)["features"]}

    def shoelace(ring):
        return sum(p[0] * q[1] - q[0] * p[1] for p, q in zip(ring, ring[1:])) / 2

    ga = feats[a]["geometry"]
    assert ga["type"] == "Polygon" and len(ga["coordinates"]) == 2
    outer, hole = ga["coordinates"]
    assert shoelace(outer) > 0 > shoelace(hole)  # exterior CCW, hole CW
    res = model.scale.m_per_px
    # through boundary pixel centres: the pillar's outline is one pixel wider than it
    assert -shoelace(hole) == pytest.approx((10 + 1) ** 2 * res ** 2, rel=0.05)
    gb = feats[b]["geometry"]
    assert gb["type"] == "MultiPolygon" and len(gb["coordinates"]) == 2
