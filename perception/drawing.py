"""What kind of image a raster plan is, and the ink of a drawing (stage 1, before walls).

Kinds (``docs/plan-formats.md``, "Kinds of image"):

* ``occupancy map`` -- white free, black walls, grey (or black) unknown around the mapped
  area; read with Nav2's thresholds.
* ``wall raster``   -- strokes on a transparent background (RGBA, most pixels alpha < 128):
  whatever is opaque is ink, whatever its colour (CAD layers exported without paper).
* ``filled plan``   -- walls drawn as solid strokes thicker than ``wall_min_m``; thin strokes
  (door swings, text, furniture) are no walls (:func:`perception.freespace.blueprint_walls`).
* ``line drawing``  -- walls drawn as 1-3 px lines or outlines (every long stroke is a wall,
  the hollow inside of a drawn wall outline is wall too: :func:`line_walls`).

Polarity: ``dark on light`` (ink darker than the paper) or ``light on dark`` (a CAD screen
export: light lines on black); a light-on-dark drawing is inverted before anything else.
Floor fills (corridors drawn grey, rooms coloured) are floor, not wall: with fills the ink is
what is clearly darker than its *local* background (a grey closing wider than any wall),
not what is darker than one global threshold.

Arrays are (rows, cols) ``uint8`` grey unless said otherwise; lengths in metres.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

__all__ = ["ImageKind", "detect_kind", "drawing_gray", "floor_fills", "local_ink", "line_walls",
           "colour_layers", "layer_masks", "swing_arcs", "KINDS", "STYLE_OF_KIND"]

#: the kinds of image, and the pipeline style each is read in
KINDS = ("line drawing", "filled plan", "wall raster", "occupancy map")
STYLE_OF_KIND = {"line drawing": "lines", "filled plan": "blueprint", "wall raster": "lines",
                 "occupancy map": "occupancy"}

# a pixel counts as paper at this grey level and above; the frame test of an occupancy map
_PAPER = 235
# light strokes on dark: the light pixels' stroke half-width (px) stays under this
_THIN_PX = 3.0


@dataclass(frozen=True)
class ImageKind:
    """``kind`` one of :data:`KINDS` (refined from ``drawing`` to line drawing / filled plan
    once the walls are looked at); ``polarity`` ``dark on light`` or ``light on dark``;
    ``transparent``: the background is transparent; ``fills``: floor drawn as grey or colour
    areas; ``reason``: why, in a few words; ``forced``: given by ``--style``."""

    kind: str
    polarity: str = "dark on light"
    transparent: bool = False
    fills: bool = False
    reason: str = ""
    forced: bool = False

    def line(self) -> str:
        """One line for the user: ``line drawing, dark on light (why)``."""
        extra = ", transparent background" if self.transparent else ""
        extra += ", grey/colour floor fills" if self.fills else ""
        how = "given by --style" if self.forced else self.reason
        return f"{self.kind}, {self.polarity}{extra} ({how})"


def _transparent(img: np.ndarray) -> bool:
    return img.ndim == 3 and img.shape[2] == 4 and float(np.mean(_alpha8(img) < 128)) > 0.5


def _alpha8(img: np.ndarray) -> np.ndarray:
    a = img[:, :, 3]
    return (a >> 8).astype(np.uint8) if a.dtype == np.uint16 else a


def drawing_gray(img: np.ndarray) -> np.ndarray:
    """The grey image a drawing is read from (ink dark, paper 255): a transparent
    background (RGBA, most pixels alpha < 128) gives ``255 - alpha`` (every opaque stroke is
    ink whatever its colour, transparent is paper); anything else
    :func:`perception.loading.to_gray` (colour averaged, alpha composited on white, 16 bit
    scaled, palette and CMYK already decoded to BGR)."""
    from perception.loading import to_gray

    if _transparent(img):
        return np.ascontiguousarray(255 - _alpha8(img))
    return to_gray(img)


def _frame(gray: np.ndarray) -> np.ndarray:
    h, w = gray.shape
    k = max(1, min(h, w) // 50)
    return np.concatenate([gray[:k].ravel(), gray[-k:].ravel(), gray[:, :k].ravel(),
                           gray[:, -k:].ravel()])


def _sub(gray: np.ndarray, limit: int = 4_000_000) -> np.ndarray:
    """Every s-th pixel so that at most ``limit`` remain (statistics of a big sheet)."""
    s = max(1, int(math.ceil(math.sqrt(gray.size / limit))))
    return gray[::s, ::s]


def _light_is_thin(gray: np.ndarray) -> bool:
    """The light pixels are strokes (half-width under ``_THIN_PX`` for 99 % of them), not
    areas: light lines on a dark screen, not the free space of an occupancy map."""
    light = (gray >= 128).astype(np.uint8)
    if not light.any():
        return False
    dt = cv2.distanceTransform(light, cv2.DIST_L2, cv2.DIST_MASK_3)
    return float(np.percentile(dt[light > 0], 99)) <= _THIN_PX


def colour_layers(image: np.ndarray, ink: np.ndarray, *, layer_share: float = 0.01,
                  colour_share: float = 0.25) -> np.ndarray | None:
    """The colour layers of a CAD drawing: ``uint8`` (rows, cols), 0 off ``ink``, ``k`` the
    k-th layer's ink (``k`` >= 1), or None when the drawing is no colour drawing.

    A CAD export draws each layer (walls, windows, doors, furniture, fixtures, text,
    hatching, dimensions) in its own colour, so that strokes of two colours that touch
    (a bed against a wall, a label across a tile pattern) are two things, not one. A layer
    is a colour (each channel quantised to 8 levels) holding at least ``layer_share`` of
    the ink; the ink of rarer colours (antialiased edges, blends) goes to the nearest layer
    colour. It is a colour drawing when at least ``colour_share`` of the ink is chromatic
    (channels 64 or more levels apart) and two layers or more hold 5 % of the ink each: a
    grey drawing with a coloured logo or a red route is read as one layer (None).
    ``image``: BGR or BGRA (8 or 16 bit); ``ink``: bool (rows, cols), the same grid."""
    if image.ndim != 3 or image.shape[2] < 3 or not ink.any():
        return None
    bgr = image[:, :, :3]
    if bgr.dtype == np.uint16:
        bgr = (bgr >> 8).astype(np.uint8)
    px = bgr[ink]                                   # (n, 3) the ink's colours
    spread = px.max(axis=1).astype(np.int16) - px.min(axis=1)
    if float(np.mean(spread >= 64)) < colour_share:
        return None
    q = px >> 5
    code = (q[:, 0].astype(np.int32) << 6) | (q[:, 1].astype(np.int32) << 3) | q[:, 2]
    count = np.bincount(code, minlength=512)
    share = count / float(code.size)
    major = np.flatnonzero(share >= layer_share)
    if int(np.count_nonzero(share >= 0.05)) < 2:
        return None
    # each major colour's mean, and every ink pixel to the nearest of them
    sums = np.stack([np.bincount(code, weights=px[:, c].astype(np.float64), minlength=512)
                     for c in range(3)], axis=1)
    centres = sums[major] / count[major, None]
    lut = np.zeros(512, np.uint8)
    lut[major] = np.arange(1, major.size + 1, dtype=np.uint8)
    lab = lut[code]
    rest = np.flatnonzero(lab == 0)
    if rest.size:
        d = ((px[rest, None, :].astype(np.float32) - centres[None, :, :].astype(np.float32)) ** 2).sum(axis=2)
        lab[rest] = (np.argmin(d, axis=1) + 1).astype(np.uint8)
    out = np.zeros(ink.shape, np.uint8)
    out[ink] = lab
    return out


def layer_masks(layers: np.ndarray, g: int, shape: tuple[int, int]) -> list[np.ndarray]:
    """Each layer of :func:`colour_layers` as a bool mask on a grid ``g`` times coarser
    (``shape`` = (rows, cols) of that grid; a block with any of the layer's ink is the
    layer's, as for the ink: a 1 px line survives)."""
    hs, ws = shape
    out = []
    for k in range(1, int(layers.max()) + 1):
        m = (layers[:hs * g, :ws * g] == k).view(np.uint8)
        if g > 1:
            m = cv2.resize(m * np.uint8(255), (ws, hs), interpolation=cv2.INTER_AREA) > 0
        else:
            m = m.view(bool)
        if m.any():
            out.append(np.ascontiguousarray(m))
    return out


def floor_fills(gray: np.ndarray, m_per_px: float | None = None) -> bool:
    """Large areas of a level between the ink and the paper (a grey corridor, coloured
    rooms): more than 3 % of the sheet in solid patches at least 0.25 m (or 5 px) across
    whose grey is neither paper nor the darkest ink. Scan noise and antialiased strokes
    never form such patches."""
    g = _sub(gray)
    dark = float(np.percentile(g, 0.5))
    paper = float(np.percentile(g, 99))
    if paper - dark < 48:
        return False
    mid = ((g > dark + 0.35 * (paper - dark)) & (g < paper - 20)).astype(np.uint8)
    k = 5 if m_per_px is None else max(5, int(round(0.25 / m_per_px * g.shape[0] / gray.shape[0])) | 1)
    solid = cv2.erode(mid, np.ones((k, k), np.uint8))
    return float(solid.mean()) > 0.03


def detect_kind(img: np.ndarray, m_per_px: float | None = None) -> ImageKind:
    """The kind of a decoded raster (see the module doc). ``drawing`` kinds come back as
    ``filled plan`` (with ``reason`` naming the frame); :func:`perception.freespace` turns a
    drawing whose walls are thin lines into a ``line drawing``."""
    if _transparent(img):
        return ImageKind("wall raster", transparent=True,
                         reason=f"{100 * float(np.mean(_alpha8(img) < 128)):.0f} % of the pixels transparent")
    gray = drawing_gray(img)
    g = _sub(gray)
    fr = _frame(g)
    paper = float(np.mean(fr >= _PAPER))
    if paper > 0.5:
        fills = floor_fills(gray, m_per_px)
        return ImageKind("filled plan", fills=fills,
                         reason=f"frame {100 * paper:.0f} % white paper")
    dark = float(np.mean(g < 128))
    if dark > 0.6 and float(np.mean(fr < 64)) > 0.5 and _light_is_thin(g):
        return ImageKind("line drawing", polarity="light on dark",
                         reason=f"{100 * dark:.0f} % dark, light thin strokes")
    grey = float(np.mean((fr > 64) & (fr < _PAPER)))
    why = (f"frame {100 * grey:.0f} % grey (unknown)" if grey >= 0.25
           else f"frame {100 * (1 - paper):.0f} % dark, light areas wide")
    return ImageKind("occupancy map", reason=why)


def local_ink(gray: np.ndarray, m_per_px: float, *, widest_wall_m: float = 1.0,
              contrast: int = 40) -> np.ndarray:
    """Ink of a drawing with floor fills: pixels at least ``contrast`` grey levels darker
    than their local background, the grey closing of the image by a square ``widest_wall_m``
    across (which removes every stroke narrower than that and keeps the fills). A grey
    corridor is its own background, so it is floor; a wall on it is ink. bool (rows, cols)."""
    k = max(3, int(math.ceil(widest_wall_m / m_per_px)) | 1)
    ker = cv2.getStructuringElement(cv2.MORPH_RECT, (k, k))
    bg = cv2.morphologyEx(gray, cv2.MORPH_CLOSE, ker)
    return cv2.subtract(bg, gray) >= contrast


def line_walls(ink: np.ndarray, m_per_px: float, *, text_max_m: float = 0.6,
               wall_max_m: float = 0.7, arcs: bool = True,
               swings: list | None = None, layers: list | None = None) -> np.ndarray:
    """Walls of a line drawing: every ink stroke (8-connected) longer than ``text_max_m``
    (shorter ones are glyphs, dots and symbols: a letter never closes a doorway) but for
    free-standing furniture symbols (under 2.0 m, drawn in outline, not long and thin like a
    piece of wall), plus the
    paper enclosed by wall lines that is thinner than ``wall_max_m`` (the hollow inside of
    a wall drawn as two lines). Door swings (:mod:`perception.door_arcs`: an arc with its
    leaf, open floor in its sweep) are taken out last when ``arcs`` (a swing closes no
    doorway; the hollows are found with them in place, so that an arc's end cut from a
    jamb opens no wall's hollow), and so is every quarter circle whose opening and sweep
    are open floor (its leaf found or not) and every arc that is no quarter; a quarter whose
    sweep is wall (a wall's rounded or chamfered corner) stays. ``swings`` (a list): the doors the swings mark
    (:class:`perception.door_arcs.Swing`, this grid) are appended to it. ``layers``: the
    colour layers of a CAD drawing (:func:`layer_masks`, bool masks of this grid whose union
    is ``ink``): the strokes are then judged layer by layer (a piece of furniture drawn
    against a wall in another colour is a free-standing symbol of its own layer). bool
    (rows, cols)."""
    from perception.door_arcs import arcs_mask, find_arcs, swings_of

    u8 = ink.view(np.uint8) if ink.dtype == bool else (ink > 0).astype(np.uint8)
    if layers:
        return _layered_walls(u8, layers, m_per_px, text_max_m, wall_max_m, arcs, swings)
    walls = _line_walls(u8, m_per_px, text_max_m, wall_max_m)
    if not arcs:
        return walls
    every, got = find_arcs(u8, m_per_px)
    if every is None:
        return walls
    # the doors among the arcs, judged on the walls without any arc (their sweeps open),
    # measured on the walls with them (the jambs whole)
    doors = swings_of(got, walls & ~every, m_per_px, jambs=walls)
    if swings is not None:
        swings.extend(doors)
    # taken out: the doors' arcs, and every quarter whose opening and sweep are open floor
    # though its leaf was not found (on a coarse grid a thin leaf is lost: left in, the arc
    # would close the doorway), and every arc that is no quarter (as fitted); a wall's rounded
    # or chamfered corner (a quarter whose sweep is wall) stays
    used = {i for d in doors for i in d.arcs}
    used |= {i for d in swings_of(got, walls & ~every, m_per_px, jambs=walls, need_leaf=False)
             for i in d.arcs}
    mask = arcs_mask(u8, [a for i, a in enumerate(got) if i in used or not a.square])
    if mask is not None:
        walls &= ~mask
    return walls


def _layered_walls(u8: np.ndarray, layers: list, m_per_px: float, text_max_m: float,
                   wall_max_m: float, arcs: bool, swings: list | None,
                   furniture_max_m: float = 2.0, door_share: float = 0.5,
                   least: int = 3) -> np.ndarray:
    """:func:`line_walls` of a colour drawing: each layer's walls (:func:`_layer_walls`),
    the hollows of their union, and the door swings looked for layer by layer (a swing
    drawn in a door layer touches no wall stroke there). In a door layer -- ``least`` arcs
    or more, at least ``door_share`` of them a door by the arc, its leaf, the far jamb and
    open floor in its opening and sweep (furniture's arcs, a chair's back or a basin's rim,
    mostly are not) -- no wall is asked for behind the hinge: a door at a wall's corner or
    at a partition's end, common in flats, has none, and the layer says what the arc is.
    In any other layer the hinge needs the wall behind it, as in a one-colour drawing.
    Arcs are taken out of the walls only where they are the walls' own strokes (a wall
    layer's rounded corner is kept as in :func:`line_walls`): a door layer gives no walls,
    and its leaf standing along a partition must not take the partition with it. Paper
    thinner than 0.25 m is wall (:func:`_thin_paper_walls`)."""
    from dataclasses import replace

    from perception.door_arcs import arcs_mask, find_arcs, swings_of

    walls = np.zeros(u8.shape, bool)
    wall_layer = []
    for m in layers:
        w, is_wall = _layer_walls(m.view(np.uint8), m_per_px, text_max_m, furniture_max_m)
        walls |= w
        wall_layer.append(is_wall)
    walls = _with_hollows(walls, m_per_px, wall_max_m)
    if not arcs:
        return walls
    found = []
    every = np.zeros(u8.shape, bool)
    for m in layers:
        e, got = find_arcs(m.view(np.uint8), m_per_px)
        found.append(got)
        if e is not None:
            every |= e
    open_ = walls & ~every
    out = np.zeros(u8.shape, bool)
    doors_ink = np.zeros(u8.shape, bool)  # the doors' arcs and leaves
    n = 0
    door_layer = [False] * len(layers)
    for k, (m, got, is_wall) in enumerate(zip(layers, found, wall_layer)):
        if not got:
            continue
        ds = swings_of(got, open_, m_per_px, jambs=walls)
        if len(got) >= least:
            loose = swings_of(got, open_, m_per_px, jambs=walls, behind=0.0)
            if len(loose) >= door_share * len(got):
                ds = loose
                door_layer[k] = True
        if ds:
            dm = arcs_mask(m.view(np.uint8), [got[i] for d in ds for i in d.arcs])
            if dm is not None:
                doors_ink |= dm
        if swings is not None:
            swings.extend(replace(d, arcs=tuple(i + n for i in d.arcs)) for d in ds)
        n += len(got)
        if is_wall:
            used = {i for d in ds for i in d.arcs}
            used |= {i for d in swings_of(got, open_, m_per_px, jambs=walls, need_leaf=False)
                     for i in d.arcs}
            mask = arcs_mask(m.view(np.uint8), [a for i, a in enumerate(got) if i in used or not a.square])
            if mask is not None:
                out |= mask
    walls &= ~out
    walls = _wall_pieces(walls, layers, wall_layer, doors_ink, m_per_px, text_max_m)
    walls = _continued_walls(walls, layers, [w or d for w, d in zip(wall_layer, door_layer)],
                             every, m_per_px, text_max_m)
    return _thin_paper_walls(walls, m_per_px)


def _wall_pieces(walls: np.ndarray, layers: list, wall_layer: list, doors: np.ndarray,
                 m_per_px: float, text_max_m: float, touch_m: float = 0.1) -> np.ndarray:
    """``walls`` with the pieces of a wall layer shorter than a glyph (``text_max_m``, left
    out by :func:`_layer_walls`) that are drawn to its walls -- within ``touch_m``, the
    thinnest wall's thickness: a line broken where another layer's line crosses it --
    and are neither a door's arc or leaf (``doors``: their ink; a leaf drawn in the wall
    layer stands from its hinge at a wall) nor a dash of a dashed line. A CAD drawing
    cuts a party wall's face where a duct's or a shaft's outline (another layer) meets it,
    0.5 m from its end (mlstruct floor302): without the piece the wall's hollow opens
    into the duct and the room beyond, read as a doorway between two flats. A piece only
    adds ink beside a wall; it closes no doorway unless it is drawn across one, and then
    it is wall in the drawing. ``walls`` (bool, rows x cols), ``layers``
    (:func:`layer_masks`), ``wall_layer`` (which are wall layers) on one grid of
    ``m_per_px``."""
    t = 2 * max(1, int(round(touch_m / m_per_px))) + 1
    ker = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (t, t))
    near = cv2.dilate(walls.view(np.uint8), ker) > 0
    at_door = cv2.dilate(doors.view(np.uint8), ker) > 0 if doors.any() else None
    add = np.zeros(walls.shape, bool)
    for m, is_wall in zip(layers, wall_layer):
        if not is_wall:
            continue
        u8 = (m & ~walls).view(np.uint8)
        n, lab, st, _ = cv2.connectedComponentsWithStats(u8, connectivity=8)
        if n <= 1:
            continue
        ext = np.maximum(st[:, cv2.CC_STAT_WIDTH], st[:, cv2.CC_STAT_HEIGHT]) * m_per_px
        cand = (ext < text_max_m) & (np.bincount(lab[near & (u8 > 0)], minlength=n) > 0)
        if at_door is not None:
            cand &= ~(np.bincount(lab[at_door & (u8 > 0)], minlength=n) > 0)
        cand[0] = False
        if cand.any():
            cand &= ~_dashed(lab, st, cand, m_per_px)
            add |= cand.view(np.uint8).take(lab).view(bool)
    return walls | add


