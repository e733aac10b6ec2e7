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
import reprlib
import stat
import struct
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from perception.errors import PlanError

__all__ = [
    "DEFAULT_MAX_PIXELS", "MapSpec", "RoomNote", "DoorNote", "EntranceNote", "Annotations",
    "image_size", "read_image", "load_map_yaml", "occupancy_from_image", "load_annotations",
    "parse_annotations", "load_building", "to_gray", "read_bytes", "check_regular",
    "decode_text", "yaml_load", "yaml_loads", "show", "check_inside", "ImageHeader",
    "image_header", "DEFAULT_MAX_DECODED_BYTES", "MAX_TEXT_BYTES", "MAX_IMAGE_FILE_BYTES",
    "MAX_YAML_DEPTH", "MAX_YAML_VALUES", "MAX_ITEMS", "MAX_ENTRANCES", "M_PER_PX_RANGE", "finite",
]

# Limits on what is read (docs/reliability.md says why each is what it is).
#: Default limit on width x height of an input image (a decompression-bomb guard).
DEFAULT_MAX_PIXELS = 400_000_000
#: Default limit on an image's decoded size in bytes (pixels x channels x bytes a sample),
#: checked from the header: a 1.6 MB 12000 x 12000 16-bit RGBA PNG decodes to 1.15 GB.
DEFAULT_MAX_DECODED_BYTES = 1 << 30
#: Largest image file read (compressed plans are far smaller than their pixels).
MAX_IMAGE_FILE_BYTES = 1 << 30
#: Largest YAML file read: the largest real Open-RMF building seen (the hotel, 3 levels)
#: is 0.1 MB; 4 MiB of YAML still loads in seconds, 10 MB took 70 s.
MAX_TEXT_BYTES = 4 << 20
#: Deepest nesting of YAML collections (after alias expansion); the formats need 4.
MAX_YAML_DEPTH = 64
#: Most values (scalars and collections) a YAML document may hold after alias expansion.
MAX_YAML_VALUES = 1_000_000
#: Most rooms or doors one annotation file (or level) may list (a real floor has a few
#: hundred; 2000 doors build in about 11 s, 5000 ran past 90 s).
MAX_ITEMS = 2000
#: Most entrances (start places) one annotation file may list: each becomes a graph node
#: and a start of precomputed routes (200 took 31 s to build, 2000 minutes).
MAX_ENTRANCES = 100
#: Plausible metres per pixel: 0.1 mm (a 2400 dpi scan of a 1:50 plan is 0.5 mm) to 10 m.
M_PER_PX_RANGE = (1e-4, 10.0)

Point = tuple[float, float]

# Nav2 occupancy values
FREE, OCCUPIED, UNKNOWN = 0, 100, -1


# ------------------------------------------------------------------------------------------
# safe reading: regular files only, bounded sizes, UTF-8 text, bounded YAML

_REPR = reprlib.Repr()
_REPR.maxstring = _REPR.maxother = 60
_REPR.maxlist = _REPR.maxtuple = _REPR.maxdict = 6
_REPR.maxlevel = 3


def show(v: Any) -> str:
    """A value as a message shows it: ``repr`` cut to about 60 characters a string and 6
    items a list (an alias bomb's value is never printed whole), and to 200 characters in
    all (nested lists of long keys add up); control characters escaped as ``repr`` escapes
    them."""
    text = _REPR.repr(v)
    return text if len(text) <= 200 else text[:197] + "..."


def _kind_of(mode: int) -> str:
    if stat.S_ISDIR(mode):
        return "a directory"
    if stat.S_ISFIFO(mode):
        return "a FIFO (named pipe)"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "not a regular file"


def _a(what: str) -> str:
    return f"an {what}" if what[:1] in "aeiou" else f"a {what}"


