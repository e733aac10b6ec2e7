"""Party walls whose last metre is drawn in another layer (issue 9, mlstruct floor302).

A CAD drawing often stops a wall's face lines in the wall layer short of the wall it meets
and draws the rest in the layer of what stands there: between two flats' bathrooms the party
wall's last 0.8-1 m next to the corridor wall is the tub's and the tiles' outline (the
fixtures' layer), and so is the bathroom's side of the corridor wall there. Read layer by
layer, the wall layer alone leaves a channel one metre wide from one room to the next beside
the party wall's end, and it was read as a doorway between two flats (8 of floor302's 150
doorway edges crossed a wall line of its JSON).

The drawing is made here from a generated plan (perception.synth, layout ``straight``: four
rooms each side of a corridor, their party walls meeting the corridor wall), each wall drawn
as the outline of its thickness in the wall layer's green; within 0.9 m of each party wall's
end the rooms' side of the outlines is redrawn in the fixtures' magenta (a WC and a basin in
every room in that colour too), optionally 1-2 px short of the green lines (a hair-line gap
between the layers). Truth is the synth's: no door between two rooms, every door of the
truth a door of the map."""

from __future__ import annotations

import math
from functools import lru_cache

import cv2
import numpy as np
import pytest

from perception.drawing import colour_layers, detect_kind
from perception.freespace import drawing_free
from perception.pipeline import perceive_array
from perception.synth import generate, space_labels

from helpers_cad_sheet import K, door_swings, fill, floor_and_walls, label_at, sheet_poly, sheet_px

# BGR colours of the layers
WALL, DOOR, FIXTURE, DUCT = (0, 255, 0), (127, 127, 127), (255, 0, 255), (0, 160, 255)
#: how far from a party wall's end (where it meets the corridor wall) the rooms' side of
#: the walls is drawn in the fixtures' layer (floor302: 0.8-1.0 m)
SWAP_M = 0.9
#: a duct beside a party wall's end, in each room: its outline's side across the room
#: (DUCT_W from the party wall) and its side along (DUCT_D from the corridor wall), in the
#: ducts' layer, cutting the wall layer's faces where it meets them (floor302: a duct box
#: 0.5 m from the corridor wall leaves a 0.5 m piece of the party wall's face)
DUCT_W, DUCT_D = 0.45, 0.5


def _party_wall_ends(t) -> list[tuple[float, float]]:
    """Where each party wall (between two rooms side by side) meets the corridor wall: the
    middle of the two rooms' facing edges, at their corridor side (sheet px)."""
    ends = []
    rooms = [sheet_poly(r["polygon_px"]) for r in t["rooms"]]
    cor = np.vstack([sheet_poly(c["space_polygon_px"]) for c in t["corridors"]])
    cy = cor[:, 1].mean()
    for i, a in enumerate(rooms):
        for b in rooms[i + 1:]:
            ay, by = a[:, 1].mean(), b[:, 1].mean()
            if (ay < cy) != (by < cy):
                continue                                   # not on the same side
            gap = b[:, 0].min() - a[:, 0].max() if a[:, 0].mean() < b[:, 0].mean() else a[:, 0].min() - b[:, 0].max()
            if not 0 < gap * t["m_per_px"] / K <= 1.5 * t["wall_m"]:
                continue                                   # not neighbours across one wall
            x = 0.5 * (max(a[:, 0].min(), b[:, 0].min()) + min(a[:, 0].max(), b[:, 0].max()))
            y = max(a[:, 1].max(), b[:, 1].max()) if ay < cy else min(a[:, 1].min(), b[:, 1].min())
            ends.append((x, y))
    return ends


@lru_cache(maxsize=None)
def sheet(short_px: int = 0, duct: bool = False):
    """``(image BGRA, m_per_px, truth, party wall ends)``; ``short_px``: the fixtures'
    lines stop that many pixels short of the wall layer's; ``duct``: the walls all in the
    wall layer but for a duct's outline at each party wall's end in each room (the ducts'
    layer), whose lines cross the wall layer's faces, cut a pixel either side."""
    p = generate(layout="straight", style="lines", seed=0)
    t = p.truth
    s, free, edge = floor_and_walls(t)
    h, w = free.shape
    rooms = np.zeros((h, w), np.uint8)
    for r in t["rooms"]:
        fill(rooms, sheet_poly(r["polygon_px"]))
    ends = _party_wall_ends(t)
    # the rooms' side of the outlines within SWAP_M of a party wall's end: the fixtures'
    yy, xx = np.mgrid[0:h, 0:w]
    near = np.zeros((h, w), bool)
    for x, y in ends:
        near |= np.hypot(xx - x, yy - y) <= SWAP_M / s
    room_side = edge & (cv2.dilate(rooms, np.ones((3, 3), np.uint8)) > 0)
    swap = room_side & near
    ducts = np.zeros((h, w), np.uint8)
    if duct:
        swap[:] = False
        cy = np.vstack([sheet_poly(c["space_polygon_px"]) for c in t["corridors"]])[:, 1].mean()
        half = t["wall_m"] / 2 / s
        for x, y in ends:
            into = -1 if y < cy else 1                      # from the corridor into the rooms
            for side in (-1, 1):
                xf = x + side * half                        # the party wall's face
                xo = xf + side * DUCT_W / s
                yt = y + into * DUCT_D / s
                cv2.line(ducts, (int(round(xf - side * 2)), int(round(yt))), (int(round(xo)), int(round(yt))), 1, 1)
                cv2.line(ducts, (int(round(xo)), int(round(yt))), (int(round(xo)), int(round(y - into * 2))), 1, 1)
        edge &= cv2.dilate(ducts, np.ones((3, 3), np.uint8)) == 0
    img = np.zeros((h, w, 4), np.uint8)

    def ink(mask, colour):
        img[mask > 0, :3] = colour
        img[mask > 0, 3] = 255

    ink(edge & ~swap, WALL)
    fix = swap.copy()
    if short_px:
        # a hair-line gap: the fixtures' lines stop short of the wall layer's
        green = (edge & ~swap).view(np.uint8)
        fix &= cv2.dilate(green, np.ones((2 * short_px + 1,) * 2, np.uint8)) == 0
    for r in t["rooms"]:
        # a WC (an oval) and a basin (a box) standing free in the room, in the fixtures'
        lx, ly = sheet_px(r["label_px"])
        wc = np.zeros((h, w), np.uint8)
        cv2.ellipse(wc, (int(lx - 0.8 / s), int(ly + 0.9 / s)), (int(0.2 / s), int(0.3 / s)), 0, 0, 360, 1, 1)
        cv2.rectangle(wc, (int(lx + 0.5 / s), int(ly + 0.6 / s)), (int(lx + 1.1 / s), int(ly + 1.1 / s)), 1, 1)
        fix |= wc > 0
    ink(fix.view(np.uint8), FIXTURE)
    ink(ducts, DUCT)
    # each door: its leaf standing into the room and its quarter swing, in the doors' layer
    ink(door_swings(t, (h, w)), DOOR)
    return img, s, t, ends