def _continued_walls(walls: np.ndarray, layers: list, skip: list, arcs: np.ndarray | None,
                     m_per_px: float, text_max_m: float, gap_m: float = 0.25,
                     touch_m: float = 0.1) -> np.ndarray:
    """``walls`` with the walls a colour drawing draws in a layer that is no wall layer: a CAD drawing often ends a wall's face lines in
    the wall layer short of the wall it meets and draws the rest in the layer of what stands
    there -- the last 0.8-1 m of a party wall between two bathrooms in the fixtures' layer
    (the tub's and the tiles' outline), around a duct in the ducts' layer -- so that, the
    wall layer alone read, a channel runs from one room to the next beside the wall's end
    (mlstruct floor302: 8 such, each read as a doorway 0.8 m wide between two flats).

    The strokes of the other layers (``skip``: the wall layers and the door layers, whose
    leaves and swings are doors, not walls) that touch a wall -- within ``touch_m``, the
    thinnest wall's thickness: a line that stops a hair short of a wall is drawn to it --
    and are longer than ``text_max_m`` (no glyph; arcs taken out) are drawn with the walls
    only to find the paper between them and the walls that no disc ``gap_m`` across fits in;
    of that paper, what runs on from a wall's own hollow (the paper between the wall
    layer's lines that no such disc fits in, at a wall's open end) is the wall's body
    continued, and it and the strokes bounding it become wall. The slits of a tile pattern
    or between a bed and the wall run from no wall's hollow and stay floor. Nobody passes
    0.25 m (a door is 0.6 m or more: the narrowest leaf made, a WC's; rules/profiles.toml
    asks 0.8 m for a wheelchair), so no doorway is closed by it; what stands free in the
    room (a WC, a basin) is left as it is.
    ``walls`` (bool, rows x cols) and ``layers`` (:func:`layer_masks`) on one grid of
    ``m_per_px``; ``arcs`` the swing arcs' ink there (or None)."""
    d = int(round(gap_m / m_per_px)) | 1
    if d < 3 or not layers:
        return walls
    # touching: within ``touch_m``, the thinnest wall's thickness (a line drawn to a wall's
    # face but stopping a hair short of it, as CAD's layers often do, is drawn to it)
    t = 2 * max(1, int(round(touch_m / m_per_px))) + 1
    near = cv2.dilate(walls.view(np.uint8), cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (t, t))) > 0
    other = np.zeros(walls.shape, bool)
    for m, skipped in zip(layers, skip):
        if skipped:
            continue
        u8 = (m & ~arcs if arcs is not None else m).view(np.uint8)
        n, lab, st, _ = cv2.connectedComponentsWithStats(u8, connectivity=8)
        if n <= 1:
            continue
        ext = np.maximum(st[:, cv2.CC_STAT_WIDTH], st[:, cv2.CC_STAT_HEIGHT]) * m_per_px
        hit = np.bincount(lab[near & (u8 > 0)], minlength=n) > 0
        keep = hit & (ext >= text_max_m)
        keep[0] = False
        if keep.any():
            other |= keep.view(np.uint8).take(lab).view(bool)
    if not other.any():
        return walls
    ink = walls | other
    thin = _thin_paper_walls(ink, m_per_px, gap_m) & ~ink
    # only the thin paper that runs on from a wall's own hollow (the paper between the wall
    # layer's lines no disc fits in): a wall's body continued, not the slits of a tile
    # pattern or between a bed's outline and the wall
    hollow = _thin_paper_walls(walls, m_per_px, gap_m) & ~walls
    n, lab = cv2.connectedComponents(thin.view(np.uint8), connectivity=4)
    if n <= 1 or not hollow.any():
        return walls
    keep = np.bincount(lab[hollow & thin], minlength=n) > 0
    keep[0] = False
    if not keep.any():
        return walls
    body = keep.view(np.uint8).take(lab).view(bool)
    bound = other & (cv2.dilate(body.view(np.uint8), np.ones((3, 3), np.uint8)) > 0)
    return walls | body | bound


