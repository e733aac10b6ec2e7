"""A door's swing arc is found or not by the drawing around it, never by a random stream
(perception.door_arcs.find_arcs: a deterministic search over each piece of ink's own
circles). Text printed, or erased, far from every door -- an OCR pass erasing the room
names, a legend added on the paper -- leaves every door's arc as it was, and those arcs are
the truth's doors. Generated drawings (perception.synth) with exact ground truth."""

from __future__ import annotations

import math
from functools import lru_cache

import cv2
import numpy as np
import pytest

from perception.door_arcs import find_arcs
from perception.drawing import drawing_gray
from perception.pipeline import perceive_array
from perception.synth import generate, space_labels

# style, options (as tests/test_drawings.py: a clean line drawing and the filled plan under
# JPEG noise and rotation, whose arcs the old random fit found by luck of the draw)
STYLES = {"lines": ("lines", {}), "filled-jpeg-rotated": ("filled", {"jpeg": 60, "rotation_deg": 4.0})}
PAPER, INK = 255, 30
FONT = cv2.FONT_HERSHEY_SIMPLEX


@lru_cache(maxsize=None)
def _plan(name: str, layout: str = "T"):
    style, opts = STYLES[name]
    return generate(layout=layout, style=style, seed=0, **opts)


def _edited(p) -> tuple[np.ndarray, list[tuple[int, int, int, int]]]:
    """The drawing with its paper edited far from the building: the dimension line above it
    and its printed length erased (as an OCR pass erases text), and a block of printed
    text (a legend) added on the paper beside the building. ``(image, [(x0, y0, x1, y1)
    of each edit, px])``."""
    img = p.image.copy()
    s = p.truth["m_per_px"]
    inside = space_labels(p.truth) > 0
    ys, xs = np.nonzero(inside)
    bx0, by0, bx1, by1 = int(xs.min()), int(ys.min()), int(xs.max()), int(ys.max())
    wall = int(math.ceil(0.5 / s))
    # the dimension line and its figure: the paper band above the building's outer wall
    top = (0, 0, img.shape[1] - 1, max(0, by0 - wall - 1))
    ink = drawing_gray(img)[: top[3] + 1] < 128
    assert ink.any()  # (there is a dimension line to erase)
    img[: top[3] + 1] = PAPER
    # a legend on the paper left of the building's lower part, 0.5 m from its walls
    free = ~cv2.dilate(inside.view(np.uint8), np.ones((2 * wall + 1,) * 2, np.uint8)).view(bool)
    rows = np.flatnonzero(free[:, : int(6.0 / s)].all(axis=1))
    y0, y1 = int(rows[len(rows) // 2 - int(2.0 / s) // 2]), int(rows[len(rows) // 2 + int(2.0 / s) // 2])
    legend = (4, y0, int(6.0 / s) - 4, y1)
    assert free[y0:y1 + 1, : legend[2] + 1].all()
    colour = INK if img.ndim == 2 else (INK,) * img.shape[2]
    for i, line in enumerate(("ROOM 101", "OFFICE 12 m2", "SEE NOTE 4", "REV B")):
        y = y0 + int((i + 1) * 0.45 / s)
        if y < y1:
            cv2.putText(img, line, (8, y), FONT, 0.3 / s / 22.0, colour, 1, cv2.LINE_AA)
    return img, [top, legend]


def _ink(img: np.ndarray) -> np.ndarray:
    gray = drawing_gray(img)
    t, _ = cv2.threshold(gray, 0, 255, cv2.THRESH_BINARY + cv2.THRESH_OTSU)
    return (gray <= t).view(np.uint8)


def _far(a, boxes, d_px: float) -> bool:
    x, y = a.hinge
    return all(math.hypot(max(x0 - x, 0, x - x1), max(y0 - y, 0, y - y1)) > d_px
               for x0, y0, x1, y1 in boxes)


def _key(a):
    return (a.hinge, a.radius, a.ends, a.square, a.leaf)


@pytest.mark.parametrize("name", STYLES)
def test_arcs_do_not_change_with_ink_far_from_them(name):
    """Every arc more than 3 m from the edits (a circle's reach is 1.4 m) is found, the same
    to the last bit, whether the dimension line was erased and a legend printed or not; so
    is the number of arcs there."""
    p = _plan(name)
    s = p.truth["m_per_px"]
    img, boxes = _edited(p)
    before = [a for a in find_arcs(_ink(p.image), s)[1] if _far(a, boxes, 3.0 / s)]
    after = [a for a in find_arcs(_ink(img), s)[1] if _far(a, boxes, 3.0 / s)]
    assert len(before) >= len(p.truth["doors"])  # (the doors' arcs are among them)
    assert sorted(map(_key, after)) == sorted(map(_key, before))


@pytest.mark.parametrize("name", STYLES)
def test_door_swings_are_the_truth_doors_whatever_is_printed_elsewhere(name):
    """Through the whole of perception: the edited drawing's door swings are those of the
    drawing as generated (same centres, widths), and they mark the truth's doors: on the
    line drawing every door, each swing at its door's opening (within 0.3 m) and as wide
    (within 0.1 m); under JPEG noise and rotation at least 80 % of the doors within 0.3 m
    (as tests/test_drawings.py asks: there a few swings' jambs are a pixel or two loose in
    the ringing, 0.31-0.33 m off, their widths 0.7-0.8 m for 0.9)."""
    p = _plan(name)
    s = p.truth["m_per_px"]
    img, _ = _edited(p)
    got = []
    for im in (p.image, img):
        report: dict = {}
        perceive_array(im, s, {"scale": {"m_per_px": s}}, report=report)
        got.append(sorted((round(sw["centre_px"][0], 6), round(sw["centre_px"][1], 6),
                           round(sw["width_m"], 6)) for sw in report["door_swings"]))
    assert got[1] == got[0]
    doors = [d for d in p.truth["doors"] if "opening" not in d["tags"]]
    found = sum(min(math.dist(d["centre_px"], (x, y)) for x, y, _ in got[1]) * s <= 0.3
                for d in doors)
    if name == "lines":
        assert found == len(doors) and len(got[1]) == len(doors), (found, len(got[1]), len(doors))
        for x, y, wd in got[1]:
            d = min(doors, key=lambda d: math.dist(d["centre_px"], (x, y)))
            assert math.dist(d["centre_px"], (x, y)) * s <= 0.3, (x, y, d["id"])
            assert abs(wd - d["width_m"]) <= 0.1, (wd, d["id"])
    else:
        assert found >= math.ceil(0.8 * len(doors)), (found, len(doors))
