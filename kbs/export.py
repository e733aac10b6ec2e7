"""The cognitive map in formats other tools read (``docs/exports.md``).

* :func:`to_geojson`: the centre-line graph in the Nav2 Route Server GeoJSON graph format
  (a FeatureCollection of ``Point`` node features and ``LineString`` edge features with
  ``startid``/``endid``), coordinates in map metres (x right, y up, ROS map_server origin).
* :func:`to_graphml`: the same graph as undirected GraphML for graph tools.
* :func:`rooms_label_png`: the plan's spaces as a 16-bit label image of the plan's size
  (0 = no space, k = the space whose ``label`` is k), as ipa_room_segmentation's ground truth.
* :func:`rooms_geojson`: the spaces' outlines as polygons in map metres.

Everything here is a pure function of a :class:`~cognitive_map.PlanModel`. numpy is
imported where needed; OpenCV only for the label PNG and the outlines, inside the functions.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from typing import Any

from cognitive_map import PlanModel, Point

#: The CRS member the Nav2 example graphs carry; Nav2 ignores it and reads the coordinates
#: in the graph's ``frame`` (here ``map``).
NAV2_CRS = {"type": "name", "properties": {"name": "urn:ogc:def:crs:EPSG::3857"}}
FRAME = "map"
_DECIMALS = 6  # micrometres: far below a pixel, keeps the files diffable


def _r(v: float) -> float:
    return round(float(v), _DECIMALS)


def _xy(model: PlanModel, px: Point) -> list[float]:
    x, y = model.scale.to_m(px)
    return [_r(x), _r(y)]


def _meta(props: dict[str, Any]) -> dict[str, Any]:
    # Nav2's loader converts metadata values to numbers, booleans, strings or arrays of
    # them and rejects anything else (null), so nulls stay out of it.
    return {k: v for k, v in props.items() if v is not None and v != []}


def node_ids(model: PlanModel) -> dict[str, int]:
    """The integer Nav2 id of each node: 0, 1, .. in the model's node order."""
    return {nid: i for i, nid in enumerate(model.nodes)}


def edge_id_base(model: PlanModel) -> int:
    """The first edge id: 10000 as in the Nav2 examples, or the next power of ten above the
    node count, so node and edge ids never collide (Nav2 requires them all unique)."""
    return max(10000, 10 ** math.ceil(math.log10(len(model.nodes) + 1)))


def georeference(model: PlanModel) -> dict[str, Any]:
    """What converts the exported metres back to the plan's pixels (a foreign member
    ``cogmap`` of the FeatureCollection, which GeoJSON readers ignore)."""
    return {
        "plan": model.name,
        "source": model.source,
        "frame": FRAME,
        "resolution": model.scale.m_per_px,
        "origin": [model.scale.origin_m[0], model.scale.origin_m[1]],
        "height_px": model.scale.height_px,
        "shape": [int(model.shape[0]), int(model.shape[1])],
        "robot_radius_m": model.robot_radius_m,
    }


def to_geojson(model: PlanModel) -> dict[str, Any]:
    """The centre-line graph as a Nav2 Route Server GeoJSON graph.

    Node features: ``Point`` at the node in map metres, properties ``id`` (int, 0..N-1),
    ``frame`` ``"map"``, ``cogmap_id``, ``kind`` (junction, turning, door, room, entrance,
    dead_end, waypoint), ``name``, ``clearance_m``, ``space``. Edge features: one
    ``LineString`` (the centre line in metres) per direction of travel, properties ``id``
    (int, from :func:`edge_id_base`), ``startid``/``endid`` (node ids), ``cogmap_id``,
    ``direction`` (``forward`` = u to v), ``kind``, ``corridor``, ``length_m``,
    ``min_clearance_m``, ``tags``; an edge tagged ``one-way`` only forward. The same
    properties, without nulls, are repeated under ``metadata``, which Nav2 hands to its
    plugins.
    """
    ids = node_ids(model)
    features: list[dict[str, Any]] = []
    for nid, n in model.nodes.items():
        props = {"id": ids[nid], "frame": FRAME, "cogmap_id": nid, "kind": n.kind,
                 "name": n.name, "clearance_m": _r(n.clearance_m), "space": n.space}
        props["metadata"] = _meta({k: v for k, v in props.items() if k not in ("id", "frame")})
        features.append({"type": "Feature", "properties": props,
                         "geometry": {"type": "Point", "coordinates": _xy(model, n.px)}})
    next_id = edge_id_base(model)
    for eid, e in model.edges.items():
        line = [_xy(model, p) for p in e.polyline_px] or [_xy(model, model.nodes[e.u].px),
                                                           _xy(model, model.nodes[e.v].px)]
        ways = [("forward", e.u, e.v, line)]
        if "one-way" not in e.tags:
            ways.append(("reverse", e.v, e.u, line[::-1]))
        for direction, a, b, coords in ways:
            props = {"id": next_id, "startid": ids[a], "endid": ids[b], "cogmap_id": eid,
                     "direction": direction, "kind": e.kind, "corridor": e.corridor,
                     "length_m": _r(e.length_m), "min_clearance_m": _r(e.min_clearance_m),
                     "tags": sorted(e.tags)}
            props["metadata"] = _meta({k: v for k, v in props.items()
                                       if k not in ("id", "startid", "endid")})
            features.append({"type": "Feature", "properties": props,
                             "geometry": {"type": "LineString", "coordinates": coords}})
            next_id += 1
    return {"type": "FeatureCollection", "name": f"{model.name}_graph", "crs": NAV2_CRS,
            "cogmap": georeference(model), "features": features}