def _thin_paper_walls(walls: np.ndarray, m_per_px: float, gap_m: float = 0.25) -> np.ndarray:
    """``walls`` with the paper no disc ``gap_m`` across fits in (the hollow between a
    wall's two lines left open where the jamb's cap is drawn in another layer -- a door
    frame -- or by a fixture: open at one end, it is no enclosed hollow, and it would join
    the rooms either side of the wall as a channel of floor). Nobody passes 0.25 m; a door
    is 0.6 m or more; a room's corner loses under a pixel."""
    d = int(round(gap_m / m_per_px)) | 1
    if d < 3:
        return walls
    ker = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (d, d))
    paper = (~walls).view(np.uint8)
    wide = cv2.morphologyEx(paper, cv2.MORPH_OPEN, ker, borderType=cv2.BORDER_CONSTANT, borderValue=1)
    return walls | (wide == 0)


def _line_walls(u8: np.ndarray, m_per_px: float, text_max_m: float, wall_max_m: float,
                furniture_max_m: float = 2.0) -> np.ndarray:
    return _with_hollows(_long_strokes(u8, m_per_px, text_max_m, furniture_max_m), m_per_px,
                         wall_max_m)


def _layer_walls(u8: np.ndarray, m_per_px: float, text_max_m: float, furniture_max_m: float,
                 wall_share: float = 0.2, span_m: float = 3.0,
                 solid_m: float = 0.1) -> tuple[np.ndarray, bool]:
    """``(walls, wall layer)``: the walls among one colour layer's strokes. A wall layer
    (walls, partitions, windows, railings: at least ``wall_share`` of its ink in strokes
    spanning ``span_m`` or more, longer than any piece of furniture -- a bed, a sofa, a
    wardrobe are under 2.5 m; a long kitchen counter is a small part of a fixtures
    layer) gives every stroke
    longer than ``text_max_m`` but dashed lines (its small pieces are walls too: a bath's
    or a closet's partitions drawn as a box of their own); any other layer (furniture,
    fixtures, door leaves and swings, text, hatching, stair treads: less of its ink in
    strokes that long) gives only what is drawn solid (a pillar, a column: a disc
    ``solid_m`` across fits in its ink, as in no line and no glyph of a printed name), never
    an outline or a line, however long (a kitchen counter, a tile pattern, an axis)."""
    n, lab, st, _ = cv2.connectedComponentsWithStats(u8, connectivity=8)
    if n <= 1:
        return np.zeros(u8.shape, bool), False
    ext = np.maximum(st[:, cv2.CC_STAT_WIDTH], st[:, cv2.CC_STAT_HEIGHT]) * m_per_px
    area = st[:, cv2.CC_STAT_AREA].astype(np.int64)
    area[0] = 0
    long_ink = int(area[ext >= span_m].sum())
    keep = ext >= text_max_m
    is_wall = long_ink >= wall_share * int(area.sum())
    if is_wall:
        keep[0] = False
        if keep.any():
            keep &= ~_dashed(lab, st, keep, m_per_px)
    else:
        # solid: a disc solid_m across fits in it (a line of text, a hatch, a leaf never)
        dt = cv2.distanceTransform(u8, cv2.DIST_L2, cv2.DIST_MASK_3)
        thick = np.bincount(lab[dt >= max(1.0, 0.5 * solid_m / m_per_px)], minlength=n) > 0
        keep &= thick
        keep[0] = False
    return keep.view(np.uint8).take(lab).view(bool), is_wall


