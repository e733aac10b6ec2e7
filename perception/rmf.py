"""Open-RMF traffic-editor buildings (``*.building.yaml``): every level's geometry as a plan.

A building YAML describes each level in the pixels of that level's drawing
(``coordinate_system: reference_image``): vertices ``[col, row, z, name, {params}]``, walls and
doors as vertex pairs, floor polygons (the walkable area) and holes as vertex lists,
measurements (two vertices and their distance in metres: the scale), fiducials (named points
shared between levels: how one level's pixels map onto another's), named vertices (places, with
parameters such as ``is_charger``), lanes (a human-drawn navigation graph). Lifts are
building-wide: a cabin ``width`` x ``depth`` metres centred at ``(x, y)`` pixels of the
``reference_floor_name`` level, turned by ``yaw`` (radians, counter-clockwise in map metres),
with doors in the cabin's own metres and the levels each door opens on.

:func:`read_building` validates the file into :class:`Building`; :func:`level_plan` turns one
level into what perception reads: an occupancy raster drawn from the YAML's geometry (the
drawing is evidence only where the YAML has no floors and no walls for that level, and the
witness each YAML door is checked against: :func:`door_on_drawing`) and
:class:`~perception.loading.Annotations` (scale, doors with names and types, named places with
their parameters as tags, the lift landings). Coordinates: pixels ``(col, row)`` of the level's
drawing, origin top-left; metres as everywhere (x right, y up). Format notes:
``docs/plan-formats.md``.
"""

from __future__ import annotations

import cmath
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from perception.errors import PlanError
from perception.loading import Annotations, DoorNote, EntranceNote, _yaml_load, image_size

__all__ = ["Building", "Level", "Lift", "LiftStop", "Place", "Wall", "read_building",
           "level_plan", "add_lift_cabins", "DEFAULT_WALL_THICKNESS_M", "LANDING_OFFSET_M",
           "DrawnDoor", "door_on_drawing", "drawn_walls", "drawn_doors", "door_notes",
           "NOT_DRAWN_TAG"]

Point = tuple[float, float]

#: traffic-editor walls carry no thickness; its Gazebo walls are 0.1 m thick.
DEFAULT_WALL_THICKNESS_M = 0.1
#: A lift landing (where one waits and steps in) lies this far outside the cabin door:
#: about one step, clear of the door leaf, inside the hall.
LANDING_OFFSET_M = 0.6
#: Margin around a level's geometry when it has no drawing to give the canvas.
CANVAS_MARGIN_M = 2.0
#: Vertex parameters that become a place's tags (``is_charger`` -> ``charger``).
PLACE_FLAGS = ("is_charger", "is_holding_point", "is_parking_spot", "is_cleaning_zone",
               "is_passthrough_point", "pickup_dispenser", "dropoff_ingestor")
#: Guard against a YAML listing absurd numbers of items (hostile or broken input).
MAX_ITEMS = 200_000


@dataclass(frozen=True)
class Place:
    """A named vertex: ``name``, position ``px`` on its level, ``tags`` from its params."""

    name: str
    px: Point
    tags: frozenset[str] = frozenset()


@dataclass(frozen=True)
class Wall:
    """A wall from ``a_px`` to ``b_px`` (its centre line) of ``thickness_m``."""

    a_px: Point
    b_px: Point
    thickness_m: float = DEFAULT_WALL_THICKNESS_M


@dataclass(frozen=True)
class RmfDoor:
    """A door between vertices ``a_px`` and ``b_px``; ``kind`` hinged, double_hinged,
    sliding, double_sliding (traffic-editor's ``type``)."""

    name: str
    a_px: Point
    b_px: Point
    kind: str


@dataclass(frozen=True)
class LiftStop:
    """Where a lift opens on one level: the cabin outline ``cabin_px`` (4 corners), its door
    centre ``door_px`` and width, and the landing ``landing_px`` just outside the door."""

    level: str
    cabin_px: tuple[Point, Point, Point, Point]
    door_name: str
    door_px: Point
    door_width_m: float
    landing_px: Point


@dataclass(frozen=True)
class Lift:
    """A lift: its name, the levels it serves (lowest first) and where it opens on each."""

    name: str
    stops: tuple[LiftStop, ...]

    @property
    def levels(self) -> tuple[str, ...]:
        return tuple(s.level for s in self.stops)


@dataclass
class Level:
    """One level: ``elevation_m``, its drawing (a path or None), scale ``m_per_px``, the
    canvas ``shape`` (rows, cols) and its geometry in that canvas's pixels."""

    name: str
    elevation_m: float
    drawing: str | None
    m_per_px: float | None
    shape: tuple[int, int] | None = None
    walls: list[Wall] = field(default_factory=list)
    floors: list[tuple[Point, ...]] = field(default_factory=list)
    holes: list[tuple[Point, ...]] = field(default_factory=list)
    doors: list[RmfDoor] = field(default_factory=list)
    places: list[Place] = field(default_factory=list)
    lanes: list[tuple[Point, Point, bool]] = field(default_factory=list)
    lane_names: list[tuple[str | None, str | None]] = field(default_factory=list)
    fiducials: dict[str, Point] = field(default_factory=dict)