def dumps(doc: dict[str, Any]) -> str:
    """A GeoJSON FeatureCollection as text laid out as the Nav2 examples are: the header
    members first, then one feature a line (readable, and diffs show changed features)."""
    import json

    head = {k: v for k, v in doc.items() if k != "features"}
    parts = [f"  {json.dumps(k)}: {json.dumps(v, ensure_ascii=False)}" for k, v in head.items()]
    feats = [json.dumps(f, ensure_ascii=False, separators=(", ", ": "))
             for f in doc.get("features", [])]
    body = ",\n".join(parts + ['  "features": [\n' + ",\n".join(f"    {f}" for f in feats)
                                + "\n  ]"])
    return "{\n" + body + "\n}\n"


_GRAPHML_NS = "http://graphml.graphdrawing.org/xmlns"
_NODE_KEYS = (("kind", "string"), ("name", "string"), ("x_m", "double"), ("y_m", "double"),
              ("col_px", "double"), ("row_px", "double"), ("clearance_m", "double"),
              ("space", "string"), ("nav2_id", "int"))
_EDGE_KEYS = (("kind", "string"), ("corridor", "string"), ("length_m", "double"),
              ("min_clearance_m", "double"), ("tags", "string"), ("polyline_m", "string"))
_GRAPH_KEYS = (("plan", "string"), ("resolution", "double"), ("origin_x", "double"),
               ("origin_y", "double"), ("height_px", "int"))


def to_graphml(model: PlanModel) -> str:
    """The centre-line graph as GraphML (undirected), a UTF-8 XML string.

    Node ids are the cogmap node ids, with data ``kind``, ``name``, ``x_m``/``y_m`` (map
    metres), ``col_px``/``row_px`` (plan pixels), ``clearance_m``, ``space``, ``nav2_id``
    (the id in :func:`to_geojson`). Edge ids are the cogmap edge ids, with ``kind``,
    ``corridor``, ``length_m``, ``min_clearance_m``, ``tags`` (comma-separated) and
    ``polyline_m`` (``x,y`` pairs separated by spaces). A value that is not known is left out.
    """
    ET.register_namespace("", _GRAPHML_NS)
    root = ET.Element(f"{{{_GRAPHML_NS}}}graphml")
    for where, keys in (("graph", _GRAPH_KEYS), ("node", _NODE_KEYS), ("edge", _EDGE_KEYS)):
        for name, typ in keys:
            ET.SubElement(root, f"{{{_GRAPHML_NS}}}key", id=f"{where[0]}_{name}", attrib={
                "for": where, "attr.name": name, "attr.type": typ})
    graph = ET.SubElement(root, f"{{{_GRAPHML_NS}}}graph", id=model.name,
                          edgedefault="undirected")

    def data(parent, key, value):
        if value is None or value == "":
            return
        d = ET.SubElement(parent, f"{{{_GRAPHML_NS}}}data", key=key)
        d.text = repr(_r(value)) if isinstance(value, float) else str(value)

    s = model.scale
    for k, v in (("plan", model.name), ("resolution", float(s.m_per_px)),
                 ("origin_x", float(s.origin_m[0])), ("origin_y", float(s.origin_m[1])),
                 ("height_px", int(s.height_px))):
        data(graph, f"g_{k}", v)
    ids = node_ids(model)
    for nid, n in model.nodes.items():
        el = ET.SubElement(graph, f"{{{_GRAPHML_NS}}}node", id=nid)
        x, y = s.to_m(n.px)
        for k, v in (("kind", n.kind), ("name", n.name), ("x_m", float(x)), ("y_m", float(y)),
                     ("col_px", float(n.px[0])), ("row_px", float(n.px[1])),
                     ("clearance_m", float(n.clearance_m)), ("space", n.space),
                     ("nav2_id", ids[nid])):
            data(el, f"n_{k}", v)
    for eid, e in model.edges.items():
        el = ET.SubElement(graph, f"{{{_GRAPHML_NS}}}edge", id=eid, source=e.u, target=e.v)
        poly = " ".join(f"{a:g},{b:g}" for a, b in (_xy(model, p) for p in e.polyline_px))
        for k, v in (("kind", e.kind), ("corridor", e.corridor), ("length_m", float(e.length_m)),
                     ("min_clearance_m", float(e.min_clearance_m)),
                     ("tags", ",".join(sorted(e.tags))), ("polyline_m", poly)):
            data(el, f"e_{k}", v)
    ET.indent(root)
    return ET.tostring(root, encoding="unicode", xml_declaration=True) + "\n"