def _long_strokes(u8: np.ndarray, m_per_px: float, text_max_m: float,
                  furniture_max_m: float) -> np.ndarray:
    """The strokes of ``u8`` that are walls: long ones but free-standing symbols."""
    ink = u8
    n, lab, st, _ = cv2.connectedComponentsWithStats(u8, connectivity=8)
    ext = np.maximum(st[:, cv2.CC_STAT_WIDTH], st[:, cv2.CC_STAT_HEIGHT])
    keep = ext * m_per_px >= text_max_m
    # a free-standing symbol (a desk, a bed, a table with chairs: under furniture_max_m,
    # drawn in outline, so under half of its box is ink) is no wall; a pillar drawn solid
    # and a short partition (a thin box full of ink) are
    box = st[:, cv2.CC_STAT_WIDTH].astype(np.int64) * st[:, cv2.CC_STAT_HEIGHT]
    hollow = st[:, cv2.CC_STAT_AREA] < 0.5 * box
    symbol = keep & (ext * m_per_px < furniture_max_m) & hollow
    symbol[0] = False
    # a short partition drawn as its outline, down to PARTITION_MIN_M long (shorter than a
    # glyph may be): a wall piece's closed outline (:func:`_wall_outline`)
    short = ~keep & (ext * m_per_px >= PARTITION_MIN_M) & hollow
    short[0] = False
    for k in np.flatnonzero(symbol | short):
        x0, y0, ww, hh = (int(v) for v in st[k, :4])
        yy, xx = np.nonzero(lab[y0:y0 + hh, x0:x0 + ww] == k)
        if symbol[k]:
            # a piece of wall drawn as its outline is long and thin (3:1 and more), a
            # symbol is not: the spread of its pixels along and across its main axis
            ev = np.linalg.eigvalsh(np.cov(np.stack([xx, yy]).astype(float))) if xx.size > 2 else (0, 0)
            if ev[0] <= 0 or math.sqrt(ev[1] / ev[0]) >= 3.0:
                symbol[k] = False
                continue
        if _wall_outline(xx, yy, m_per_px):
            symbol[k] = False
            keep[k] = True
    keep &= ~symbol
    keep[0] = False
    return keep.view(np.uint8).take(lab).view(bool) if n > 1 else np.zeros(ink.shape, bool)