def _rooms_apart_at_ends(img, s, t, ends, within_m: float = 1.0):
    """Within ``within_m`` of each party wall's end, no passable pixel of the sheet's
    reading joins two rooms of the truth (4-connected)."""
    kind = detect_kind(img, s)
    _, passable, _, _ = drawing_free(img, s, kind, factor=1)
    lab = space_labels(t, corridors=False)
    big = cv2.resize(lab.astype(np.int32), (passable.shape[1], passable.shape[0]),
                     interpolation=cv2.INTER_NEAREST)
    rad = int(within_m / s)
    for x, y in ends:
        c, r = int(round(x)), int(round(y))
        win = passable[r - rad:r + rad, c - rad:c + rad].view(np.uint8)
        n, cc = cv2.connectedComponents(win, connectivity=4)
        here = big[r - rad:r + rad, c - rad:c + rad]
        for k in range(1, n):
            held = set(np.unique(here[(cc == k) & (here > 0)]))
            assert len(held) <= 1, (x, y, held)


def test_the_sheet_is_what_it_says():
    """Three colour layers, six party walls each with its end redrawn in the fixtures'."""
    img, s, t, ends = sheet()
    assert detect_kind(img, s).kind == "wall raster"
    lab = colour_layers(img, img[:, :, 3] >= 128)
    assert lab is not None and int(lab.max()) == 3
    assert len(ends) == 6
    fix = np.all(img[:, :, :3] == FIXTURE, axis=2) & (img[:, :, 3] > 0)
    for x, y in ends:
        r0, c0 = int(y), int(x)
        assert fix[r0 - 40:r0 + 40, c0 - 40:c0 + 40].any()


@pytest.mark.parametrize("short_px", [0, 1, 2])
def test_a_party_wall_drawn_on_in_another_layer_is_wall(short_px):
    """The party wall's end and the rooms' side of the corridor wall beside it, drawn in the
    fixtures' layer, are wall: nothing passable between the party wall's faces there, and
    no passable pixel joins the two rooms within 1 m of its end."""
    img, s, t, ends = sheet(short_px)
    _rooms_apart_at_ends(img, s, t, ends)


@pytest.mark.parametrize("short_px", [0, 2])
def test_no_doorway_between_two_rooms_and_every_door_found(short_px):
    """No door of the map joins two rooms of the truth (none near a party wall's end); each
    room of the truth is a room of its own; each door of the truth is a door of the map
    within 0.3 m, joining its room."""
    img, s, t, ends = sheet(short_px)
    m = perceive_array(img, s, {"scale": {"m_per_px": s}})
    lab = space_labels(t, corridors=False)

    for d in m.doors.values():
        assert min(math.dist(d.centre_px, e) for e in ends) * s > 0.6, (d.id, d.centre_px, d.spaces)
        kinds = [m.spaces[k].kind for k in d.spaces]
        assert kinds.count("room") <= 1, (d.id, d.spaces, kinds)
    held = [label_at(lab, r.label_px) for r in m.rooms()]
    got = set(held) - {0}
    assert len(got) == len(t["rooms"]), (sorted(held), len(t["rooms"]))
    assert all(held.count(k) == 1 for k in got), sorted(held)
    for d in t["doors"]:
        c = sheet_px(d["centre_px"])
        near = min(m.doors.values(), key=lambda x: math.dist(x.centre_px, c))
        assert math.dist(near.centre_px, c) * s <= 0.3, d["id"]
        assert "room" in {m.spaces[k].kind for k in near.spaces}, d["id"]


def test_a_party_wall_cut_by_a_duct_outline_is_wall():
    """A duct's outline in each room at a party wall's end cuts the wall layer's faces (the
    party wall's last 0.5 m and the corridor wall's face beside it are pieces shorter than
    a glyph): they are wall still; no passable pixel joins the two rooms within 1 m of the
    party wall's end, and no door of the map joins two rooms."""
    img, s, t, ends = sheet(0, duct=True)
    lab = colour_layers(img, img[:, :, 3] >= 128)
    assert lab is not None and int(lab.max()) == 4
    _rooms_apart_at_ends(img, s, t, ends)
    m = perceive_array(img, s, {"scale": {"m_per_px": s}})
    for d in m.doors.values():
        kinds = [m.spaces[k].kind for k in d.spaces]
        assert kinds.count("room") <= 1, (d.id, d.spaces, kinds)