def _open_regular(p: Path, limit: int, what: str) -> tuple[int, int]:
    """``(fd, size)`` of a regular file opened for reading. FIFOs, devices, sockets and
    directories are refused before anything is read (opened non-blocking, so a FIFO with
    no writer does not hang); so is a file larger than ``limit`` bytes."""
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0)
    try:
        fd = os.open(p, flags)
    except FileNotFoundError:
        raise PlanError(p, f"no such {what}", "check the path") from None
    except IsADirectoryError:
        raise PlanError(p, f"is a directory, not {_a(what)}", "give the file itself") from None
    except OSError as e:
        raise PlanError(p, f"cannot read the {what} ({e.strerror or e})",
                        "check the path and permissions") from None
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise PlanError(p, f"is {_kind_of(st.st_mode)}, not {_a(what)}",
                            "give a regular file")
        if st.st_size > limit:
            raise PlanError(p, f"is {st.st_size / 2**20:.1f} MiB, over the limit of "
                               f"{limit / 2**20:.0f} MiB for {_a(what)}",
                            "give a smaller file (see docs/reliability.md)")
        if hasattr(os, "set_blocking"):
            os.set_blocking(fd, True)
        return fd, st.st_size
    except BaseException:
        os.close(fd)
        raise


def check_regular(path: str | os.PathLike, what: str = "file") -> None:
    """Raise :class:`PlanError` unless ``path`` is a regular file that can be opened for
    reading (a FIFO, device or directory is refused without blocking)."""
    fd, _ = _open_regular(Path(path), 1 << 62, what)
    os.close(fd)


def read_bytes(path: str | os.PathLike, *, limit: int = MAX_TEXT_BYTES, what: str = "file",
               head: int | None = None) -> bytes:
    """The bytes of a regular file of at most ``limit`` bytes (only the first ``head``
    bytes when given); :class:`PlanError` for anything else."""
    p = Path(path)
    fd, size = _open_regular(p, limit if head is None else 1 << 62, what)
    try:
        with os.fdopen(fd, "rb", closefd=False) as f:
            try:
                data = f.read((limit if head is None else head) + 1)
            except OSError as e:
                raise PlanError(p, f"cannot read the {what} ({e.strerror or e})",
                                "check the file") from None
    finally:
        os.close(fd)
    if head is None and len(data) > limit:  # grew while read
        raise PlanError(p, f"is over the limit of {limit / 2**20:.0f} MiB for {_a(what)}",
                        "give a smaller file")
    return data if head is None else data[:head]


def decode_text(path: Any, data: bytes, what: str = "file") -> str:
    """``data`` decoded as UTF-8 (a byte-order mark dropped); :class:`PlanError` naming the
    line of the first byte that is not UTF-8."""
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        line = data[:e.start].count(b"\n") + 1
        raise PlanError(path, f"is not UTF-8 text (byte 0x{data[e.start]:02x} at line {line})",
                        f"save the {what} as UTF-8") from None


def yaml_load(path: str | os.PathLike, *, limit: int = MAX_TEXT_BYTES) -> Any:
    """A YAML file read safely: a regular file of at most ``limit`` bytes, UTF-8, nesting
    at most :data:`MAX_YAML_DEPTH` deep and at most :data:`MAX_YAML_VALUES` values after
    alias expansion, no Python tags (safe loader). Every failure is one
    :class:`PlanError` line naming the file."""
    p = Path(path)
    return yaml_loads(decode_text(p, read_bytes(p, limit=limit, what="YAML file"),
                                  "YAML file"), p)


# the previous private name, for callers inside perception
_yaml_load = yaml_load


def _yaml_problem(source: Any, e: Exception) -> PlanError:
    mark = getattr(e, "problem_mark", None)
    where = f" at line {mark.line + 1}" if mark is not None else ""
    problem = getattr(e, "problem", None) or getattr(e, "context", None) or ""
    problem = show(str(problem))[1:-1] if problem else ""
    return PlanError(source, f"is not valid YAML{where}" + (f" ({problem})" if problem else ""),
                     "fix the YAML syntax")


def yaml_loads(text: str, source: Any = "YAML") -> Any:
    """Parse YAML text with the bounds of :func:`yaml_load` (``source`` names it in
    messages)."""
    import yaml

    loader = getattr(yaml, "CSafeLoader", None) or yaml.SafeLoader
    try:
        _yaml_bounds(yaml.parse(text, Loader=loader), source)
        return yaml.load(text, Loader=loader)
    except PlanError:
        raise
    except yaml.YAMLError as e:
        raise _yaml_problem(source, e) from None
    except (RecursionError, MemoryError):  # bounds above should make these unreachable
        raise PlanError(source, "YAML is too deeply nested or too large",
                        "simplify the file") from None