@dataclass
class Building:
    """A building: ``levels`` in order of elevation (lowest first) and its ``lifts``."""

    name: str
    source: str
    levels: dict[str, Level]
    lifts: dict[str, Lift]

    def lifts_at(self, level: str) -> list[tuple[Lift, LiftStop]]:
        return [(lift, s) for lift in self.lifts.values() for s in lift.stops if s.level == level]

    def origin_m(self, level: str) -> tuple[float, float]:
        """The map origin (metres, ROS convention) that puts ``level``'s pixels into the
        building's frame: the lowest level's map frame, the levels aligned by their shared
        fiducials (translation and scale; a rotated level is aligned at its fiducials'
        centre only). So a lift's cabin has the same metres on every level."""
        ref = next(iter(self.levels.values()))
        lv = self.levels[level]
        a, b = _similarity(ref.fiducials, lv.fiducials)     # z_level = a z_ref + b
        # the reference-level pixel under this level's pixel (0, 0), and the scales
        z0 = -b / a
        mpp = ref.m_per_px
        rows_ref = ref.shape[0]
        # x = ox + (col + 0.5) * mpp_level ~ (col_ref + 0.5) * mpp; y likewise, rows down
        ox = (z0.real + 0.5) * mpp - 0.5 * lv.m_per_px
        oy = (rows_ref - z0.imag - 0.5) * mpp - (lv.shape[0] - 0.5) * lv.m_per_px
        return (float(ox), float(oy))


# ------------------------------------------------------------------------------ reading

def _param(v: Any) -> Any:
    """traffic-editor stores parameters as ``[type, value]``."""
    return v[1] if isinstance(v, (list, tuple)) and len(v) == 2 else v


