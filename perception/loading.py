"""Reading plans: raster images, ROS map_server YAML, annotation YAML, Open-RMF building YAML.

Stage 0 of perception. Everything here turns files into arrays and plain records; nothing
is inferred from the pixels yet. Every failure a user can fix raises :class:`PlanError`
with one line naming the file, what is wrong and what to do.

Coordinates: pixel ``(col, row)``, origin top-left (the centre of pixel ``(c, r)`` at
``(c, r)``). Map metres as ROS map_server: x right, y up, ``origin`` the lower-left corner
of the lower-left pixel. Lengths in metres (``*_m``), pixels (``*_px``).

Formats: ``docs/plan-formats.md``.
"""

from __future__ import annotations

import math
import os
import struct
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from perception.errors import PlanError

__all__ = [
    "DEFAULT_MAX_PIXELS", "MapSpec", "RoomNote", "DoorNote", "EntranceNote", "Annotations",
    "image_size", "read_image", "load_map_yaml", "occupancy_from_image", "load_annotations",
    "parse_annotations", "load_building", "to_gray",
]

#: Default limit on width x height of an input image (a decompression-bomb guard).
DEFAULT_MAX_PIXELS = 400_000_000

Point = tuple[float, float]

# Nav2 occupancy values
FREE, OCCUPIED, UNKNOWN = 0, 100, -1


# ------------------------------------------------------------------------------------------
# raster images

def image_size(path: str | os.PathLike) -> tuple[int, int]:
    """``(width, height)`` in pixels read from the file header only (PNG, JPEG, TIFF,
    PGM/PPM/PBM, BMP), without decoding the pixels. Raises :class:`PlanError` for a file
    that is missing, empty or of no known raster format."""
    p = Path(path)
    try:
        with open(p, "rb") as f:
            head = f.read(64 * 1024)
    except OSError as e:
        raise PlanError(p, f"cannot read the file ({e.strerror or e})",
                        "check the path and permissions")
    if not head:
        raise PlanError(p, "file is empty", "give a PNG, JPG, TIFF or PGM image")
    try:
        if head[:8] == b"\x89PNG\r\n\x1a\n" and head[12:16] == b"IHDR":
            w, h = struct.unpack(">II", head[16:24])
            return int(w), int(h)
        if head[:2] == b"\xff\xd8":
            return _jpeg_size(p, head)
        if head[:4] in (b"II*\x00", b"MM\x00*"):
            return _tiff_size(p)
        if head[:1] == b"P" and head[1:2] in b"123456":
            return _pnm_size(head)
        if head[:2] == b"BM":
            w, h = struct.unpack("<ii", head[18:26])
            return abs(int(w)), abs(int(h))
    except (struct.error, ValueError, IndexError):
        raise PlanError(p, "image header is damaged or truncated", "re-export the image")
    raise PlanError(p, "not a known image format",
                    "give a PNG, JPG, TIFF, PGM or BMP image (or a map YAML)")


def _jpeg_size(p: Path, head: bytes) -> tuple[int, int]:
    data = head if len(head) < 64 * 1024 else p.read_bytes()
    i = 2
    while i + 9 < len(data):
        if data[i] != 0xFF:
            i += 1
            continue
        marker = data[i + 1]
        if marker in (0xD8, 0x01) or 0xD0 <= marker <= 0xD7 or marker == 0xFF:
            i += 1 if marker == 0xFF else 2
            continue
        seg = struct.unpack(">H", data[i + 2:i + 4])[0]
        if 0xC0 <= marker <= 0xCF and marker not in (0xC4, 0xC8, 0xCC):
            h, w = struct.unpack(">HH", data[i + 5:i + 9])
            return int(w), int(h)
        i += 2 + seg
    raise ValueError("no SOF marker")


def _tiff_size(p: Path) -> tuple[int, int]:
    data = p.read_bytes()
    end = "<" if data[:2] == b"II" else ">"
    (ifd,) = struct.unpack(end + "I", data[4:8])
    (n,) = struct.unpack(end + "H", data[ifd:ifd + 2])
    w = h = None
    for k in range(n):
        e = ifd + 2 + 12 * k
        tag, typ = struct.unpack(end + "HH", data[e:e + 4])
        val = struct.unpack(end + ("H" if typ == 3 else "I"), data[e + 8:e + (10 if typ == 3 else 12)])[0]
        if tag == 256:
            w = val
        elif tag == 257:
            h = val
    if w is None or h is None:
        raise ValueError("no size tags")
    return int(w), int(h)