def _yaml_bounds(events, source: Any) -> None:
    """Walk the parser's events (no document is built) and refuse nesting deeper than
    :data:`MAX_YAML_DEPTH` or more than :data:`MAX_YAML_VALUES` values once aliases are
    expanded (a "billion laughs" of a few hundred bytes); an alias to a collection that
    contains it (a recursive document) too."""
    import yaml

    stack: list[list] = []       # open collections: [expanded values, depth below, anchor]
    done: dict[str, tuple[int, int]] = {}   # anchor -> (expanded values, depth)
    total = 0

    def add(n: int, d: int) -> None:
        nonlocal total
        total += n
        if total > MAX_YAML_VALUES:
            raise PlanError(source, f"YAML expands to more than {MAX_YAML_VALUES} values "
                                    "(aliases repeated inside aliases: an alias bomb?)",
                            "write the values out or use fewer aliases")
        if len(stack) + d > MAX_YAML_DEPTH:
            raise PlanError(source, f"YAML nests more than {MAX_YAML_DEPTH} levels deep",
                            "flatten the file")
        if stack:
            stack[-1][0] += n
            stack[-1][1] = max(stack[-1][1], d)

    for ev in events:
        if isinstance(ev, yaml.CollectionStartEvent):
            add(1, 1)
            stack.append([1, 0, ev.anchor])
        elif isinstance(ev, yaml.CollectionEndEvent):
            n, d, anchor = stack.pop()
            if stack:  # the collection's values were counted in total as they came
                stack[-1][0] += n - 1
                stack[-1][1] = max(stack[-1][1], d + 1)
            if anchor is not None:
                done[anchor] = (n, d + 1)
        elif isinstance(ev, yaml.ScalarEvent):
            add(1, 0)
            if ev.anchor is not None:
                done[ev.anchor] = (1, 0)
        elif isinstance(ev, yaml.AliasEvent):
            if ev.anchor not in done:
                if any(f[2] == ev.anchor for f in stack):
                    raise PlanError(source, f"YAML alias *{show(ev.anchor)[1:-1]} refers to "
                                            "a collection that contains it (a recursive document)",
                                    "remove the alias")
                continue  # an undefined alias: the loader reports it with its line
            add(*done[ev.anchor])


# ------------------------------------------------------------------------------------------
# raster images

@dataclass(frozen=True)
class ImageHeader:
    """What an image file's header says: size in pixels, and the channels and bytes a
    sample the decoder returns (so the decoded size is known before decoding)."""

    width: int
    height: int
    channels: int = 1
    bytes_per_sample: int = 1
    format: str = ""

    @property
    def decoded_bytes(self) -> int:
        return self.width * self.height * self.channels * self.bytes_per_sample


def image_size(path: str | os.PathLike) -> tuple[int, int]:
    """``(width, height)`` in pixels read from the file header only (PNG, JPEG, TIFF,
    PGM/PPM/PBM, BMP), without decoding the pixels. Raises :class:`PlanError` for a file
    that is missing, empty, not a regular file or of no known raster format."""
    h = image_header(path)
    return h.width, h.height


def image_header(path: str | os.PathLike, data: bytes | None = None) -> ImageHeader:
    """:class:`ImageHeader` of an image file (or of its bytes ``data``), from the header
    only."""
    p = Path(path)
    head = data if data is not None else read_bytes(
        p, what="image file", head=64 * 1024, limit=MAX_IMAGE_FILE_BYTES)
    if not head:
        raise PlanError(p, "file is empty", "give a PNG, JPG, TIFF or PGM image")

    def whole() -> bytes:
        return data if data is not None else read_bytes(p, limit=MAX_IMAGE_FILE_BYTES,
                                                        what="image file")
    try:
        if head[:8] == b"\x89PNG\r\n\x1a\n" and head[12:16] == b"IHDR":
            w, h = struct.unpack(">II", head[16:24])
            depth, ctype = head[24], head[25]
            if ctype not in (0, 2, 3, 4, 6) or depth not in (1, 2, 4, 8, 16):
                raise ValueError("bad IHDR")
            ch = {0: 1, 2: 3, 3: 4, 4: 4, 6: 4}[ctype]  # palette: BGR or BGRA (tRNS)
            return ImageHeader(int(w), int(h), ch, 2 if depth == 16 else 1, "PNG")
        if head[:2] == b"\xff\xd8":
            jpeg = head if len(head) < 64 * 1024 else whole()
            return _jpeg_size(p, jpeg)
        if head[:4] in (b"II*\x00", b"MM\x00*"):
            return _tiff_size(p, whole())
        if head[:1] == b"P" and head[1:2] in b"123456":
            return _pnm_size(head)
        if head[:2] == b"BM":
            w, h = struct.unpack("<ii", head[18:26])
            (bpp,) = struct.unpack("<H", head[28:30])
            return ImageHeader(abs(int(w)), abs(int(h)), 4 if bpp == 32 else 3, 1, "BMP")
    except (struct.error, ValueError, IndexError, KeyError):
        raise PlanError(p, "image header is damaged or truncated", "re-export the image")
    raise PlanError(p, "not a known image format",
                    "give a PNG, JPG, TIFF, PGM or BMP image (or a map YAML)")