def _finite(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


class _Reader:
    """Validates one building YAML, naming the level and key of every problem."""

    def __init__(self, path: Path):
        self.path = path

    def fail(self, where: str, problem: str, fix: str) -> PlanError:
        return PlanError(self.path, f"{where}: {problem}", fix)

    def items(self, lv: dict, key: str, where: str) -> list:
        v = lv.get(key)
        if v is None:
            return []
        if not isinstance(v, list):
            raise self.fail(where, f"'{key}' must be a list, got {type(v).__name__}",
                            f"write '{key}:' as a list (or leave it out)")
        if len(v) > MAX_ITEMS:
            raise self.fail(where, f"'{key}' lists {len(v)} items (at most {MAX_ITEMS})",
                            "split the building or check the file")
        return v

    def vertices(self, lv: dict, where: str) -> list[tuple[float, float, str, dict]]:
        out = []
        for i, v in enumerate(self.items(lv, "vertices", where)):
            if not isinstance(v, (list, tuple)) or len(v) < 2 or not (_finite(v[0]) and _finite(v[1])):
                raise self.fail(where, f"vertices[{i}] must be [col, row, ...] numbers, got {v!r:.60}",
                                "fix the vertex")
            name = v[3] if len(v) > 3 and isinstance(v[3], str) else ""
            params = v[4] if len(v) > 4 and isinstance(v[4], dict) else {}
            out.append((float(v[0]), float(v[1]), name.strip(), params))
        return out

    def pair(self, item: Any, verts: list, where: str, what: str) -> tuple[Point, Point, dict]:
        if not isinstance(item, (list, tuple)) or len(item) < 2:
            raise self.fail(where, f"{what} must be [vertex, vertex, {{params}}], got {item!r:.60}",
                            f"fix the {what}")
        pts = []
        for k in item[:2]:
            if isinstance(k, bool) or not isinstance(k, int) or not 0 <= k < len(verts):
                raise self.fail(where, f"{what} refers to vertex {k!r}, which does not exist "
                                f"(the level has {len(verts)})", "fix the vertex index")
            pts.append((verts[k][0], verts[k][1]))
        params = item[2] if len(item) > 2 and isinstance(item[2], dict) else {}
        return pts[0], pts[1], params

    def polygon(self, item: Any, verts: list, where: str, what: str) -> tuple[Point, ...]:
        ids = item.get("vertices") if isinstance(item, dict) else None
        if not isinstance(ids, list) or len(ids) < 3:
            raise self.fail(where, f"{what} needs 'vertices': a list of at least 3 vertex indices",
                            f"fix the {what}")
        out = []
        for k in ids:
            if isinstance(k, bool) or not isinstance(k, int) or not 0 <= k < len(verts):
                raise self.fail(where, f"{what} refers to vertex {k!r}, which does not exist",
                                "fix the vertex index")
            out.append((verts[k][0], verts[k][1]))
        return tuple(out)


def read_building(path: str | os.PathLike) -> Building:
    """Read and validate an Open-RMF ``*.building.yaml``. Every level keeps its name and
    elevation; levels come lowest first. Raises :class:`PlanError` naming the level and key
    of any problem (a level with neither a drawing nor any geometry, a vertex index that does
    not exist, a lift serving an unknown level, ...)."""
    p = Path(path)
    doc = _yaml_load(p)
    rd = _Reader(p)
    if not isinstance(doc, dict) or not isinstance(doc.get("levels"), dict) or not doc["levels"]:
        raise PlanError(p, "has no 'levels' mapping", "give an Open-RMF traffic-editor building YAML")
    if len(doc["levels"]) > 500:
        raise PlanError(p, f"has {len(doc['levels'])} levels (at most 500)", "check the file")
    name = doc.get("name")
    name = name.strip() if isinstance(name, str) and name.strip() else p.name.split(".")[0]
    system = doc.get("coordinate_system") or "reference_image"
    if system == "web_mercator":
        raise PlanError(p, "uses coordinate_system web_mercator (geographic coordinates)",
                        "save the building with reference_image or cartesian_meters coordinates")
    if system not in ("reference_image", "legacy", "cartesian_meters"):
        raise PlanError(p, f"coordinate_system {system!r} is not one cogmap knows",
                        "use reference_image (drawing pixels) or cartesian_meters")
    if system == "cartesian_meters":
        doc = _metres_to_canvas(rd, doc)
    levels: dict[str, Level] = {}
    for lname, lv in doc["levels"].items():
        lname = str(lname)
        where = f"level {lname}"
        if not isinstance(lv, dict):
            raise rd.fail(where, "must be a mapping (vertices, walls, floors, doors, ...)",
                          "fix the level")
        levels[lname] = _read_level(rd, p, lname, lv)
    order = sorted(levels, key=lambda k: (levels[k].elevation_m, list(levels).index(k)))
    levels = {k: levels[k] for k in order}
    _shared_scale(rd, levels)
    _align_scales(levels)
    lifts = _read_lifts(rd, doc.get("lifts"), levels)
    return Building(name=name, source=str(p), levels=levels, lifts=lifts)


#: The canvas resolution of a building given in metres (``coordinate_system:
#: cartesian_meters``): 5 cm, the resolution of the occupancy maps cogmap is tuned on.
METRES_CANVAS_M_PER_PX = 0.05


def _metres_to_canvas(rd: _Reader, doc: dict) -> dict:
    """A ``cartesian_meters`` building (vertices and lifts in metres, y up) as a
    ``reference_image`` one on a canvas of :data:`METRES_CANVAS_M_PER_PX`, with a
    measurement giving that scale and no drawings (their placement in metres is the
    editor's, not the file's)."""
    import copy

    doc = copy.deepcopy(doc)
    xs, ys = [], []
    for lv in doc["levels"].values():
        for v in (lv.get("vertices") or []) if isinstance(lv, dict) else []:
            if isinstance(v, list) and len(v) >= 2 and _finite(v[0]) and _finite(v[1]):
                xs.append(float(v[0]))
                ys.append(float(v[1]))
    for lf in (doc.get("lifts") or {}).values() if isinstance(doc.get("lifts"), dict) else []:
        if isinstance(lf, dict) and _finite(lf.get("x")) and _finite(lf.get("y")):
            xs.append(float(lf["x"]))
            ys.append(float(lf["y"]))
    if not xs:
        raise rd.fail("every level", "has no vertices", "add the levels' vertices")
    mpp, margin = METRES_CANVAS_M_PER_PX, CANVAS_MARGIN_M
    x0, y1 = min(xs) - margin, max(ys) + margin

    def to_px(x: float, y: float) -> tuple[float, float]:
        return ((x - x0) / mpp, (y1 - y) / mpp)

    for lv in doc["levels"].values():
        if not isinstance(lv, dict):
            continue
        verts = lv.get("vertices") or []
        for v in verts:
            if isinstance(v, list) and len(v) >= 2 and _finite(v[0]) and _finite(v[1]):
                v[0], v[1] = to_px(float(v[0]), float(v[1]))
        for f in lv.get("fiducials") or []:
            if isinstance(f, list) and len(f) >= 2 and _finite(f[0]) and _finite(f[1]):
                f[0], f[1] = to_px(float(f[0]), float(f[1]))
        lv.pop("drawing", None)
        lv.pop("fiducials", None)         # one frame already: the metres
        n = len(verts)
        verts += [[0.0, 0.0, 0, ""], [1.0 / mpp, 0.0, 0, ""]]
        lv["measurements"] = [[n, n + 1, {"distance": [3, 1.0]}]]
    for lf in (doc.get("lifts") or {}).values() if isinstance(doc.get("lifts"), dict) else []:
        if isinstance(lf, dict) and _finite(lf.get("x")) and _finite(lf.get("y")):
            lf["x"], lf["y"] = to_px(float(lf["x"]), float(lf["y"]))
    return doc


def _read_level(rd: _Reader, p: Path, lname: str, lv: dict) -> Level:
    where = f"level {lname}"
    elev = lv.get("elevation", 0.0)
    if elev is None:
        elev = 0.0
    if not _finite(elev) or abs(elev) > 10_000:
        raise rd.fail(where, f"elevation must be a number of metres, got {elev!r:.40}", "fix 'elevation'")
    drawing = lv.get("drawing")
    fname = drawing.get("filename") if isinstance(drawing, dict) else None
    if fname is not None and not isinstance(fname, str):
        raise rd.fail(where, f"drawing.filename must be a file name, got {fname!r:.40}", "fix 'drawing'")
    img = None
    if fname:
        img = fname if os.path.isabs(fname) else str(p.parent / fname)
    verts = rd.vertices(lv, where)
    level = Level(name=lname, elevation_m=float(elev), drawing=img, m_per_px=None)
    scales = []
    for m in rd.items(lv, "measurements", where):
        a, b, params = rd.pair(m, verts, where, "a measurement")
        d = _param(params.get("distance"))
        px = math.dist(a, b)
        if not _finite(d) or d <= 0 or px <= 0:
            raise rd.fail(where, f"a measurement needs two distinct vertices and a distance > 0 "
                          f"metres, got {d!r:.30}", "fix the measurement")
        scales.append(float(d) / px)
    if scales:
        level.m_per_px = float(np.median(scales))
        if not 1e-5 <= level.m_per_px <= 100:
            raise rd.fail(where, f"its measurements give {level.m_per_px:g} m per pixel",
                          "check the measurement's distance (metres) and vertices")
    for w in rd.items(lv, "walls", where):
        a, b, params = rd.pair(w, verts, where, "a wall")
        t = _param(params.get("thickness", DEFAULT_WALL_THICKNESS_M))
        t = float(t) if _finite(t) and 0 < t <= 5 else DEFAULT_WALL_THICKNESS_M
        if a != b:
            level.walls.append(Wall(a, b, t))
    level.floors = [rd.polygon(f, verts, where, "a floor") for f in rd.items(lv, "floors", where)]
    level.holes = [rd.polygon(f, verts, where, "a hole") for f in rd.items(lv, "holes", where)]
    for i, d in enumerate(rd.items(lv, "doors", where)):
        a, b, params = rd.pair(d, verts, where, "a door")
        dname = _param(params.get("name"))
        kind = _param(params.get("type"))
        level.doors.append(RmfDoor(str(dname).strip() if dname not in (None, "") else f"{lname} door {i + 1}",
                                   a, b, str(kind) if kind else "hinged"))
    for col, row, vname, params in verts:
        if vname:
            tags = {f[3:] if f.startswith("is_") else f for f in PLACE_FLAGS if _param(params.get(f)) is True}
            if _param(params.get("spawn_robot_type")):
                tags.add("spawn")
            level.places.append(Place(vname, (col, row), frozenset(tags)))
    for i, ln in enumerate(rd.items(lv, "lanes", where)):
        a, b, params = rd.pair(ln, verts, where, "a lane")
        bi = _param(params.get("bidirectional"))
        level.lanes.append((a, b, bool(bi) if bi is not None else True))
        ia, ib = ln[0], ln[1]
        level.lane_names.append((verts[ia][2] or None, verts[ib][2] or None))
    for i, f in enumerate(rd.items(lv, "fiducials", where)):
        if isinstance(f, (list, tuple)) and len(f) >= 3 and _finite(f[0]) and _finite(f[1]) \
                and isinstance(f[2], str) and f[2]:
            level.fiducials[f[2]] = (float(f[0]), float(f[1]))
    has_geometry = bool(level.floors or level.walls)
    if img is None and not has_geometry:
        raise rd.fail(where, "has neither a drawing nor walls or floors",
                      "add the level's drawing, or walls and floors, or remove the level")
    if img is not None:
        if not os.path.isfile(img):
            if not has_geometry:
                raise PlanError(img, f"the drawing of level {lname} of {p} does not exist",
                                "fix the level's drawing.filename")
            img = level.drawing = None
        else:
            w, h = image_size(img)
            level.shape = (h, w)
    if level.shape is None:
        pts = [q for wl in level.walls for q in (wl.a_px, wl.b_px)] + [q for f in level.floors for q in f]
        if level.m_per_px is None:
            level.shape = None  # decided once the building's scale is known (_shared_scale)
        level._bounds = (max(q[0] for q in pts), max(q[1] for q in pts))  # type: ignore[attr-defined]
    return level


def _shared_scale(rd: _Reader, levels: dict[str, Level]) -> None:
    """A level without a measurement takes the scale of one that has one, mapped through
    their fiducials (same scale if they share none); none at all is an error."""
    known = [lv for lv in levels.values() if lv.m_per_px]
    if not known:
        raise rd.fail("every level", "no measurement gives the scale",
                      "add a measurement (two vertices and their distance in metres) to a level")
    for lv in levels.values():
        if lv.m_per_px is None:
            ref = known[0]
            a, _ = _similarity(ref.fiducials, lv.fiducials)
            lv.m_per_px = ref.m_per_px / abs(a)
        if lv.shape is None:
            bx, by = getattr(lv, "_bounds", (0.0, 0.0))
            margin = CANVAS_MARGIN_M / lv.m_per_px
            lv.shape = (int(math.ceil(by + margin)), int(math.ceil(bx + margin)))
            if lv.shape[0] * lv.shape[1] > 400_000_000:
                raise rd.fail(f"level {lv.name}", f"its geometry spans {lv.shape[1]} x "
                              f"{lv.shape[0]} pixels", "check the vertices and the measurement")


def _align_scales(levels: dict[str, Level]) -> None:
    """A level that shares two or more fiducials with the lowest level takes the scale they
    imply (the lowest level's over their ratio): its own measurement may differ by a few
    tenths of a percent, enough to put a lift 0.2 m apart on two levels, and one building
    needs one frame (a lift's cabin at the same metres on every level)."""
    ref = next(iter(levels.values()))
    for lv in list(levels.values())[1:]:
        if len(set(ref.fiducials) & set(lv.fiducials)) >= 2:
            a, _ = _similarity(ref.fiducials, lv.fiducials)
            lv.m_per_px = ref.m_per_px / abs(a)


def _similarity(src: dict[str, Point], dst: dict[str, Point]) -> tuple[complex, complex]:
    """``(a, b)`` with ``z_dst = a * z_src + b`` (pixels as complex ``col + i row``): the
    least-squares similarity through the fiducials both levels name; identity when they
    share fewer than two."""
    common = sorted(set(src) & set(dst))
    if len(common) < 2:
        return 1 + 0j, 0j
    zs = np.array([complex(*src[k]) for k in common])
    zd = np.array([complex(*dst[k]) for k in common])
    ms, md = zs.mean(), zd.mean()
    a = complex(np.vdot(zs - ms, zd - md) / np.vdot(zs - ms, zs - ms))
    if not math.isfinite(abs(a)) or abs(a) < 1e-6:
        return 1 + 0j, 0j
    return a, md - a * ms


def _read_lifts(rd: _Reader, doc: Any, levels: dict[str, Level]) -> dict[str, Lift]:
    if doc is None:
        return {}
    if not isinstance(doc, dict):
        raise rd.fail("lifts", "must be a mapping of lift names", "fix 'lifts'")
    out: dict[str, Lift] = {}
    for lname, lf in doc.items():
        where = f"lift {lname}"
        if not isinstance(lf, dict):
            raise rd.fail(where, "must be a mapping (x, y, width, depth, doors, level_doors)", "fix the lift")
        ref = str(lf.get("reference_floor_name") or next(iter(levels)))
        if ref not in levels:
            raise rd.fail(where, f"reference_floor_name {ref!r} is not a level "
                          f"(levels: {', '.join(levels)})", "fix reference_floor_name")
        vals = {}
        for key, default in (("x", None), ("y", None), ("yaw", 0.0), ("width", None), ("depth", None)):
            v = lf.get(key, default)
            if not _finite(v) or key in ("width", "depth") and not 0 < v <= 100:
                raise rd.fail(where, f"'{key}' must be a number{' of metres > 0' if key in ('width', 'depth') else ''}, "
                              f"got {v!r:.30}", f"fix '{key}'")
            vals[key] = float(v)
        doors = lf.get("doors") or {}
        level_doors = lf.get("level_doors") or {}
        if not isinstance(doors, dict) or not isinstance(level_doors, dict):
            raise rd.fail(where, "'doors' and 'level_doors' must be mappings", "fix the lift's doors")
        refl = levels[ref]
        stops = []
        for level in levels.values():
            names = level_doors.get(level.name)
            if not names:
                continue
            if not isinstance(names, list):
                raise rd.fail(where, f"level_doors.{level.name} must be a list of door names", "fix level_doors")
            a, b = _similarity(refl.fiducials, level.fiducials)
            for dn in names:
                d = doors.get(dn) if isinstance(dn, (str, int)) else None
                if not isinstance(d, dict) or not all(_finite(d.get(k)) for k in ("x", "y")):
                    raise rd.fail(where, f"door {dn!r} of level {level.name} is not among its doors "
                                  "or lacks x, y", "fix the lift's doors")
                dw = d.get("width", 1.0)
                stops.append(_lift_stop(level, refl.m_per_px, a, b, vals, str(dn), (float(d["x"]), float(d["y"])),
                                        float(dw) if _finite(dw) and dw > 0 else 1.0))
                break  # one stop a level (a lift with two doors on a level: the first)
        if len(stops) >= 2:
            out[str(lname)] = Lift(str(lname), tuple(stops))
    return out


def _lift_stop(level: Level, ref_mpp: float, a: complex, b: complex, v: dict, door: str,
               door_m: Point, door_w: float) -> LiftStop:
    """The lift's outline, door and landing on ``level``: cabin metres (x along width,
    y along depth, y up) -> reference-level pixels -> this level's pixels."""
    cy, sy = math.cos(v["yaw"]), math.sin(v["yaw"])

    def px(lx: float, ly: float) -> Point:
        mx, my = lx * cy - ly * sy, lx * sy + ly * cy
        z = a * complex(v["x"] + mx / ref_mpp, v["y"] - my / ref_mpp) + b
        return (z.real, z.imag)

    hw, hd = v["width"] / 2, v["depth"] / 2
    cabin = (px(-hw, -hd), px(hw, -hd), px(hw, hd), px(-hw, hd))
    dx, dy = door_m
    n = math.hypot(dx, dy) or 1.0
    # the door lies on the cabin wall its offset points to; the landing one step beyond
    scale = max(abs(dx) / hw if hw else 0, abs(dy) / hd if hd else 0, 1e-9)
    on_wall = (dx / scale, dy / scale)
    out = LANDING_OFFSET_M
    landing = px(on_wall[0] + dx / n * out, on_wall[1] + dy / n * out)
    return LiftStop(level.name, cabin, door, px(*on_wall), door_w, landing)


# ------------------------------------------------------------------- doors on the drawing

#: The tag of a door the YAML declares where its level's drawing shows closed wall: the
#: door is kept (the people who annotated the building said so, and robots drive through
#: it), and answers can say it is declared, not drawn (``rules/doors.toml``'s
#: ``ignore_tags`` can leave such doors out of a door count).
NOT_DRAWN_TAG = "not drawn"
#: A wall is told from the other strokes a drawing draws at a door (door leaves, swing arcs,
#: sliding panels, text: 1-2 px, a few centimetres at the scales buildings are drawn at) by
#: its thickness: the drawing's dark ink opened by a square this wide (metres). A drawing
#: whose walls are thinner is not judged (every door reads "unknown").
DRAWN_WALL_MIN_M = 0.12
#: How far either side of a door's line its wall is looked for on the drawing: the YAML's
#: walls lie up to 0.35 m off the drawn ones on the hotel (its L1 store), and the thickest
#: drawn walls are 0.6 m, half of which lies beyond the line.
DOOR_ACROSS_M = 0.5
#: A drawn opening whose centre lies within this of the YAML door's is that door as drawn:
#: a few pixels of drawing (4-5 px on the hotel, whose YAML doors lie up to 0.16 m off the
#: drawn openings), not worth moving the door.
SNAP_MIN_M = 0.25
#: A drawn opening is at least this wide (metres) and at least half the declared width:
#: the narrowest door cogmap detects is 0.6 m; a door may be drawn a little narrower than
#: its leaves' span in the YAML.
OPENING_MIN_M = 0.4


@dataclass(frozen=True)
class DrawnDoor:
    """What a level's drawing shows at a YAML door: ``status`` is ``drawn`` (an opening
    at the declared place), ``offset`` (the opening lies ``shift_m`` along the door's wall,
    centred at ``drawn_px``), ``not drawn`` (closed wall across the door and a door width
    either side) or ``unknown`` (no wall drawn thick enough near the door to judge).
    ``closed_share``: the part of the declared door's width the drawn wall closes.
    Pixels ``(col, row)`` of the drawing."""

    name: str
    status: str
    declared_px: Point
    drawn_px: Point | None
    shift_m: float
    width_m: float
    closed_share: float


def drawn_walls(gray: np.ndarray, m_per_px: float) -> np.ndarray:
    """The walls of a drawing (``gray``: uint8 rows x cols, ink dark, paper 255): its dark
    ink (< 128) opened by a square :data:`DRAWN_WALL_MIN_M` across (at least 3 px), so that
    door leaves, swing arcs, sliding panels and text drop out. bool, rows x cols."""
    import cv2

    k = max(3, int(round(DRAWN_WALL_MIN_M / m_per_px)))
    ink = (gray < 128).view(np.uint8)
    return cv2.morphologyEx(ink, cv2.MORPH_OPEN, np.ones((k, k), np.uint8)) > 0


def door_on_drawing(walls: np.ndarray, a_px: Point, b_px: Point, m_per_px: float,
                    name: str = "") -> DrawnDoor:
    """Judge the YAML door from ``a_px`` to ``b_px`` (drawing pixels ``(col, row)``)
    against ``walls`` (bool rows x cols, :func:`drawn_walls`). Along the door's line, from
    a door width before ``a_px`` to a door width past ``b_px``, every half pixel: is there
    wall within :data:`DOOR_ACROSS_M` either side of the line? The openings are the runs
    with none, bounded by wall on both sides, at least :data:`OPENING_MIN_M` and half the
    door's width long. The nearest opening whose centre lies within a door width of the
    declared centre is the door as drawn (``drawn`` within :data:`SNAP_MIN_M`, else
    ``offset``); none, and the declared width mostly closed: ``drawn shut`` when openings
    of :data:`OPENING_MIN_M` end within half a door width of both its ends, else ``not
    drawn``; no wall near at all, or the door open but not bounded by wall: ``unknown``."""
    a, b = np.asarray(a_px, float), np.asarray(b_px, float)
    w_px = float(np.hypot(*(b - a)))
    c = (a + b) / 2
    width_m = w_px * m_per_px
    if w_px < 1.0:
        return DrawnDoor(name, "unknown", (float(c[0]), float(c[1])), None, 0.0, width_m, 0.0)
    u = (b - a) / w_px
    nrm = np.array([-u[1], u[0]])
    half = w_px / 2 + w_px                     # a door width either side of the door
    s = np.arange(-half, half + 1e-9, 0.5)
    h = DOOR_ACROSS_M / m_per_px
    d = np.arange(-h, h + 1e-9, 0.5)
    pts = c[None, None, :] + s[:, None, None] * u + d[None, :, None] * nrm
    cols = np.rint(pts[..., 0]).astype(np.int64)
    rows = np.rint(pts[..., 1]).astype(np.int64)
    inside = (rows >= 0) & (rows < walls.shape[0]) & (cols >= 0) & (cols < walls.shape[1])
    hit = np.zeros(cols.shape, bool)
    hit[inside] = walls[rows[inside], cols[inside]]
    blocked = hit.any(axis=1)
    own = np.abs(s) <= w_px / 2
    closed = float(blocked[own].mean()) if own.any() else 0.0
    declared = (float(c[0]), float(c[1]))
    if not blocked.any():
        return DrawnDoor(name, "unknown", declared, None, 0.0, width_m, closed)
    # the open runs bounded by wall on both sides
    runs, i = [], 0
    while i < s.size:
        if blocked[i]:
            i += 1
            continue
        j = i
        while j + 1 < s.size and not blocked[j + 1]:
            j += 1
        if i > 0 and j < s.size - 1:
            runs.append((s[i], s[j]))
        i = j + 1
    need = max(OPENING_MIN_M / m_per_px, w_px / 2)
    cand = [((s0 + s1) / 2, s1 - s0) for s0, s1 in runs
            if s1 - s0 + 0.5 >= need and abs((s0 + s1) / 2) <= w_px]
    if cand:
        mid, _ = min(cand, key=lambda x: abs(x[0]))
        at = c + mid * u
        shift = abs(mid) * m_per_px
        return DrawnDoor(name, "drawn" if shift <= SNAP_MIN_M else "offset", declared,
                         (float(at[0]), float(at[1])), shift, width_m, closed)
    if closed < 0.5:                         # open, but not bounded as a door: say nothing
        return DrawnDoor(name, "unknown", declared, None, 0.0, width_m, closed)
    # a door drawn shut: its leaves across the opening (as thick as the wall: a sliding
    # door's panels), the wall broken beside both its ends (the pockets the leaves slide
    # into, drawn as outlines): an opening of at least OPENING_MIN_M ending within half a
    # door width of each end of the declared door
    short = OPENING_MIN_M / m_per_px
    west = any(s1 - s0 + 0.5 >= short and -w_px <= s1 < 0 for s0, s1 in runs)
    east = any(s1 - s0 + 0.5 >= short and 0 < s0 <= w_px for s0, s1 in runs)
    if west and east:
        return DrawnDoor(name, "drawn shut", declared, declared, 0.0, width_m, closed)
    return DrawnDoor(name, "not drawn", declared, None, 0.0, width_m, closed)


def drawn_doors(building: "Building", level: str) -> list[DrawnDoor]:
    """Every YAML door of ``level`` judged against the level's drawing
    (:func:`door_on_drawing`); empty when the level has no drawing or the drawing is not on
    the level's canvas (another size)."""
    from perception.drawing import drawing_gray
    from perception.loading import read_image

    lv = building.levels[level]
    if lv.drawing is None or not lv.doors:
        return []
    gray = drawing_gray(read_image(lv.drawing))
    if lv.shape is not None and gray.shape[:2] != tuple(lv.shape):
        return []
    walls = drawn_walls(gray, lv.m_per_px)
    return [door_on_drawing(walls, d.a_px, d.b_px, lv.m_per_px, d.name) for d in lv.doors]


def door_notes(building: "Building", level: str, checks: list[DrawnDoor] | None = None) -> list[str]:
    """One line per door of ``level`` where the drawing disagrees with the YAML: which door,
    where, what the drawing shows, and what cogmap did (as :func:`level_plan` does it).
    ``checks``: :func:`drawn_doors` of the level, when already known."""
    if checks is None:
        checks = drawn_doors(building, level)
    geometry = bool(building.levels[level].floors)
    out = []
    for k in checks:
        at = f"({k.declared_px[0]:.0f}, {k.declared_px[1]:.0f}) px"
        if k.status == "not drawn":
            out.append(f"level {level}: door {k.name} at {at}: the drawing shows closed wall there "
                       f"({100 * k.closed_share:.0f} % of its {k.width_m:.2f} m, no opening within a "
                       f"door width); kept as the YAML declares it, tagged '{NOT_DRAWN_TAG}'")
        elif k.status == "offset":
            out.append(f"level {level}: door {k.name} at {at}: drawn {k.shift_m:.2f} m along its wall, "
                       f"at ({k.drawn_px[0]:.0f}, {k.drawn_px[1]:.0f}) px; "
                       + ("kept where the YAML's walls leave its opening (the YAML's floors are "
                          "what is walked)" if geometry else "placed at the drawn opening"))
    return out


# ------------------------------------------------------------------------------ one level

def level_plan(building: Building, level: str) -> tuple[np.ndarray, Annotations, str | None]:
    """``(image, annotations, style)`` for perceiving ``level``.

    With floors in the YAML the image is an occupancy raster of the level's canvas: free
    (255) inside the floors, walls drawn at their thickness, holes and lift cabins not free
    (0); style ``occupancy``. With walls but no floors: the drawing (when there is one) with
    the walls drawn into it in black, style as detected; without a drawing the inside of the
    walls is free. With neither: the drawing as it is. The annotations carry the scale, the
    doors (name, width, type as a tag; the YAML often models only some doors, so doorways
    are still detected), the named places (params as tags) and one ``lift`` place per lift
    landing. Each door is judged against the level's drawing (:func:`drawn_doors`): one
    drawn closed is tagged :data:`NOT_DRAWN_TAG`; where the drawing is what is perceived
    (no floors) one drawn off its place is put at the drawn opening and one drawn closed is
    cut through the drawn wall (:func:`_cut_door`)."""
    import cv2

    from perception.loading import read_image, to_gray

    if level not in building.levels:
        raise PlanError(building.source, f"has no level {level!r} (levels: {', '.join(building.levels)})",
                        "name one of its levels")
    lv = building.levels[level]
    mpp = lv.m_per_px
    rows, cols = lv.shape
    style: str | None = "occupancy"
    s = 16  # sub-pixel precision of OpenCV's drawing (4 fractional bits)

    def poly(pts) -> np.ndarray:
        return np.round(np.asarray(pts, float) * s).astype(np.int32).reshape(-1, 1, 2)

    if lv.floors:
        img = np.zeros((rows, cols), np.uint8)
        cv2.fillPoly(img, [poly(f) for f in lv.floors], 255, cv2.LINE_8, 4)
    elif lv.drawing is not None:
        img = to_gray(read_image(lv.drawing)).copy()
        style = None
    else:
        img = np.full((rows, cols), 255, np.uint8)
    for wl in lv.walls:
        t = max(1, int(round(wl.thickness_m / mpp)))
        cv2.line(img, tuple(int(round(c * s)) for c in wl.a_px), tuple(int(round(c * s)) for c in wl.b_px),
                 0, t, cv2.LINE_8, 4)
    if lv.holes:
        cv2.fillPoly(img, [poly(h) for h in lv.holes], 0, cv2.LINE_8, 4)
    stops = building.lifts_at(level)
    if stops:
        cv2.fillPoly(img, [poly(st.cabin_px) for _, st in stops], 0, cv2.LINE_8, 4)
    if not lv.floors and lv.drawing is None:
        # walls only: what the walls enclose is the level; the outside stays out
        outside = np.zeros((rows + 2, cols + 2), np.uint8)
        walls = (img == 0).astype(np.uint8)
        free = img.copy()
        cv2.floodFill(free, outside, (0, 0), 0)
        img = np.where(walls.astype(bool), 0, free).astype(np.uint8)
    ann = Annotations(source=building.source, m_per_px=mpp, doors_complete=False, style=style,
                      image=lv.drawing)
    # the drawing's word on each door (docs/plan-formats.md, "When the YAML and the drawing
    # disagree"): where the drawing is what is perceived (no floors), a door drawn a little
    # off the YAML's place is put at the drawn opening (with floors the YAML's walls leave
    # its opening where the YAML says, and that is what is walked); a door the drawing shows
    # closed is kept and tagged, and where the drawing is perceived its opening is cut
    # through the drawn wall
    seen = {k.name: k for k in drawn_doors(building, level)}
    walls_drawn = None
    for d in lv.doors:
        c = ((d.a_px[0] + d.b_px[0]) / 2, (d.a_px[1] + d.b_px[1]) / 2)
        tags = {d.kind}
        k = seen.get(d.name)
        if k is not None and k.status == "offset" and style is None:
            c = k.drawn_px          # the drawing is perceived: its opening is the doorway
        elif k is not None and k.status == "not drawn":
            tags.add(NOT_DRAWN_TAG)
            if style is None:       # the drawing is perceived: open the declared door in it
                if walls_drawn is None:
                    walls_drawn = drawn_walls(img, mpp)
                _cut_door(img, walls_drawn, d.a_px, d.b_px, mpp)
        ann.doors.append(DoorNote(c, math.dist(d.a_px, d.b_px) * mpp, d.name, frozenset(tags)))
    inside = _inside(rows, cols)
    for pl in lv.places:
        if not inside(pl.px):
            raise PlanError(building.source, f"level {level}: place {pl.name!r} at {pl.px} lies "
                            f"outside the level's {cols} x {rows} px canvas", "fix the vertex")
        ann.entrances.append(EntranceNote(pl.name, pl.px, pl.tags))
    for lift, st in stops:
        if inside(st.landing_px):
            ann.entrances.append(EntranceNote(lift.name, st.landing_px, frozenset({"lift"}), lift.name))
    return img, ann, style


def _cut_door(img: np.ndarray, walls: np.ndarray, a_px: Point, b_px: Point, m_per_px: float) -> None:
    """Paint paper (255) into ``img`` (uint8 rows x cols, ink dark) on the drawn wall
    (``walls``, :func:`drawn_walls`) within the door's rectangle: from ``a_px`` to ``b_px``
    (pixels ``(col, row)``) and :data:`DOOR_ACROSS_M` either side of that line. In place."""
    import cv2

    a, b = np.asarray(a_px, float), np.asarray(b_px, float)
    n = float(np.hypot(*(b - a)))
    if n < 1.0:
        return
    u = (b - a) / n
    off = np.array([-u[1], u[0]]) * (DOOR_ACROSS_M / m_per_px)
    quad = np.array([a + off, b + off, b - off, a - off])
    mask = np.zeros(img.shape[:2], np.uint8)
    cv2.fillPoly(mask, [np.round(quad * 16).astype(np.int32).reshape(-1, 1, 2)], 1, cv2.LINE_8, 4)
    # the ink beside the wall core too (its anti-aliased faces): the core dilated a pixel
    core = cv2.dilate(walls.view(np.uint8), np.ones((3, 3), np.uint8)) > 0
    img[(mask > 0) & core] = 255


def _inside(rows: int, cols: int):
    return lambda p: -0.5 <= p[0] <= cols - 0.5 and -0.5 <= p[1] <= rows - 0.5


def add_lift_cabins(model, building: Building, level: str):
    """``model`` (a PlanModel of ``level``) with a node of kind ``lift`` at the door of each
    lift cabin whose landing perception attached, joined to the landing by a short ``room``
    edge (the step through the lift door): routes board the lift there, and leaving it the
    walker faces out of the door."""
    from dataclasses import replace

    from cognitive_map import Edge, Node

    nodes, edges = dict(model.nodes), dict(model.edges)
    landing = {e.link: e for e in model.entrances.values() if e.link and e.node and "lift" in e.tags}
    for lift, st in building.lifts_at(level):
        ent = landing.get(lift.name)
        if ent is None:
            continue
        land = nodes[ent.node]
        nid, eid = f"LIFT:{lift.name}", f"LIFT:{lift.name}:door"
        px = (float(st.door_px[0]), float(st.door_px[1]))
        nodes[nid] = Node(nid, "lift", px, model.scale.to_m(px),
                          max(st.door_width_m / 2, land.clearance_m), lift.name, land.space)
        length = math.dist(px, land.px) * model.scale.m_per_px
        edges[eid] = Edge(eid, ent.node, nid, length, min(st.door_width_m / 2, land.clearance_m),
                          (land.px, px), kind="room", tags=frozenset({"lift door"}))
    return replace(model, nodes=nodes, edges=edges)