def _pnm_size(head: bytes) -> tuple[int, int]:
    tokens: list[bytes] = []
    i = 2
    while len(tokens) < 2 and i < len(head):
        c = head[i:i + 1]
        if c == b"#":
            while i < len(head) and head[i:i + 1] not in (b"\n", b"\r"):
                i += 1
        elif c.isspace():
            i += 1
        else:
            j = i
            while j < len(head) and not head[j:j + 1].isspace() and head[j:j + 1] != b"#":
                j += 1
            tokens.append(head[i:j])
            i = j
    return int(tokens[0]), int(tokens[1])


def read_image(path: str | os.PathLike, *, max_pixels: int = DEFAULT_MAX_PIXELS) -> np.ndarray:
    """Decode a raster plan as stored: ``uint8`` or ``uint16``, shape (rows, cols) for grey
    or (rows, cols, C) with C = 3 (BGR) or 4 (BGRA). The size is checked from the header
    against ``max_pixels`` before any pixel is decoded."""
    import cv2

    p = Path(path)
    w, h = image_size(p)
    if w <= 0 or h <= 0:
        raise PlanError(p, f"image has no pixels ({w} x {h})", "give a non-empty image")
    if w * h > max_pixels:
        raise PlanError(p, f"image is {w} x {h} = {w * h} pixels, over the limit of {max_pixels}",
                        "downscale the plan or raise max_pixels (--max-pixels)")
    os.environ.setdefault("OPENCV_IO_MAX_IMAGE_PIXELS", str(max(max_pixels, 1 << 30)))
    try:
        buf = np.fromfile(p, dtype=np.uint8)
        img = cv2.imdecode(buf, cv2.IMREAD_UNCHANGED)
    except (OSError, cv2.error) as e:
        raise PlanError(p, f"cannot decode the image ({e})", "re-export it as PNG")
    if img is None or img.size == 0:
        raise PlanError(p, "cannot decode the image", "re-export it as PNG, JPG, TIFF or PGM")
    if img.ndim == 3 and img.shape[2] == 1:
        img = img[:, :, 0]
    if img.dtype not in (np.uint8, np.uint16):
        img = np.clip(img, 0, 255).astype(np.uint8)
    return img


def to_gray(img: np.ndarray) -> np.ndarray:
    """A drawing as ``uint8`` grey (rows, cols): colour averaged, transparency composited
    onto white paper, 16-bit scaled down."""
    a = img
    if a.dtype == np.uint16:
        a = (a >> 8).astype(np.uint8)
    if a.ndim == 2:
        return np.ascontiguousarray(a)
    import cv2

    if a.shape[2] == 4:
        rgb = a[:, :, :3].astype(np.float32)
        alpha = a[:, :, 3:4].astype(np.float32) / 255.0
        comp = rgb * alpha + 255.0 * (1.0 - alpha)
        return cv2.cvtColor(comp.astype(np.uint8), cv2.COLOR_BGR2GRAY)
    return cv2.cvtColor(a[:, :, :3], cv2.COLOR_BGR2GRAY)


# ------------------------------------------------------------------------------------------
# ROS map_server YAML

@dataclass(frozen=True)
class MapSpec:
    """A ROS map_server map YAML (Nav2 semantics). ``image`` is resolved against the YAML's
    folder; ``origin`` is ``(x, y, yaw)`` of the lower-left pixel's lower-left corner."""

    source: str
    image: str
    resolution: float
    origin: tuple[float, float, float]
    negate: bool
    occupied_thresh: float
    free_thresh: float
    mode: str = "trinary"


def _yaml_load(path: Path) -> Any:
    import yaml

    try:
        text = path.read_text(encoding="utf-8")
    except OSError as e:
        raise PlanError(path, f"cannot read the file ({e.strerror or e})", "check the path")
    except UnicodeDecodeError:
        raise PlanError(path, "is not a text YAML file", "give a YAML file")
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        where = f" at line {mark.line + 1}" if mark is not None else ""
        raise PlanError(path, f"is not valid YAML{where}", "fix the YAML syntax")