def _jpeg_size(p: Path, data: bytes) -> ImageHeader:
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
            bits, h, w, ncomp = struct.unpack(">BHHB", data[i + 4:i + 10])
            return ImageHeader(int(w), int(h), 1 if ncomp == 1 else max(3, int(ncomp)),
                               2 if bits > 8 else 1, "JPEG")
        if seg < 2:
            raise ValueError("bad segment length")
        i += 2 + seg
    raise ValueError("no SOF marker")


def _tiff_size(p: Path, data: bytes) -> ImageHeader:
    end = "<" if data[:2] == b"II" else ">"
    (ifd,) = struct.unpack(end + "I", data[4:8])
    (n,) = struct.unpack(end + "H", data[ifd:ifd + 2])
    w = h = None
    samples, bits = 1, 8
    for k in range(n):
        e = ifd + 2 + 12 * k
        tag, typ, count = struct.unpack(end + "HHI", data[e:e + 8])
        val = struct.unpack(end + ("H" if typ == 3 else "I"), data[e + 8:e + (10 if typ == 3 else 12)])[0]
        if tag == 256:
            w = val
        elif tag == 257:
            h = val
        elif tag == 277:
            samples = val
        elif tag == 258:
            if count > (2 if typ == 3 else 1):  # the values are elsewhere: the first one
                (bits,) = struct.unpack(end + "H", data[val:val + 2])
            else:
                bits = val
    if w is None or h is None:
        raise ValueError("no size tags")
    return ImageHeader(int(w), int(h), 1 if samples == 1 else max(3, int(samples)),
                       max(1, (int(bits) + 7) // 8), "TIFF")


def _pnm_size(head: bytes) -> ImageHeader:
    kind = head[1:2]
    need = 2 if kind in b"14" else 3
    tokens: list[bytes] = []
    i = 2
    while len(tokens) < need and i < len(head):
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
    maxval = int(tokens[2]) if need == 3 else 1
    return ImageHeader(int(tokens[0]), int(tokens[1]), 3 if kind in b"36" else 1,
                       2 if maxval > 255 else 1, "PNM")


def read_image(path: str | os.PathLike, *, max_pixels: int = DEFAULT_MAX_PIXELS,
               max_decoded_bytes: int = DEFAULT_MAX_DECODED_BYTES) -> np.ndarray:
    """Decode a raster plan as stored: ``uint8`` or ``uint16``, shape (rows, cols) for grey
    or (rows, cols, C) with C = 3 (BGR) or 4 (BGRA). The size is checked from the header
    against ``max_pixels`` and the decoded size (pixels x channels x bytes a sample)
    against ``max_decoded_bytes`` before any pixel is decoded."""
    import cv2

    p = Path(path)
    data = read_bytes(p, limit=MAX_IMAGE_FILE_BYTES, what="image file")
    hd = image_header(p, data)
    w, h = hd.width, hd.height
    if w <= 0 or h <= 0:
        raise PlanError(p, f"image has no pixels ({w} x {h})", "give a non-empty image")
    if w * h > max_pixels:
        raise PlanError(p, f"image is {w} x {h} = {w * h} pixels, over the limit of {max_pixels}",
                        "downscale the plan")
    if hd.decoded_bytes > max_decoded_bytes:
        raise PlanError(p, f"image decodes to {hd.decoded_bytes / 2**30:.2f} GiB ({w} x {h} px, "
                           f"{hd.channels} channel{'s' * (hd.channels > 1)} of "
                           f"{8 * hd.bytes_per_sample} bits), over the limit of "
                           f"{max_decoded_bytes / 2**30:.2f} GiB",
                        "save it as 8-bit grey (a plan needs no colour, alpha or 16 bits)")
    os.environ.setdefault("OPENCV_IO_MAX_IMAGE_PIXELS", str(max(max_pixels, 1 << 30)))
    try:
        img = cv2.imdecode(np.frombuffer(data, dtype=np.uint8), cv2.IMREAD_UNCHANGED)
    except cv2.error as e:
        raise PlanError(p, f"cannot decode the image ({show(str(e).strip())})",
                        "re-export it as PNG") from None
    del data
    if img is None or img.size == 0:
        raise PlanError(p, "cannot decode the image", "re-export it as PNG, JPG, TIFF or PGM")
    if img.shape[0] != h or img.shape[1] != w:  # a decoder that disagrees with the header
        raise PlanError(p, f"image header says {w} x {h} px but decodes to "
                           f"{img.shape[1]} x {img.shape[0]}", "re-export the image")
    if img.ndim == 3 and img.shape[2] == 1:
        img = img[:, :, 0]
    if img.dtype not in (np.uint8, np.uint16):
        img = np.clip(img, 0, 255).astype(np.uint8)
    return img


#: pixels a block of the per-pixel conversions below handles at a time: their float
#: temporaries (16 bytes a pixel) stay about 64 MB whatever the image's size
_BLOCK_PX = 1 << 22


def _row_blocks(shape: tuple[int, ...]):
    step = max(1, _BLOCK_PX // max(1, int(shape[1])))
    for r0 in range(0, int(shape[0]), step):
        yield slice(r0, r0 + step)


def to_gray(img: np.ndarray) -> np.ndarray:
    """A drawing as ``uint8`` grey (rows, cols): colour averaged, transparency composited
    onto white paper, 16-bit scaled down. Converted in blocks of rows, so the memory it
    needs beyond the result is bounded."""
    if img.ndim == 2 and img.dtype == np.uint8:
        return np.ascontiguousarray(img)
    out = np.empty(img.shape[:2], np.uint8)
    for b in _row_blocks(img.shape):
        out[b] = _gray_block(img[b])
    return out


def _gray_block(img: np.ndarray) -> np.ndarray:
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


def finite(v: Any) -> bool:
    """``v`` is a real number (not a bool) that is finite as a float (a YAML integer of
    400 digits is not)."""
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        return False
    try:
        return math.isfinite(float(v))
    except OverflowError:
        return False


#: Largest map-frame coordinate in metres (origin, positions): 1000 km.
MAX_COORD_M = 1e6


def _num(path: Path, doc: dict, key: str, *, lo: float | None = None, hi: float | None = None,
         strict_lo: bool = False) -> float:
    if key not in doc:
        raise PlanError(path, f"missing field '{key}'", f"add '{key}:' to the map YAML")
    v = doc[key]
    if not finite(v):
        raise PlanError(path, f"field '{key}' must be a finite number, got {show(v)}",
                        f"fix '{key}'")
    if lo is not None and (v <= lo if strict_lo else v < lo) or hi is not None and v > hi:
        rng = f"{'>' if strict_lo else '>='} {lo:g}" + (f" and <= {hi:g}" if hi is not None else "")
        raise PlanError(path, f"field '{key}' is {v:g}, must be {rng}", f"fix '{key}'")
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
        raise PlanError(p, "missing field 'image'" if img is None else f"field 'image' must be a file name, got {show(img)}",
                        "set 'image:' to the map's PGM/PNG file")
    if "\x00" in img:
        raise PlanError(p, "field 'image' holds a NUL character", "fix 'image:'")
    res = _num(p, doc, "resolution", lo=M_PER_PX_RANGE[0], hi=M_PER_PX_RANGE[1])
    origin = doc.get("origin")
    if origin is None:
        raise PlanError(p, "missing field 'origin'", "add 'origin: [x, y, yaw]'")
    if not isinstance(origin, (list, tuple)) or len(origin) != 3 or not all(
            finite(v) for v in origin):
        raise PlanError(p, f"field 'origin' must be 3 finite numbers [x, y, yaw], got {show(origin)}",
                        "fix 'origin'")
    if max(abs(origin[0]), abs(origin[1])) > MAX_COORD_M or abs(origin[2]) > 2 * math.pi:
        raise PlanError(p, f"field 'origin' {show(origin)} is out of range: x and y within "
                           f"+-{MAX_COORD_M:g} m, yaw within +-2 pi radians", "fix 'origin'")
    if "negate" not in doc:
        raise PlanError(p, "missing field 'negate'", "add 'negate: 0'")
    neg = doc["negate"]
    if isinstance(neg, bool):
        negate = neg
    elif isinstance(neg, int) and neg in (0, 1):
        negate = bool(neg)
    else:
        raise PlanError(p, f"field 'negate' must be 0 or 1, got {show(neg)}", "fix 'negate'")
    occ = _num(p, doc, "occupied_thresh", lo=0.0, hi=1.0)
    free = _num(p, doc, "free_thresh", lo=0.0, hi=1.0)
    if free > occ:
        raise PlanError(p, f"free_thresh {free} is above occupied_thresh {occ}",
                        "swap or fix the thresholds")
    mode = doc.get("mode", "trinary")
    if not isinstance(mode, str) or mode.lower() not in ("trinary", "scale", "raw"):
        raise PlanError(p, f"field 'mode' must be trinary, scale or raw, got {show(mode)}", "fix 'mode'")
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
    out = np.empty(img.shape[:2], np.int8)
    for b in _row_blocks(img.shape):  # per pixel: blocks bound the float temporaries
        out[b] = _occupancy_float(img[b], spec)
    return out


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
    """A named place (a start place): ``tags`` are free words (``charger``, ``lift``,
    ``stairs``...); ``link`` the id a lift or stairs shares across the levels it joins."""

    name: str
    px: Point
    tags: frozenset[str] = frozenset()
    link: str | None = None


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
    if isinstance(v, (list, tuple)) and len(v) == 2 and all(finite(x) for x in v):
        return (float(v[0]), float(v[1]))
    raise PlanError(src, f"{what} must be a pixel [col, row] of two finite numbers, got {show(v)}",
                    f"fix {what}")


def _pos(src: Any, v: Any, what: str, hi: float | None = None, unit: str = "") -> float:
    if not finite(v) or v <= 0:
        raise PlanError(src, f"{what} must be a positive finite number{unit}, got {show(v)}",
                        f"fix {what}")
    if hi is not None and v > hi:
        raise PlanError(src, f"{what} is {v:g}, more than {hi:g}{unit}", f"fix {what}")
    return float(v)


def _scale(src: Any, v: float, what: str) -> float:
    lo, hi = M_PER_PX_RANGE
    if not lo <= v <= hi:
        raise PlanError(src, f"{what} gives {v:g} m a pixel, outside {lo:g}..{hi:g}",
                        "give the scale in metres per pixel (e.g. 0.05 for 5 cm a pixel)")
    return v


def _control(text: str) -> str | None:
    """The first control character of ``text`` (C0, DEL, C1), or None."""
    for ch in text:
        o = ord(ch)
        if o < 0x20 or 0x7F <= o < 0xA0:
            return ch
    return None


#: Longest name or alias, in characters.
MAX_NAME_CHARS = 200


def _name(src: Any, v: Any, what: str) -> str:
    """A name as text: a string or a plain number, no control characters, at most
    :data:`MAX_NAME_CHARS` characters."""
    if isinstance(v, bool) or not isinstance(v, (str, int, float)):
        raise PlanError(src, f"{what} must be a text, got {show(v)}", f"fix {what}")
    text = str(v)
    ch = _control(text)
    if ch is not None:
        raise PlanError(src, f"{what} {show(text)} holds the control character {ch!r}",
                        "remove it (names are one line of printable text)")
    # (a line separator, a code point no script assigns: nothing a person can read or say)
    odd = next((c for c in text if not c.isprintable()), None)
    if odd is not None:
        raise PlanError(src, f"{what} holds the unprintable character U+{ord(odd):04X}",
                        "remove it (names are one line of printable text)")
    if len(text) > MAX_NAME_CHARS:
        raise PlanError(src, f"{what} is {len(text)} characters long, more than "
                             f"{MAX_NAME_CHARS}", "shorten it")
    return text


def _words(src: Any, v: Any, what: str) -> tuple[str, ...]:
    v = (v,) if isinstance(v, str) else v
    if not isinstance(v, (list, tuple)):
        raise PlanError(src, f"{what} must be a list of names, got {show(v)}", f"fix {what}")
    if len(v) > MAX_ITEMS:
        raise PlanError(src, f"{what} lists {len(v)} names, more than {MAX_ITEMS}", f"fix {what}")
    return tuple(_name(src, x, f"{what}[{i}]") for i, x in enumerate(v))


def parse_annotations(doc: dict | None, source: str | None = None) -> Annotations:
    """Validate an annotation mapping (the YAML's content; ``docs/plan-formats.md``).
    Numbers must be finite and in range, names printable text; at most :data:`MAX_ITEMS`
    rooms, doors and entrances. Whether points lie inside the image is checked by
    :func:`check_inside` once the image's size is known."""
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
        ann.m_per_px = _scale(src, _pos(src, v, "scale.m_per_px"), "scale.m_per_px")
    if doc.get("measurement") is not None and ann.m_per_px is None:
        m = doc["measurement"]
        if not isinstance(m, dict):
            raise PlanError(src, "measurement must be {a_px, b_px, distance_m}", "fix measurement")
        a = _pt(src, m.get("a_px"), "measurement.a_px")
        b = _pt(src, m.get("b_px"), "measurement.b_px")
        d = _pos(src, m.get("distance_m"), "measurement.distance_m", MAX_COORD_M, " m")
        px = math.hypot(b[0] - a[0], b[1] - a[1])
        if not px > 0 or not math.isfinite(px):
            raise PlanError(src, "measurement a_px and b_px are the same pixel", "pick two distinct points")
        ann.m_per_px = _scale(src, d / px, "measurement")
    if doc.get("robot_radius_m") is not None:
        r = doc["robot_radius_m"]
        if not finite(r) or not 0 <= r <= 5:
            raise PlanError(src, f"robot_radius_m must be a number of metres in 0..5, got {show(r)}",
                            "fix robot_radius_m (e.g. 0.25)")
        ann.robot_radius_m = float(r)
    style = doc.get("style")
    if style is not None:
        if style not in ("blueprint", "lines", "occupancy"):
            raise PlanError(src, f"style must be blueprint, lines or occupancy, got {show(style)}",
                            "fix style")
        ann.style = style
    if isinstance(doc.get("image"), str):
        ann.image = doc["image"]
    for key in ("rooms", "doors", "entrances", "links"):
        if doc.get(key) is not None and not isinstance(doc[key], list):
            raise PlanError(src, f"'{key}' must be a list, got {type(doc[key]).__name__}",
                            f"write '{key}:' as a list of entries (see docs/plan-formats.md)")
        most = MAX_ENTRANCES if key == "entrances" else MAX_ITEMS
        if len(doc.get(key) or ()) > most:
            raise PlanError(src, f"'{key}' lists {len(doc[key])} entries, more than {most}",
                            "split the plan, or list fewer (see docs/reliability.md)")
    for i, r in enumerate(doc.get("rooms") or []):
        if not isinstance(r, dict) or "label_px" not in r and "polygon_px" not in r:
            raise PlanError(src, f"rooms[{i}] needs name and label_px", "fix rooms")
        raw_poly = r.get("polygon_px")
        if raw_poly is None:
            raw_poly = ()
        if not isinstance(raw_poly, (list, tuple)) or 0 < len(raw_poly) < 3 or \
                len(raw_poly) > 100_000 or not raw_poly and "label_px" not in r:
            raise PlanError(src, f"rooms[{i}].polygon_px must be a list of at least 3 [col, row] "
                                 f"points, got {show(raw_poly)}", "fix rooms")
        poly = tuple(_pt(src, q, f"rooms[{i}].polygon_px[{j}]") for j, q in enumerate(raw_poly))
        if "label_px" in r:
            lab = _pt(src, r["label_px"], f"rooms[{i}].label_px")
        else:
            lab = (sum(q[0] for q in poly) / len(poly), sum(q[1] for q in poly) / len(poly))
        aliases = r.get("aliases")
        aliases = _words(src, aliases, f"rooms[{i}].aliases") if aliases is not None else ()
        name = r.get("name")
        # a room without a name stays unnamed ("") here: perception names it after a named
        # place in it or at its door, else "unnamed room A", ... (perception.pipeline)
        ann.rooms.append(RoomNote(_name(src, name, f"rooms[{i}].name") if name else "", lab,
                                  aliases, poly))
    for i, d in enumerate(doc.get("doors") or []):
        if not isinstance(d, dict) or "centre_px" not in d and "center_px" not in d:
            raise PlanError(src, f"doors[{i}] needs centre_px", "fix doors")
        c = _pt(src, d.get("centre_px", d.get("center_px")), f"doors[{i}].centre_px")
        w = d.get("width_m")
        w = _pos(src, w, f"doors[{i}].width_m", 20.0, " m") if w is not None else None
        tags = d.get("tags")
        tags = _words(src, tags, f"doors[{i}].tags") if tags is not None else ()
        name = d.get("name")
        ann.doors.append(DoorNote(c, w, None if name is None else _name(src, name, f"doors[{i}].name"),
                                  frozenset(tags)))
    for i, e in enumerate(doc.get("entrances") or []):
        if not isinstance(e, dict) or "px" not in e:
            raise PlanError(src, f"entrances[{i}] needs name and px", "fix entrances")
        name = e.get("name")
        ann.entrances.append(EntranceNote(
            _name(src, name, f"entrances[{i}].name") if name else f"entrance {i + 1}",
            _pt(src, e["px"], f"entrances[{i}].px")))
    links = doc.get("links") or []
    if len(links) > MAX_ENTRANCES:
        raise PlanError(src, f"lists {len(links)} links (at most {MAX_ENTRANCES})",
                        "list fewer lifts and stairs")
    for i, e in enumerate(links):
        # a lift or stairs of a building drawn one image a level: the same id on each level
        if not isinstance(e, dict) or "px" not in e or not isinstance(e.get("id"), (str, int)) \
                or isinstance(e.get("id"), bool) or e.get("kind") not in ("lift", "stairs"):
            raise PlanError(src, f"links[{i}] needs id, kind (lift or stairs) and px",
                            "fix links (see docs/plan-formats.md)")
        name = e.get("name")
        ann.entrances.append(EntranceNote(
            _name(src, name, f"links[{i}].name") if name else str(e["id"]),
            _pt(src, e["px"], f"links[{i}].px"), frozenset({e["kind"]}),
            _name(src, str(e["id"]), f"links[{i}].id")))
    return ann


def check_inside(ann: Annotations, shape: tuple[int, ...], source: Any = None) -> None:
    """Every annotated point (room labels and outlines, door centres, entrances) lies on
    the image of ``shape`` (rows, cols): col in -0.5..cols-0.5, row in -0.5..rows-0.5
    (pixel centres at whole numbers). :class:`PlanError` naming the annotation file (else
    ``source``) and the first point outside."""
    rows, cols = int(shape[0]), int(shape[1])
    src = ann.source or source or "annotations"

    def check(pt: Point, what: str) -> None:
        c, r = pt
        if not (-0.5 <= c <= cols - 0.5 and -0.5 <= r <= rows - 0.5):
            raise PlanError(src, f"{what} [{c:g}, {r:g}] is outside the image ({cols} x {rows} px: "
                                 f"col 0..{cols - 1}, row 0..{rows - 1})",
                            "give pixels of this image, (col, row) from its top-left corner")
    for i, rn in enumerate(ann.rooms):
        label = f"room {show(rn.name)}" if rn.name else f"rooms[{i}]"
        check(rn.label_px, f"{label} label_px")
        for q in rn.polygon_px:
            check(q, f"{label} polygon_px point")
    for i, d in enumerate(ann.doors):
        check(d.centre_px, f"door {show(d.name)} centre_px" if d.name else f"doors[{i}].centre_px")
    for e in ann.entrances:
        check(e.px, f"entrance {show(e.name)} px")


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
