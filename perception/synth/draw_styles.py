"""Drawings that look like real blueprints, with the same exact ground truth (docs/synth.md).

Styles (``generate(style=...)``):

* ``lines``  -- every wall drawn as its outline in 1-3 px lines (``line_px``), door leaves and
  swing arcs, furniture symbols, entrance gaps in the outer wall with no sill;
* ``filled`` -- colour: walls solid dark, corridors filled grey, rooms filled in light colours,
  door leaves and arcs, furniture, entrance gaps;
* ``rgba``   -- the ``lines`` drawing in colour strokes on a transparent background (BGRA),
  as CAD wall rasters are exported.

All three carry, outside the building, a dimension line with ticks and its length, a scale bar
(alternate black and white metres) and a title block (a framed box with "FLOOR 4" and the
scale), unless ``extras`` is False. ``jpeg`` (a quality, 0 = off) passes the image through
JPEG compression. Room names are not printed (a room's label point stays free paper).

Geometry in metres as :mod:`perception.synth.building`; pixels ``(col, row)``.
"""

from __future__ import annotations

import cv2
import numpy as np

from perception.synth import raster
from perception.synth.building import Building, Placement, add
from perception.synth.draw_blueprint import _door_swings, _walls_and_spaces

PAPER, INK = 255, 30
CORRIDOR_GREY = 200
ROOM_COLOURS = ((236, 222, 200), (205, 235, 215), (215, 215, 245), (240, 230, 205), (225, 240, 245))
STROKE_BGR = (242, 112, 113)  # the rgba style's strokes (a CAD layer's blue)
FONT = cv2.FONT_HERSHEY_SIMPLEX
#: margin around the building for the scale bar, dimension line and title block (metres)
EXTRAS_MARGIN_M = 5.0

STYLES = ("lines", "filled", "rgba")


def _wall_mask(b: Building, pl: Placement) -> np.ndarray:
    m = np.zeros(pl.shape, np.uint8)
    _walls_and_spaces(m, b, pl, 1, 0)
    return m


def _outline(walls: np.ndarray, px: int) -> np.ndarray:
    """The ``px``-wide rim of the wall mask: each wall drawn as its outline."""
    k = 2 * px + 1
    inner = cv2.erode(walls, cv2.getStructuringElement(cv2.MORPH_RECT, (k, k)))
    return (walls > 0) & (inner == 0)


def _furniture(img, b: Building, pl: Placement, value, thick: int) -> None:
    """A desk (1.0 x 0.5 m outline) and a chair (0.2 m circle) in every room that has a
    door, 3 m in from the door, clear of the walls and of the room's label point."""
    seen = set()
    for d in b.doors:
        if d.room in seen or d.room is None:  # None: a suite's front door into its hall
            continue
        seen.add(d.room)
        room = b.room(d.room)
        depth = _depth(room.polygon, d.centre, d.normal)
        if depth < 3.6:
            continue
        c = add(d.centre, d.normal, min(3.4, depth - 1.0))
        h = [add(add(c, d.along, sa * 0.5), d.normal, sn * 0.25) for sa, sn in
             ((-1, -1), (1, -1), (1, 1), (-1, 1))]
        pts = [pl.px(p) for p in h]
        for i in range(4):
            raster.line(img, pts[i], pts[(i + 1) % 4], value, thick)
        ch = pl.px(add(c, d.normal, -0.55))
        cv2.circle(img, (int(round(ch[0])), int(round(ch[1]))), max(2, int(round(0.2 / pl.m_per_px))),
                   value, thick, cv2.LINE_8)


def _depth(poly, p, n) -> float:
    """How far the room ``poly`` reaches from ``p`` along ``n`` (metres)."""
    return max((q[0] - p[0]) * n[0] + (q[1] - p[1]) * n[1] for q in poly)


def _text(img, s: str, org, px_h: float, value, thick: int = 1) -> None:
    cv2.putText(img, s, (int(org[0]), int(org[1])), FONT, max(0.3, px_h / 22.0), value, thick,
                cv2.LINE_AA)