def _num(path: Path, doc: dict, key: str, *, lo: float | None = None, hi: float | None = None,
         strict_lo: bool = False) -> float:
    if key not in doc:
        raise PlanError(path, f"missing field '{key}'", f"add '{key}:' to the map YAML")
    v = doc[key]
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise PlanError(path, f"field '{key}' must be a number, got {v!r}", f"fix '{key}'")
    if lo is not None and (v <= lo if strict_lo else v < lo) or hi is not None and v > hi:
        rng = f"{'>' if strict_lo else '>='} {lo}" + (f" and <= {hi}" if hi is not None else "")
        raise PlanError(path, f"field '{key}' is {v}, must be {rng}", f"fix '{key}'")
    return float(v)


def load_map_yaml(path: str | os.PathLike) -> MapSpec:
    """Read a map_server YAML as Nav2's ``loadMapYaml`` does: ``image``, ``resolution``,
    ``origin`` (3 numbers), ``negate`` (0/1 or bool), ``occupied_thresh``, ``free_thresh``
    are required, ``mode`` (trinary, scale, raw) defaults to trinary."""
    p = Path(path)
    doc = _yaml_load(p)
    if not isinstance(doc, dict):
        raise PlanError(p, "is not a map YAML (expected fields image, resolution, origin, ...)",
                        "give a ROS map_server YAML")
    img = doc.get("image")
    if not isinstance(img, str) or not img.strip():
        raise PlanError(p, "missing field 'image'" if img is None else f"field 'image' must be a file name, got {img!r}",
                        "set 'image:' to the map's PGM/PNG file")
    res = _num(p, doc, "resolution", lo=0.0, strict_lo=True)
    origin = doc.get("origin")
    if origin is None:
        raise PlanError(p, "missing field 'origin'", "add 'origin: [x, y, yaw]'")
    if not isinstance(origin, (list, tuple)) or len(origin) != 3 or not all(
            isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in origin):
        raise PlanError(p, f"field 'origin' must be 3 numbers [x, y, yaw], got {origin!r}", "fix 'origin'")
    if "negate" not in doc:
        raise PlanError(p, "missing field 'negate'", "add 'negate: 0'")
    neg = doc["negate"]
    if isinstance(neg, bool):
        negate = neg
    elif isinstance(neg, int) and neg in (0, 1):
        negate = bool(neg)
    else:
        raise PlanError(p, f"field 'negate' must be 0 or 1, got {neg!r}", "fix 'negate'")
    occ = _num(p, doc, "occupied_thresh", lo=0.0, hi=1.0)
    free = _num(p, doc, "free_thresh", lo=0.0, hi=1.0)
    if free > occ:
        raise PlanError(p, f"free_thresh {free} is above occupied_thresh {occ}",
                        "swap or fix the thresholds")
    mode = doc.get("mode", "trinary")
    if not isinstance(mode, str) or mode.lower() not in ("trinary", "scale", "raw"):
        raise PlanError(p, f"field 'mode' must be trinary, scale or raw, got {mode!r}", "fix 'mode'")
    image = img if os.path.isabs(img) else str(p.parent / img)
    return MapSpec(str(p), image, res, (float(origin[0]), float(origin[1]), float(origin[2])),
                   negate, occ, free, mode.lower())


def occupancy_from_image(img: np.ndarray, spec: MapSpec) -> np.ndarray:
    """Nav2's ``loadMapFromFile`` on decoded pixels: ``int8`` (rows, cols) with 0 free, 100
    occupied, -1 unknown, and in ``scale``/``raw`` mode values in between.

    shade = mean of the colour channels / max (with alpha averaged in for trinary, as Nav2);
    occ = shade if negate else 1 - shade; trinary: occ > occupied_thresh -> 100,
    occ < free_thresh -> 0, else -1; scale: as trinary but in-between values scaled to
    0..100 and any transparent pixel unknown; raw: round(shade * 255) if in 0..100 else -1.
    """
    if img.ndim == 2 and img.dtype == np.uint8:
        # grey: one level -> one cell value, a 256-entry table applied in one gather
        table = _occupancy_float(np.arange(256, dtype=np.uint8)[None], spec)[0]
        return table[img]
    return _occupancy_float(img, spec)


