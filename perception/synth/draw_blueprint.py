"""Draw a building as an architectural blueprint: white paper, thick dark walls, door openings
with thin door-swing arcs, printed room labels, optional scan noise.

Grey levels: paper 255, walls and ink 30 (a slightly grey black, as scanned drawings are).
A room's label point is free paper: the text is printed just above it.
"""

from __future__ import annotations

import cv2
import numpy as np

from perception.synth import raster
from perception.synth.building import (Building, Placement, add, corridor_polygons,
                                       door_opening, end_kinds, entrance_frame, entrance_opening,
                                       grow_convex)
from perception.synth.noise import scan_noise

PAPER, INK = 255, 30
FONT = cv2.FONT_HERSHEY_SIMPLEX


def _walls_and_spaces(img, b: Building, pl: Placement, wall_value: int, free_value: int) -> None:
    """Every space grown by the wall thickness in ``wall_value``, then every space's free
    interior and every door/entrance opening in ``free_value``."""
    kinds = end_kinds(b)
    ext = pl.m_per_px  # openings reach one pixel into the spaces either side, so no sliver stays
    for c in b.corridors:
        raster.fill(img, pl.pxs(corridor_polygons(b, c, kinds[c.id], b.wall)), wall_value)
    for r in b.rooms:
        raster.fill(img, pl.pxs(grow_convex(r.polygon, b.wall)), wall_value)
    for c in b.corridors:
        raster.fill(img, pl.pxs(corridor_polygons(b, c, kinds[c.id])), free_value)
    for r in b.rooms:
        raster.fill(img, pl.pxs(r.polygon), free_value)
    for d in b.doors:
        raster.fill(img, pl.pxs(door_opening(d, b.wall, ext)), free_value)
    for e in b.entrances:
        raster.fill(img, pl.pxs(entrance_opening(b, e, ext)), free_value)


def draw_spaces(img, b: Building, pl: Placement, wall_value: int, free_value: int) -> None:
    _walls_and_spaces(img, b, pl, wall_value, free_value)


def _door_swings(img, b: Building, pl: Placement, thin: int) -> None:
    """Leaf (a line) and swing (a quarter circle) of every door, inside its room; the leaf
    stands open at right angles to the wall from the hinge jamb. An opening (tag
    "opening") has no leaf."""
    for d in b.doors:
        if "opening" in d.tags:
            continue
        hinge = add(add(d.centre, d.normal, b.wall / 2), d.along, d.hinge * d.width / 2)
        tip = add(hinge, d.normal, d.width)
        h, t = pl.px(hinge), pl.px(tip)
        other = pl.px(add(hinge, d.along, -d.hinge * d.width))
        a1 = raster.angle_deg((t[0] - h[0], t[1] - h[1]))
        a2 = raster.angle_deg((other[0] - h[0], other[1] - h[1]))
        if (a2 - a1) % 360.0 > 180.0:
            a1, a2 = a2, a1
        if a2 < a1:
            a2 += 360.0
        r = d.width / pl.m_per_px
        raster.line(img, h, t, INK, thin + 1)
        raster.arc(img, h, r, a1, a2, INK, thin)


def _entrance_sills(img, b: Building, pl: Placement, thin: int) -> None:
    """A thin sill line across each entrance at the outer face of the wall: the drawing shows
    where the building ends; the opening itself stays free. Two pixels thick so that it also
    closes the outline for an 8-connected flood fill at any rotation."""
    for e in b.entrances:
        p, d, n = entrance_frame(b, e)
        outer = add(p, d, b.wall + (thin + 1) / 2 * pl.m_per_px)  # the line lies outside the wall
        raster.line(img, pl.px(add(outer, n, -e.width / 2)), pl.px(add(outer, n, e.width / 2)),
                    INK, thin + 1)


def label_text_box(name: str, label_px, m_per_px: float, text_m: float = 0.45):
    """(origin (col,row) for cv2.putText, font scale, thickness) so the text is centred on the
    label point's column with its bottom a few pixels above it."""
    px_h = max(6.0, text_m / m_per_px)
    scale = px_h / 22.0  # Hershey simplex capitals are ~22 px tall at scale 1
    thick = max(1, int(round(px_h / 12)))
    (w, h), baseline = cv2.getTextSize(name, FONT, scale, thick)
    gap = max(2, int(round(0.1 / m_per_px))) + thick + baseline  # descenders (g, p) included
    org = (int(round(label_px[0] - w / 2)), int(round(label_px[1] - gap)))
    return org, scale, thick


def _labels(img, b: Building, pl: Placement) -> None:
    for r in b.rooms:
        org, scale, thick = label_text_box(r.name, pl.px(r.label), pl.m_per_px)
        cv2.putText(img, r.name, org, FONT, scale, INK, thick, cv2.LINE_AA)


def draw(b: Building, pl: Placement, noise: float, rng, labels: bool = True,
         door_arcs: bool = True, lettering=None) -> np.ndarray:
    """The blueprint. ``lettering``: ``(rng, texts)`` to print the rooms' names in varied
    fonts, sizes and orientations with texts that are no name
    (:func:`perception.synth.lettering.draw_lettering`, its truth records appended to
    ``texts``) instead of the plain labels."""
    img = np.full(pl.shape, PAPER, dtype=np.uint8)
    _walls_and_spaces(img, b, pl, INK, PAPER)
    thin = max(1, int(round(0.025 / pl.m_per_px)))
    if door_arcs:
        _door_swings(img, b, pl, thin)
    _entrance_sills(img, b, pl, thin)
    if lettering is not None:
        from perception.synth.lettering import draw_lettering

        lettering[1].extend(draw_lettering(img, b, pl, lettering[0], INK, PAPER))
    elif labels:
        _labels(img, b, pl)
    if noise > 0:
        scan_noise(img, noise, rng, INK)
    return img