def _extras(img, walls: np.ndarray, m_per_px: float, value) -> None:
    """Dimension line above the building, scale bar below it, title block at its lower right:
    all outside the building's bounding box, on the paper."""
    x, y, w, h = cv2.boundingRect(walls)
    H, W = walls.shape[:2]
    one = 1.0 / m_per_px
    t = max(1, int(round(0.03 / m_per_px)))
    txt = max(8.0, 0.5 * one)
    # dimension line 1.5 m above, ticks at both ends, its length printed above it
    yd = int(y - 1.5 * one)
    if yd > txt + 2:
        cv2.line(img, (x, yd), (x + w - 1, yd), value, t)
        for xe in (x, x + w - 1):
            cv2.line(img, (xe, int(yd - 0.3 * one)), (xe, int(yd + 0.3 * one)), value, t)
        _text(img, f"{w * m_per_px:.2f}", (x + w // 2 - 2 * txt, yd - 0.3 * one), txt, value)
    # scale bar 2 m below: 5 boxes of 1 m, alternate filled, "0  5 m"
    yb = int(y + h + 2.0 * one)
    if yb + 0.4 * one + txt < H:
        for i in range(5):
            p0 = (int(x + i * one), yb)
            p1 = (int(x + (i + 1) * one), int(yb + 0.3 * one))
            cv2.rectangle(img, p0, p1, value, -1 if i % 2 == 0 else t)
        _text(img, "0", (x, yb + 0.3 * one + txt + 2), txt, value)
        _text(img, "5 m", (x + 5 * one, yb + 0.3 * one + txt + 2), txt, value)
    # title block: a framed box 8 x 2.5 m below the lower right corner
    bx1, by0 = x + w - 1, int(y + h + 1.5 * one)
    bx0, by1 = int(bx1 - 8 * one), int(by0 + 2.5 * one)
    if by1 < H - 1 and bx0 > 0:
        cv2.rectangle(img, (bx0, by0), (bx1, by1), value, t)
        cv2.line(img, (bx0, int(by0 + 1.5 * one)), (bx1, int(by0 + 1.5 * one)), value, t)
        _text(img, "FLOOR 4", (bx0 + 0.3 * one, by0 + 1.2 * one), 0.9 * one, value, max(1, t))
        _text(img, f"scale 1:{int(round(m_per_px * 1000 / 0.25))}", (bx0 + 0.3 * one, by1 - 0.3 * one),
              txt, value)


def draw(style: str, b: Building, pl: Placement, rng, *, line_px: int = 1, extras: bool = True,
         door_arcs: bool = True, furniture: bool = True, jpeg: int = 0) -> np.ndarray:
    """The image of ``b`` in ``style`` (see the module doc): uint8 grey (rows, cols) for
    ``lines``, BGR for ``filled``, BGRA for ``rgba``."""
    walls = _wall_mask(b, pl)
    thin = max(1, int(line_px))
    if style in ("lines", "rgba"):
        img = np.full(pl.shape, PAPER, np.uint8)
        img[_outline(walls, thin)] = INK
        if door_arcs:
            _door_swings(img, b, pl, 1)  # doors in a finer pen than walls, as drafted
        if furniture:
            _furniture(img, b, pl, INK, 1)
        if extras:
            _extras(img, walls, pl.m_per_px, INK)
        if style == "rgba":
            ink = 255 - img  # stroke coverage: opaque where drawn
            out = np.zeros(pl.shape + (4,), np.uint8)
            out[..., :3] = STROKE_BGR
            out[..., 3] = np.clip(ink.astype(np.int32) * 255 // (255 - INK), 0, 255).astype(np.uint8)
            return out
    elif style == "filled":
        img = np.full(pl.shape + (3,), PAPER, np.uint8)
        # floors first: corridors grey, rooms coloured, then walls solid over them
        from perception.synth.building import corridor_polygons, end_kinds

        kinds = end_kinds(b)
        for c in b.corridors:
            raster.fill(img, pl.pxs(corridor_polygons(b, c, kinds[c.id])), 0)
        for i, r in enumerate(b.rooms):
            cv2.fillPoly(img, [raster.fixed(pl.pxs(r.polygon))], ROOM_COLOURS[i % len(ROOM_COLOURS)],
                         cv2.LINE_8, raster.SHIFT)
        # the door openings' and entrances' floor is the corridor's grey
        from perception.synth.building import door_opening, entrance_opening

        for d in b.doors:
            raster.fill(img, pl.pxs(door_opening(d, b.wall, pl.m_per_px)), 0)
        for e in b.entrances:
            raster.fill(img, pl.pxs(entrance_opening(b, e, pl.m_per_px)), 0)
        img[img[..., 0] == 0] = CORRIDOR_GREY
        img[walls > 0] = INK
        if door_arcs:
            layer = np.full(pl.shape, PAPER, np.uint8)
            _door_swings(layer, b, pl, thin)
            img[layer < PAPER] = INK
        if furniture:
            layer = np.full(pl.shape, PAPER, np.uint8)
            _furniture(layer, b, pl, INK, thin)
            img[layer < PAPER] = (90, 60, 60)
        if extras:
            layer = np.full(pl.shape, PAPER, np.uint8)
            _extras(layer, walls, pl.m_per_px, INK)
            img[layer < PAPER] = INK
    else:
        raise ValueError(f"unknown drawing style {style!r}")
    if jpeg:
        ok, buf = cv2.imencode(".jpg", img, [cv2.IMWRITE_JPEG_QUALITY, int(jpeg)])
        img = cv2.imdecode(buf, cv2.IMREAD_UNCHANGED)
    return img