#: the shortest free-standing partition kept when drawn as its closed outline (m): a piece
#: of wall between two doors or a screen is longer; a glyph's closed outline ("0", "D") is
#: shorter or no thin rectangle
PARTITION_MIN_M = 0.5


def _wall_outline(xx: np.ndarray, yy: np.ndarray, m_per_px: float, *,
                  thick_m: tuple[float, float] = (0.1, 0.4), min_ratio: float = 2.5,
                  on_frac: float = 0.9) -> bool:
    """Whether the pixels ``xx``, ``yy`` (cols, rows of one stroke) are the closed outline of
    a piece of wall: a rectangle (any angle) ``thick_m`` thick -- a partition's or a wall's
    body, 0.1-0.4 m (a wall is at most 0.45 m thick; a table, a bed, a desk are 0.6 m
    and more across, a door leaf under 0.1 m) -- at least ``min_ratio`` times as long (a
    bedside cabinet or a shelf 0.4 x 0.8 m is not), and at least
    :data:`PARTITION_MIN_M` long, the stroke on its four sides (``on_frac`` of the
    rectangle's outline has ink within a pixel and a half, ``on_frac`` of the ink is on the
    outline: no stroke inside, as a sink's basin or a bed's pillow). Lengths measured on
    the stroke's centre line (the rectangle through the middle of its pen)."""
    if xx.size < 8:
        return False
    pts = np.stack([xx, yy], axis=1).astype(np.float32)
    (cx, cy), (w, h), ang = cv2.minAreaRect(pts)
    t_px, l_px = min(w, h), max(w, h)
    t_m, l_m = t_px * m_per_px, l_px * m_per_px
    if not (thick_m[0] - 1.5 * m_per_px <= t_m <= thick_m[1] + 1.5 * m_per_px):
        return False
    if l_m < PARTITION_MIN_M or l_px < min_ratio * t_px:
        return False
    # the rectangle's outline, through the middle of the pen: the box shrunk by half the
    # pen's width (the stroke's pixels per unit of outline)
    pen = max(1.0, xx.size / max(2.0 * (w + h), 1.0))
    inner = ((cx, cy), (max(w - (pen - 1.0), 1.0), max(h - (pen - 1.0), 1.0)), ang)
    corners = cv2.boxPoints(inner)
    x0, y0 = int(math.floor(min(xx.min(), corners[:, 0].min()))) - 3, \
        int(math.floor(min(yy.min(), corners[:, 1].min()))) - 3
    x1, y1 = int(math.ceil(max(xx.max(), corners[:, 0].max()))) + 4, \
        int(math.ceil(max(yy.max(), corners[:, 1].max()))) + 4
    ink = np.zeros((y1 - y0, x1 - x0), np.uint8)
    ink[yy - y0, xx - x0] = 1
    line = np.zeros_like(ink)
    cv2.polylines(line, [np.round(corners - (x0, y0)).astype(np.int32)], True, 1, 1)
    near_ink = cv2.dilate(ink, np.ones((3, 3), np.uint8))
    band = cv2.dilate(line, np.ones((int(2 * math.ceil(pen / 2.0)) + 1,) * 2, np.uint8))
    covered = np.count_nonzero(line & near_ink) / max(np.count_nonzero(line), 1)
    on_line = np.count_nonzero(ink & band) / max(np.count_nonzero(ink), 1)
    return covered >= on_frac and on_line >= on_frac


