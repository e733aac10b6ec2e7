"""The rooms issue 9's bar still missed on mlstruct floor302 (session 8), by their causes, on
generated drawings:

* a box drawn double -- a duct inside its frame, a bath tub's outline and its rim, lines
  0.05-0.09 m apart -- merges into one band on the coarse grid the swings are looked for on,
  and a circle cutting the band's inner corner passed for a door's swing with its leaf; its
  strokes were then taken out as an arc, and the duct's and the tub's lines no longer closed
  the wall they stand in (floor302: flat 701's two baths and 713's bath were one space with
  their bedroom or studio). On the drawing's own pixels no circle follows such a corner;
* two doors at adjacent jambs whose strokes touch (floor302's flat 702: the bath's door and
  the bedroom's beside it, their jambs' stubs drawn touching) are one piece of ink, and only
  one swing per piece was looked for: the bath's was never found.

The drawings are made here from generated geometry (the boxes' and the doors' own
positions are the truth)."""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest

from perception.door_arcs import find_arcs
from perception.synth import generate

from helpers_cad_sheet import door_swings, floor_and_walls, sheet_poly


def _box_drawn_double(img: np.ndarray, s: float, x: float, y: float, w: float, h: float,
                      gap: float) -> None:
    """A box ``w`` x ``h`` m at ``(x, y)`` m (its top-left corner) and its frame ``gap`` m
    outside its right and bottom sides (a duct in its frame; 1 px lines, into ``img``)."""
    p = lambda v: int(round(v / s))
    cv2.rectangle(img, (p(x), p(y)), (p(x + w), p(y + h)), 1, 1)
    cv2.line(img, (p(x + w + gap), p(y)), (p(x + w + gap), p(y + h + gap)), 1, 1)
    cv2.line(img, (p(x), p(y + h + gap)), (p(x + w + gap), p(y + h + gap)), 1, 1)


@pytest.mark.parametrize("s", [0.0159, 0.02])
def test_a_box_drawn_double_is_no_door_swing(s):
    """Boxes 0.4-0.7 m drawn double (frame 0.05-0.09 m outside two sides: floor302's ducts
    are 0.5-0.6 m, their frames 0.07-0.08 m off) give no arc at 0.0159 m/px (floor302's
    stroke grid) and no door's swing (a quarter with its leaf) at 0.02 m/px, where the
    swings are looked for on a grid 3 and 2 times coarser. (Before: 16-20 arcs at 0.0159
    m/px, 9-10 of them door-like; 5 door-like at 0.02 m/px with 0.05 m frames.)"""
    for gap in (0.05, 0.07, 0.09):
        img = np.zeros((int(12 / s), int(12 / s)), np.uint8)
        for i in range(4):
            for j in range(4):
                _box_drawn_double(img, s, 1 + 2.5 * i, 1 + 2.5 * j, 0.4 + 0.1 * i, 0.45 + 0.1 * j, gap)
        _, arcs = find_arcs(img, s)
        if s < 0.016:
            assert arcs == [], (gap, [(a.hinge, a.radius * s) for a in arcs])
        # (at 0.02 m/px a box's corner may still give a leafless arc, never a door's)
        assert not [a for a in arcs if a.square and a.leaf is not None], gap


def test_door_swings_beside_boxes_drawn_double_are_all_found():
    """A generated plan redrawn 3 times finer (0.0167 m/px) with its doors' leaves and
    swings, and in each room a box drawn double against its walls: every door of the truth
    has its swing found (hinge within 0.15 m, radius its width within 0.1 m), and no swing
    is found at a box."""
    k = 3
    t = generate(layout="T", style="lines", seed=0).truth
    s, free, edge = floor_and_walls(t, k)
    doors = door_swings(t, free.shape, k)
    boxes = np.zeros(free.shape, np.uint8)
    corners = []
    for r in t["rooms"]:
        poly = sheet_poly(r["polygon_px"], k)
        x1, y1 = poly.max(axis=0) * s
        # against the room's far corner, clear of its door's swing
        w, h, gap = 0.55, 0.6, 0.07
        x, y = x1 - w - gap - 0.01, y1 - h - gap - 0.01
        _box_drawn_double(boxes, s, x, y, w, h, gap)
        corners.append((x, y, w, h))
    ink = (doors | boxes | edge.view(np.uint8)) > 0
    _, on_boxes = find_arcs(boxes, s)
    assert on_boxes == []
    _, arcs = find_arcs(doors.astype(bool) | boxes.astype(bool), s)
    for d in t["doors"]:
        q = sheet_poly(d["opening_px"], k)
        c = q.mean(axis=0)
        width = d["width_m"] / s
        near = [a for a in arcs if math.dist(a.hinge, c) <= width]
        assert any(abs(a.radius - width) * s <= 0.1 for a in near), (d["id"], [(a.hinge, a.radius * s) for a in near])
    for x, y, w, h in corners:
        box_c = np.array([x + w / 2, y + h / 2]) / s
        assert not any(math.dist(a.hinge, box_c) * s <= 0.6 for a in arcs), (x, y)
    assert ink.any()