def _occupancy_float(img: np.ndarray, spec: MapSpec) -> np.ndarray:
    maxv = 65535.0 if img.dtype == np.uint16 else 255.0
    a = img.astype(np.float32)
    alpha = None
    if a.ndim == 3:
        if a.shape[2] == 4:
            alpha = a[:, :, 3]
            col = a[:, :, :3]
            if spec.mode == "trinary":
                shade = (col.sum(axis=2) + alpha) / (4.0 * maxv)
            else:
                shade = col.sum(axis=2) / (3.0 * maxv)
        else:
            shade = a[:, :, :3].sum(axis=2) / (3.0 * maxv)
    else:
        shade = a / maxv
    occ = shade if spec.negate else 1.0 - shade
    out = np.full(shade.shape, UNKNOWN, np.int8)
    if spec.mode == "raw":
        v = np.rint(shade * 255.0)
        ok = (v >= 0) & (v <= 100)
        out[ok] = v[ok].astype(np.int8)
        return out
    occupied = occ > spec.occupied_thresh
    free = occ < spec.free_thresh
    if spec.mode == "scale":
        mid = ~occupied & ~free
        span = max(spec.occupied_thresh - spec.free_thresh, 1e-9)
        out[mid] = np.rint((occ[mid] - spec.free_thresh) / span * 100.0).astype(np.int8)
    out[occupied] = OCCUPIED
    out[free] = FREE
    if spec.mode == "scale" and alpha is not None:
        out[alpha < maxv] = UNKNOWN
    return out


# ------------------------------------------------------------------------------------------
# annotation YAML

@dataclass(frozen=True)
class RoomNote:
    name: str
    label_px: Point
    aliases: tuple[str, ...] = ()
    polygon_px: tuple[Point, ...] = ()


@dataclass(frozen=True)
class DoorNote:
    centre_px: Point
    width_m: float | None = None
    name: str | None = None
    tags: frozenset[str] = frozenset()


@dataclass(frozen=True)
class EntranceNote:
    name: str
    px: Point


@dataclass
class Annotations:
    """What a person (or another tool) tells about a plan. ``m_per_px`` is None when no
    scale was given; ``style`` is ``blueprint``, ``lines``, ``occupancy`` or None (detect)."""

    source: str | None = None
    m_per_px: float | None = None
    rooms: list[RoomNote] = field(default_factory=list)
    doors: list[DoorNote] = field(default_factory=list)
    entrances: list[EntranceNote] = field(default_factory=list)
    robot_radius_m: float | None = None
    style: str | None = None
    image: str | None = None
    #: the doors listed are all the plan's doors (annotation files); an Open-RMF level
    #: often models only some, so its doors name the detected ones instead
    doors_complete: bool = True


def _pt(src: Any, v: Any, what: str) -> Point:
    if (isinstance(v, (list, tuple)) and len(v) == 2 and all(
            isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) for x in v)):
        return (float(v[0]), float(v[1]))
    raise PlanError(src, f"{what} must be a pixel [col, row], got {v!r}", f"fix {what}")


def _pos(src: Any, v: Any, what: str) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v <= 0:
        raise PlanError(src, f"{what} must be a positive number, got {v!r}", f"fix {what}")
    return float(v)