def label_image(model: PlanModel):
    """The plan's spaces as a ``uint16`` array of the plan's shape: 0 = no space, k = the
    space whose ``label`` is k (label values no space claims become 0)."""
    import numpy as np

    from kbs.errors import UserError

    if model.labels is None:
        raise UserError(f"plan {model.name!r} has no space labels; rebuild it with "
                        "`cogmap build` to segment its rooms")
    labels = np.asarray(model.labels)
    known = sorted(s.label for s in model.spaces.values())
    if known and known[-1] > 65535:
        raise UserError(f"plan {model.name!r} has space label {known[-1]}, more than a "
                        "16-bit PNG holds (65535)")
    keep = np.zeros(int(max(labels.max(initial=0), known[-1] if known else 0)) + 1, np.uint16)
    for k in known:
        if k > 0:
            keep[k] = k
    out = keep[np.clip(labels, 0, keep.size - 1)]
    out[labels <= 0] = 0
    return out


def rooms_label_png(model: PlanModel) -> bytes:
    """:func:`label_image` encoded as a 16-bit greyscale PNG (read it back with
    ``cv2.imread(path, cv2.IMREAD_UNCHANGED)``)."""
    import cv2

    ok, buf = cv2.imencode(".png", label_image(model))
    if not ok:
        raise OSError("OpenCV could not encode the label image as PNG")
    return buf.tobytes()


def rooms_geojson(model: PlanModel) -> dict[str, Any]:
    """The spaces as a GeoJSON FeatureCollection of ``Polygon``/``MultiPolygon`` features in
    map metres, properties ``id`` (the space's label, as in :func:`rooms_label_png`),
    ``space_id``, ``name``, ``kind`` (room, corridor), ``area_m2``, ``aliases``,
    ``label_point`` (metres). Outlines are traced from the label image (through the centres
    of a space's boundary pixels, holes included) or, without one, ``Space.polygon_px``.
    Exterior rings run counter-clockwise (RFC 7946)."""
    features = []
    rings_of = _outlines(model)
    for sid, sp in sorted(model.spaces.items(), key=lambda kv: kv[1].label):
        polys = rings_of.get(sp.label)
        if polys is None and sp.polygon_px:
            polys = [[list(sp.polygon_px)]]
        polys = [[_ring_m(model, ring, outer=(i == 0)) for i, ring in enumerate(p)]
                 for p in (polys or []) if len(p[0]) >= 3]
        geometry = (None if not polys else
                    {"type": "Polygon", "coordinates": polys[0]} if len(polys) == 1 else
                    {"type": "MultiPolygon", "coordinates": polys})
        features.append({"type": "Feature", "geometry": geometry, "properties": {
            "id": sp.label, "space_id": sid, "name": sp.name, "kind": sp.kind,
            "area_m2": _r(sp.area_m2), "aliases": list(sp.aliases),
            "label_point": _xy(model, sp.label_px)}})
    return {"type": "FeatureCollection", "name": f"{model.name}_rooms",
            "cogmap": georeference(model), "features": features}


