"""Furniture drawn grey on an occupancy map belongs to the room it stands in (issue 13).

A generated occupancy plan (perception.synth, "office" layout, 0.05 m/px, plain and with
scan noise) gets, in every
room, a desk (1.6 x 0.7 m) drawn in Nav2's unknown grey flush against the wall farthest
from the room's doors, where no component analysis of the not-free space tells it from the
wall (the ipa furnished maps draw furniture so). Checked through the product
(perception.pipeline.perceive_array with the map's YAML thresholds, kbs.export.label_image):
every desk's pixels carry its room's label, the walls stay no space, and a grey partition
as thin as a wall standing against a wall is no furniture.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import pytest

from kbs.export import label_image
from perception.loading import MapSpec
from perception.pipeline import perceive_array
from perception.synth import generate

M = 0.05
GREY = 150  # occupancy (255 - 150) / 255 = 0.41: between free (0.196) and occupied (0.65)


def _spec() -> MapSpec:
    return MapSpec("<test>", "", M, (0.0, 0.0, 0.0), False, 0.65, 0.196, "trinary")


def _desk(p, room) -> np.ndarray:
    """The desk's mask: against the middle of the room's edge farthest from its doors, on
    the room's free pixels only (so it touches the wall without replacing it)."""
    poly = np.asarray(room["polygon_px"], float)
    doors = [np.asarray(d["centre_px"]) for d in p.truth["doors"] if d["room"] == room["id"]]
    cx, cy = poly.mean(axis=0)
    best = None
    for a, b in zip(poly, np.roll(poly, -1, axis=0)):
        mid = (a + b) / 2
        far = min(np.hypot(*(mid - d)) for d in doors) if doors else 0.0
        if np.hypot(*(b - a)) * M >= 2.4 and (best is None or far > best[0]):
            best = (far, a, b, mid)
    assert best is not None
    _, a, b, mid = best
    u = (b - a) / np.hypot(*(b - a))
    n = np.array([cx, cy]) - mid
    n = n - u * (n @ u)
    n /= np.hypot(*n)
    rows, cols = p.image.shape
    rr, cc = np.mgrid[0:rows, 0:cols]
    d = np.stack([cc + 0.5 - mid[0], rr + 0.5 - mid[1]], axis=-1)
    along, into = d @ u, d @ n
    return (np.abs(along) <= 0.8 / M) & (into >= -1.0) & (into <= 0.7 / M) \
        & (p.image == 254)


@lru_cache(maxsize=None)
def furnished(noise: float = 0.0):
    p = generate("office", style="occupancy", seed=0, m_per_px=M, noise=noise)
    img = p.image.copy()
    desks = {}
    for room in p.truth["rooms"]:
        desk = _desk(p, room)
        img[desk] = GREY
        desks[room["id"]] = desk
    return p, img, desks


def _labels(img) -> np.ndarray:
    return label_image(perceive_array(img, M, map_spec=_spec()))


@pytest.mark.parametrize("noise", [0.0, 0.5])
def test_desks_against_walls_belong_to_their_room(noise):
    p, img, desks = furnished(noise)
    lab = _labels(img)
    for room in p.truth["rooms"]:
        c, r = (int(round(v)) for v in room["label_px"])
        k = lab[r, c]
        assert k != 0
        desk = desks[room["id"]]
        assert desk.sum() * M * M > 0.8  # a desk is drawn (over 0.8 of its 1.12 m2)
        share = np.mean(lab[desk] == k)
        assert share > 0.97, (room["id"], share)


@pytest.mark.parametrize("noise", [0.0, 0.5])
def test_walls_stay_no_space_beside_the_furniture(noise):
    p, img, desks = furnished(noise)
    lab = _labels(img)
    plain = _labels(p.image)
    wall = p.image == 0
    near = np.zeros_like(wall)
    for desk in desks.values():  # the desk's drawn edge: the pixel around it
        ys, xs = np.nonzero(desk)
        near[max(ys.min() - 1, 0):ys.max() + 2, max(xs.min() - 1, 0):xs.max() + 2] = True
    # no wall pixel beyond a desk's edge joins a space (scan specks standing apart from the
    # walls are clutter of their room with or without the desks)
    far = wall & ~near
    assert not (lab[far] > 0)[plain[far] == 0].any()
    # the free space is labelled as without the desks (the rooms are the same spaces)
    free = p.image == 254
    same = free & ~near
    pairs = set(zip(plain[same].tolist(), lab[same].tolist()))
    assert len({a for a, _ in pairs}) == len(pairs)  # one furnished label per plain label


def test_a_grey_partition_as_thin_as_a_wall_is_no_furniture():
    p = generate("office", style="occupancy", seed=0, m_per_px=M)
    img = p.image.copy()
    room = max(p.truth["rooms"], key=lambda r: r["area_m2"])
    poly = np.asarray(room["polygon_px"], float)
    c0, r0 = poly.min(axis=0)
    c1, r1 = poly.max(axis=0)
    # a 0.15 m x 1.5 m grey partition from the middle of the room's top wall into the room
    mid = int(round((c0 + c1) / 2))
    part = np.zeros(img.shape, bool)
    part[int(r0) - 2:int(r0) + int(1.5 / M), mid - 1:mid + 2] = True
    part &= img == 254
    img[part] = GREY
    lab = _labels(img)
    assert not lab[part].any()