def _dashed(lab: np.ndarray, st: np.ndarray, cand: np.ndarray, m_per_px: float, *,
            dash_max_m: float = 2.0, gap_max_m: float = 1.5, chain: int = 3,
            spread: float = 0.3) -> np.ndarray:
    """Which components (of ``lab``, among ``cand``) are dashes of a dashed line (an axis,
    grid, centre or hidden line of a CAD drawing, drawn across rooms and corridors): a
    straight stroke (no thicker than 0.06 m or 3 px across, four times as long as thick)
    under ``dash_max_m`` long (a wall between two doors or columns that stands free of any
    other wall is longer), one of ``chain`` or more such strokes in a row, each on the line
    of the next (5 degrees, 0.06 m) and at most ``gap_max_m`` from it (a centre line's gap
    holds a dot, a glyph-sized stroke dropped before: dash-dot-dash spans about 1.5 m), of
    one length (the lengths' coefficient of variation at most ``spread``: a linetype
    repeats one dash; the pieces of a wall broken by doors differ). bool over the labels."""
    out = np.zeros(cand.size, bool)
    tol = max(3.0, 0.06 / m_per_px)
    ids, segs = [], []
    for k in np.flatnonzero(cand):
        x0, y0, ww, hh = (int(v) for v in st[k, :4])
        if max(ww, hh) * m_per_px > dash_max_m * 1.01 + m_per_px:
            continue
        yy, xx = np.nonzero(lab[y0:y0 + hh, x0:x0 + ww] == k)
        if xx.size < 3:
            continue
        p = np.stack([xx + x0, yy + y0], axis=1).astype(float)
        c = p.mean(axis=0)
        _, vec = np.linalg.eigh(np.cov((p - c).T))
        d = vec[:, 1]
        a = (p - c) @ d
        e = (p - c) @ np.array([-d[1], d[0]])
        thick = float(e.max() - e.min())
        length = float(a.max() - a.min())
        if thick > tol or length < 4 * max(thick, 1.0):
            continue
        ids.append(k)
        segs.append((c[0], c[1], d[0], d[1], a.min(), a.max()))
    if len(ids) < chain:
        return out
    s = np.array(segs)
    cx, cy, dx, dy, a0, a1 = s.T
    # pairs on one line: directions within 5 degrees, each centre on the other's line
    cos = np.abs(dx[:, None] * dx[None, :] + dy[:, None] * dy[None, :])
    rx, ry = cx[None, :] - cx[:, None], cy[None, :] - cy[:, None]
    off = np.abs(rx * -dy[:, None] + ry * dx[:, None])
    along = rx * dx[:, None] + ry * dy[:, None]           # j's centre along i's line
    # the gap between the two strokes along the line (negative: they overlap)
    half_i = 0.5 * (a1 - a0)
    gap = np.abs(along) - half_i[:, None] - half_i[None, :]
    g = gap_max_m / m_per_px
    link = (cos >= math.cos(math.radians(5.0))) & (off <= tol) & (gap > 0) & (gap <= g)
    np.fill_diagonal(link, False)
    link |= link.T
    # the chains: components of the link graph
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import connected_components

    _, comp = connected_components(csr_matrix(link), directed=False)
    size = np.bincount(comp)
    ln = a1 - a0
    mean = np.bincount(comp, weights=ln) / size
    sd = np.sqrt(np.maximum(np.bincount(comp, weights=ln * ln) / size - mean ** 2, 0.0))
    ok = (size >= chain) & (sd <= spread * mean)
    ids = np.asarray(ids)
    out[ids[ok[comp]]] = True
    return out