def parse_annotations(doc: dict | None, source: str | None = None) -> Annotations:
    """Validate an annotation mapping (the YAML's content; ``docs/plan-formats.md``)."""
    src = source or "annotations"
    if doc is None:
        return Annotations(source=source)
    if not isinstance(doc, dict):
        raise PlanError(src, "annotations must be a mapping (scale, rooms, doors, entrances)",
                        "see docs/plan-formats.md")
    ann = Annotations(source=source)
    if doc.get("scale") is not None:
        sc = doc["scale"]
        v = sc.get("m_per_px") if isinstance(sc, dict) else sc
        ann.m_per_px = _pos(src, v, "scale.m_per_px")
    if doc.get("measurement") is not None and ann.m_per_px is None:
        m = doc["measurement"]
        if not isinstance(m, dict):
            raise PlanError(src, "measurement must be {a_px, b_px, distance_m}", "fix measurement")
        a = _pt(src, m.get("a_px"), "measurement.a_px")
        b = _pt(src, m.get("b_px"), "measurement.b_px")
        d = _pos(src, m.get("distance_m"), "measurement.distance_m")
        px = math.hypot(b[0] - a[0], b[1] - a[1])
        if px <= 0:
            raise PlanError(src, "measurement a_px and b_px are the same pixel", "pick two distinct points")
        ann.m_per_px = d / px
    if doc.get("robot_radius_m") is not None:
        r = doc["robot_radius_m"]
        if isinstance(r, bool) or not isinstance(r, (int, float)) or r < 0:
            raise PlanError(src, f"robot_radius_m must be >= 0, got {r!r}", "fix robot_radius_m")
        ann.robot_radius_m = float(r)
    style = doc.get("style")
    if style is not None:
        if style not in ("blueprint", "lines", "occupancy"):
            raise PlanError(src, f"style must be blueprint, lines or occupancy, got {style!r}",
                            "fix style")
        ann.style = style
    if isinstance(doc.get("image"), str):
        ann.image = doc["image"]
    for key in ("rooms", "doors", "entrances"):
        if doc.get(key) is not None and not isinstance(doc[key], list):
            raise PlanError(src, f"'{key}' must be a list, got {type(doc[key]).__name__}",
                            f"write '{key}:' as a list of entries (see docs/plan-formats.md)")
    for i, r in enumerate(doc.get("rooms") or []):
        if not isinstance(r, dict) or "label_px" not in r and "polygon_px" not in r:
            raise PlanError(src, f"rooms[{i}] needs name and label_px", "fix rooms")
        raw_poly = r.get("polygon_px") or ()
        if not isinstance(raw_poly, (list, tuple)):
            raise PlanError(src, f"rooms[{i}].polygon_px must be a list of [col, row]", "fix rooms")
        poly = tuple(_pt(src, q, f"rooms[{i}].polygon_px") for q in raw_poly)
        if "label_px" in r:
            lab = _pt(src, r["label_px"], f"rooms[{i}].label_px")
        else:
            lab = (sum(q[0] for q in poly) / len(poly), sum(q[1] for q in poly) / len(poly))
        aliases = r.get("aliases") or ()
        if isinstance(aliases, str):
            aliases = (aliases,)
        if not isinstance(aliases, (list, tuple)):
            raise PlanError(src, f"rooms[{i}].aliases must be a list of names", "fix rooms")
        # a room without a name stays unnamed ("") here: perception names it after a named
        # place in it or at its door, else "unnamed room A", ... (perception.pipeline)
        ann.rooms.append(RoomNote(str(r.get("name") or ""), lab,
                                  tuple(str(a) for a in aliases), poly))
    for i, d in enumerate(doc.get("doors") or []):
        if not isinstance(d, dict) or "centre_px" not in d and "center_px" not in d:
            raise PlanError(src, f"doors[{i}] needs centre_px", "fix doors")
        c = _pt(src, d.get("centre_px", d.get("center_px")), f"doors[{i}].centre_px")
        w = d.get("width_m")
        w = _pos(src, w, f"doors[{i}].width_m") if w is not None else None
        tags = d.get("tags") or ()
        tags = (tags,) if isinstance(tags, str) else tags
        if not isinstance(tags, (list, tuple)):
            raise PlanError(src, f"doors[{i}].tags must be a list of words", "fix doors")
        ann.doors.append(DoorNote(c, w, None if d.get("name") is None else str(d["name"]),
                                  frozenset(str(t) for t in tags)))
    for i, e in enumerate(doc.get("entrances") or []):
        if not isinstance(e, dict) or "px" not in e:
            raise PlanError(src, f"entrances[{i}] needs name and px", "fix entrances")
        ann.entrances.append(EntranceNote(str(e.get("name") or f"entrance {i + 1}"),
                                          _pt(src, e["px"], f"entrances[{i}].px")))
    return ann