def _two_doors(s: float, ra: float, rb: float, rot: float, gap: float = 0.1, sq: float = 0.06):
    """``(ink uint8 0/1, [hinge of A, hinge of B] px)``: two doors at adjacent jambs whose
    strokes touch (floor302's flat 702: a bath's door and the bedroom's beside it): A
    hinged at H, its opening running north, its leaf (``ra`` m) west, its swing between;
    B (``rb`` m) hinged ``gap`` m south and ``rb`` east of H, its opening running west to
    H's jamb, its leaf south; a square ``sq`` m across at each jamb (the frames' stubs);
    the whole turned by ``rot`` degrees."""
    n = int(4 / s)
    img = np.zeros((n, n), np.uint8)
    c = n / 2

    def P(x, y):
        return int(round(c + x / s)), int(round(c + y / s))

    def square(x, y):
        cv2.rectangle(img, P(x - sq / 2, y - sq / 2), P(x + sq / 2, y + sq / 2), 1, 1)

    cv2.line(img, P(0, 0), P(-ra, 0), 1, 1)
    cv2.ellipse(img, P(0, 0), (int(round(ra / s)),) * 2, 0, 180, 270, 1, 1)
    square(0, 0)
    square(0, -ra)
    cv2.line(img, P(rb, gap), P(rb, gap + rb), 1, 1)
    cv2.ellipse(img, P(rb, gap), (int(round(rb / s)),) * 2, 0, 90, 180, 1, 1)
    square(rb, gap)
    square(0, gap)
    M = cv2.getRotationMatrix2D((c, c), rot, 1.0)
    img = (cv2.warpAffine(img * 255, M, (n, n), flags=cv2.INTER_LINEAR) >= 96).astype(np.uint8)
    hinges = [M[:, :2] @ np.array(h) + M[:, 2] for h in ((c, c), (c + rb / s, c + gap / s))]
    return img, hinges


def test_two_doors_whose_strokes_touch_are_both_found():
    """Both swings of two doors whose strokes touch (one piece of ink) are found: 30
    drawings (0.0159 and 0.025 m/px; leaves 0.6-0.9 m; turned 0, 90, 180, 270 and 7
    degrees), both hinges within 0.15 m in at least 26 (30 measured on 2026-12-24; before,
    one swing per piece: in none)."""
    both = 0
    for s in (0.0159, 0.025):
        for ra, rb in ((0.7, 0.75), (0.65, 0.9), (0.8, 0.6)):
            for rot in (0, 90, 180, 270, 7):
                img, hs = _two_doors(s, ra, rb, rot)
                _, arcs = find_arcs(img, s)
                both += all(any(math.dist(a.hinge, h) * s <= 0.15 for a in arcs) for h in hs)
    assert both >= 26, both



def test_a_drawn_swing_is_drawn_along_its_circle():
    """The check that an arc found on a coarse grid is drawn along its circle on the
    drawing's own pixels passes real swings: 1-px quarters of 0.5-1.2 m, at 0.0159-0.025
    m/px (the grids 3 and 2 times finer than the search's), starting at 0, 33, 90 and 200
    degrees, with their own hinge and radius and the coarse fit's tolerance (1.5 coarse
    px)."""
    from perception.door_arcs import Arc, _drawn_on

    for s in (0.0159, 0.02, 0.025):
        f = int(math.floor(0.05 / s + 1e-6))
        for r_m in (0.5, 0.8, 1.2):
            for start in (0, 33, 90, 200):
                n = int(3 / s)
                img = np.zeros((n, n), np.uint8)
                h = (n // 2, n // 2)
                cv2.ellipse(img, h, (int(round(r_m / s)),) * 2, 0, start, start + 90, 1, 1)
                a = Arc((float(h[0]), float(h[1])), round(r_m / s),
                        (math.radians(start), math.radians(start + 90)), True)
                assert _drawn_on(img, a, 1.5 * f), (s, r_m, start)