def _with_hollows(walls: np.ndarray, m_per_px: float, wall_max_m: float) -> np.ndarray:
    """``walls`` with the paper enclosed by wall lines thinner than ``wall_max_m``."""
    ink = walls
    # paper between two wall lines: enclosed, and no disc wider than wall_max_m fits in it
    paper = (~walls).view(np.uint8)
    n, lab, st, _ = cv2.connectedComponentsWithStats(paper, connectivity=4)
    if n <= 1:
        return walls
    h, w = ink.shape
    x, y, ww, hh = (st[:, i] for i in range(4))
    inner = (x > 0) & (y > 0) & (x + ww < w) & (y + hh < h)
    inner[0] = False
    lim = 0.5 * wall_max_m / m_per_px
    if not inner.any():
        return walls
    dt = cv2.distanceTransform(paper, cv2.DIST_L2, cv2.DIST_MASK_3)
    # a component is thin when none of its pixels is farther than lim from ink: count its
    # pixels that are (one pass, no per-label sort)
    wide = np.bincount(lab[dt > lim], minlength=n)
    del dt
    thin = inner & (wide == 0)
    if thin.any():
        walls |= thin.view(np.uint8).take(lab).view(bool)
    return walls


def swing_arcs(ink: np.ndarray, m_per_px: float, **kw) -> np.ndarray | None:
    """Door-swing arcs among the ink of a line drawing, as a bool mask of ``ink``'s grid
    (None: none found): :func:`perception.door_arcs.find_arcs`."""
    from perception.door_arcs import find_arcs

    return find_arcs(ink, m_per_px, **kw)[0]