def load_annotations(path: str | os.PathLike, *, image: str | None = None,
                     level: str | None = None) -> Annotations:
    """Read an annotation YAML, or an Open-RMF ``*.building.yaml`` (then ``level`` or the
    level whose drawing is ``image`` is used)."""
    p = Path(path)
    if p.name.endswith(".building.yaml"):
        return load_building(p, level=level, image=image)[1]
    doc = _yaml_load(p)
    if isinstance(doc, dict) and "levels" in doc:
        return load_building(p, level=level, image=image)[1]
    return parse_annotations(doc, str(p))


# ------------------------------------------------------------------------------------------
# Open-RMF building YAML

def _rmf_param(v: Any) -> Any:
    # traffic-editor stores parameters as [type, value]
    return v[1] if isinstance(v, (list, tuple)) and len(v) == 2 else v


def load_building(path: str | os.PathLike, *, level: str | None = None,
                  image: str | None = None) -> tuple[str, Annotations]:
    """An Open-RMF traffic-editor ``*.building.yaml`` level as ``(drawing path,
    Annotations)``. The level is ``level``, else the one whose drawing file is named like
    ``image``, else the first with a drawing. Scale from the level's first measurement
    (two vertices and a distance in metres); named vertices become entrances (start places);
    doors (two vertices) become doors with their clear width. Vertices are drawing pixels
    ``(col, row)`` (coordinate_system reference_image)."""
    p = Path(path)
    doc = _yaml_load(p)
    levels = doc.get("levels") if isinstance(doc, dict) else None
    if not isinstance(levels, dict) or not levels:
        raise PlanError(p, "has no 'levels'", "give an Open-RMF traffic-editor building YAML")
    name = level
    if name is None and image is not None:
        base = os.path.basename(str(image))
        for k, lv in levels.items():
            if isinstance(lv, dict) and os.path.basename(str((lv.get("drawing") or {}).get("filename", ""))) == base:
                name = k
                break
    if name is None:
        name = next((k for k, lv in levels.items() if isinstance(lv, dict) and lv.get("drawing")), None)
    if name not in levels:
        raise PlanError(p, f"has no level {name!r} (levels: {', '.join(map(str, levels))})",
                        "name one of its levels")
    lv = levels[name]
    drawing = (lv.get("drawing") or {}).get("filename")
    if not drawing:
        raise PlanError(p, f"level {name} has no drawing image", "add the level's drawing or pick another level")
    verts = lv.get("vertices") or []

    def vpx(i: Any, what: str) -> Point:
        if not isinstance(i, int) or not 0 <= i < len(verts):
            raise PlanError(p, f"level {name}: {what} refers to vertex {i!r}, which does not exist",
                            "fix the vertex index")
        return (float(verts[i][0]), float(verts[i][1]))

    ann = Annotations(source=str(p), doors_complete=False)
    for m in lv.get("measurements") or []:
        a, b = vpx(m[0], "a measurement"), vpx(m[1], "a measurement")
        d = _rmf_param((m[2] or {}).get("distance")) if len(m) > 2 and isinstance(m[2], dict) else None
        px = math.hypot(b[0] - a[0], b[1] - a[1])
        if isinstance(d, (int, float)) and d > 0 and px > 0:
            ann.m_per_px = float(d) / px
            break
    for d in lv.get("doors") or []:
        a, b = vpx(d[0], "a door"), vpx(d[1], "a door")
        params = d[2] if len(d) > 2 and isinstance(d[2], dict) else {}
        w = math.hypot(b[0] - a[0], b[1] - a[1]) * ann.m_per_px if ann.m_per_px else None
        ann.doors.append(DoorNote(((a[0] + b[0]) / 2, (a[1] + b[1]) / 2), w,
                                  _rmf_param(params.get("name")),
                                  frozenset({str(_rmf_param(params.get("type")))} - {"None"})))
    for v in verts:
        if len(v) >= 4 and isinstance(v[3], str) and v[3]:
            ann.entrances.append(EntranceNote(v[3], (float(v[0]), float(v[1]))))
    img = drawing if os.path.isabs(drawing) else str(p.parent / drawing)
    ann.image = img
    return img, ann