def _outlines(model: PlanModel) -> dict[int, list[list[list[Point]]]]:
    """label -> polygons, each ``[outer ring, hole rings..]`` in plan pixels."""
    if model.labels is None:
        return {}
    import cv2
    import numpy as np

    from scipy import ndimage as ndi

    img = label_image(model)
    out: dict[int, list] = {}
    # one pass for every space's bounding box, then each traced in its own box
    for k, box in enumerate(ndi.find_objects(img.astype(np.int32)), start=1):
        if box is None:
            continue
        r0, c0 = box[0].start, box[1].start
        # a one-pixel margin so an outline along the box edge is still a closed contour
        mask = np.pad((img[box] == k).astype(np.uint8), 1)
        contours, hier = cv2.findContours(mask, cv2.RETR_CCOMP, cv2.CHAIN_APPROX_SIMPLE)
        if hier is None:
            continue

        def ring(c):
            return [(float(x + c0 - 1), float(y + r0 - 1)) for x, y in c[:, 0, :]]

        polys = []
        for i, c in enumerate(contours):
            if hier[0][i][3] != -1:
                continue  # a hole; collected with its parent
            rings = [ring(c)]
            child = hier[0][i][2]
            while child != -1:
                rings.append(ring(contours[child]))
                child = hier[0][child][0]
            polys.append(rings)
        out[int(k)] = polys
    return out


def _ring_m(model: PlanModel, ring: list[Point], outer: bool) -> list[list[float]]:
    pts = [_xy(model, p) for p in ring]
    if len(pts) < 3:
        pts = pts + pts[:1] * (3 - len(pts))
    area2 = sum(a[0] * b[1] - b[0] * a[1] for a, b in zip(pts, pts[1:] + pts[:1]))
    if (area2 < 0) == outer:  # outer rings counter-clockwise, holes clockwise
        pts.reverse()
    return pts + [pts[0]]


# ------------------------------------------------------------------------------------------
# Open-RMF navigation graph

#: Place tags that are Open-RMF vertex options of the same meaning (``is_<tag>: true``).
RMF_FLAGS = ("charger", "holding_point", "parking_spot", "passthrough_point")


def to_rmf_nav_graph(levels: list[PlanModel], building: str) -> dict[str, Any]:
    """The cognitive map of a building (its levels' models, lowest first; a plan on its own
    is one level) as an Open-RMF navigation graph, the YAML an RMF fleet adapter loads
    (``rmf_fleet_adapter`` ``parse_graph``): ``building_name`` and, per level, ``vertices``
    ``[x, y, {options}]`` in metres and ``lanes`` ``[from, to, {options}]`` (one a
    direction; indices are the level's vertices). A named place's vertex carries ``name``
    and its RMF flags (``is_charger`` ...); a lift's cabin vertex ``lift: <name>`` on every
    level it serves (RMF joins those itself), at the same metres on each; a lane through a
    named door ``door_name``. Coordinates: the map metres of the levels (one building frame,
    x right, y up). Lanes closed by nothing here: policies act when cogmap routes."""
    out_levels: dict[str, Any] = {}
    for model in levels:
        names = {e.node: e for e in model.entrances.values() if e.node and not e.link}
        index = {nid: i for i, nid in enumerate(model.nodes)}
        verts = []
        for nid, n in model.nodes.items():
            x, y = model.scale.to_m(n.px)
            opts: dict[str, Any] = {}
            place = names.get(nid)
            if place is not None:
                opts["name"] = place.name
                opts.update({f"is_{t}": True for t in sorted(place.tags) if t in RMF_FLAGS})
            if n.kind == "lift" and n.name:
                opts["lift"] = n.name
            verts.append([_r(x), _r(y), opts])
        door_of = {d.node: d for d in model.doors.values() if d.node and d.name}
        lanes = []
        for e in model.edges.values():
            if e.kind in ("lift", "stairs"):
                continue
            opts = {"speed_limit": 0.0}
            door = door_of.get(e.u) or door_of.get(e.v) if e.kind == "doorway" else None
            if door is not None:
                opts["door_name"] = door.name
            a, b = index[e.u], index[e.v]
            lanes += [[a, b, dict(opts)], [b, a, dict(opts)]]
        out_levels[model.level or model.name] = {"vertices": verts, "lanes": lanes}
    return {"building_name": building, "levels": out_levels}


def rmf_yaml(doc: dict[str, Any]) -> str:
    """The nav graph as YAML text, one vertex or lane a line as rmf_building_map_tools
    writes it (``- [x, y, {name: lobby}]``)."""
    import yaml

    class Flow(list):
        pass

    class Dumper(yaml.SafeDumper):
        pass

    Dumper.add_representer(Flow, lambda d, v: d.represent_sequence(
        "tag:yaml.org,2002:seq", v, flow_style=True))
    levels = {name: {k: [Flow(item) for item in items] for k, items in lv.items()}
              for name, lv in doc["levels"].items()}
    return yaml.dump(dict(doc, levels=levels), Dumper=Dumper, sort_keys=False,
                     allow_unicode=True, width=1000)
