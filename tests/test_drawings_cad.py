"""Colour CAD drawings (issue 9): each layer in its own colour on a transparent sheet, as
MLSTRUCT's floor302 -- walls drawn as the outline of their thickness, door leaves and swings,
furniture standing against the walls, printed names, a dashed axis line across the rooms.

The drawing is made here from the exact geometry of a generated plan (perception.synth's
truth: rooms, corridors and door openings), so its ground truth is the synth's: every room a
room of its own, joined to the corridor through its door, and no furniture, text or axis line
read as a wall."""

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

from helpers_cad_sheet import door_swings, floor_and_walls, label_at, sheet_poly, sheet_px

# BGR colours of the layers (as a CAD export draws them)
WALL, DOOR, FURNITURE, TEXT, AXIS = (0, 255, 0), (127, 127, 127), (255, 0, 255), (255, 255, 0), (0, 255, 255)


@lru_cache(maxsize=None)
def cad(layout: str = "T", furniture: bool = True, axis: bool = True):
    """``(image BGRA, m_per_px, truth, furniture mask, axis mask)`` of a colour CAD drawing
    of the synth plan ``layout``; the masks are where the furniture and the axis line are
    drawn (bool, the sheet's grid)."""
    p = generate(layout=layout, style="lines", seed=0)
    t = p.truth
    # the walls drawn as the outline of their thickness (a 1 px line each side)
    s, free, edge = floor_and_walls(t)
    h, w = free.shape
    img = np.zeros((h, w, 4), np.uint8)

    def ink(mask, colour):
        img[mask > 0, :3] = colour
        img[mask > 0, 3] = 255

    ink(edge.view(np.uint8), WALL)
    furn = np.zeros((h, w), np.uint8)
    labels = np.zeros((h, w), np.uint8)
    ink(door_swings(t, (h, w)), DOOR)
    if furniture:
        for r in t["rooms"]:
            poly = sheet_poly(r["polygon_px"])
            x0, y0 = poly.min(axis=0)
            x1, y1 = poly.max(axis=0)
            bw, bl = 1.4 / s, 2.0 / s
            door = np.array(sheet_px(next(d for d in t["doors"] if d["room"] == r["id"])["centre_px"]))
            # a bed with its head against the wall away from the door, a wardrobe against a
            # side wall: outlines touching the wall's line (the pixel beside it)
            cx = 0.5 * (x0 + x1)
            if abs(door[1] - y0) > abs(door[1] - y1):   # door at the bottom: bed at the top
                by0, by1 = y0 + 1, y0 + 1 + bl
                wy0, wy1 = y1 - 0.6 / s - 1.2 / s, y1 - 1.2 / s
            else:
                by0, by1 = y1 - 1 - bl, y1 - 1
                wy0, wy1 = y0 + 1.2 / s, y0 + 1.2 / s + 0.6 / s
            cv2.rectangle(furn, (int(cx - bw / 2), int(by0)), (int(cx + bw / 2), int(by1)), 1, 1)
            cv2.rectangle(furn, (int(np.ceil(x0 + 1)), int(wy0)), (int(x0 + 1 + 1.6 / s), int(wy1)), 1, 1)
            furn &= 1 - edge.view(np.uint8)
            lx, ly = sheet_px(r["label_px"])
            cv2.putText(labels, r["name"], (int(lx - 0.4 / s), int(ly + 0.8 / s)), cv2.FONT_HERSHEY_SIMPLEX,
                        0.5, 1, 1)
        ink(furn, FURNITURE)
        ink(labels, TEXT)
    ax = np.zeros((h, w), np.uint8)
    if axis:
        # a centre line (dash 1.2 m, gap 0.3 m, dot, gap 0.3 m) across the whole sheet
        # through the rooms' label points' row
        row = int(round(sheet_px(t["rooms"][0]["label_px"])[1] - 0.6 / s))
        x = 0.0
        dash, gap = 1.2 / s, 0.3 / s
        while x < w:
            cv2.line(ax, (int(x), row), (int(min(x + dash, w - 1)), row), 1, 1)
            dot = x + dash + gap
            cv2.line(ax, (int(dot), row), (int(dot + 1), row), 1, 1)
            x = dot + 1 + gap
        ink(ax & (1 - edge.view(np.uint8)), AXIS)
    return img, s, t, furn > 0, ax > 0


def test_colour_layers_are_found_and_a_grey_drawing_has_none():
    img, s, _, _, _ = cad()
    ink = img[:, :, 3] >= 128
    lab = colour_layers(img, ink)
    assert lab is not None and int(lab.max()) == 5
    grey = img.copy()
    grey[ink, :3] = 0
    assert colour_layers(grey, ink) is None


@pytest.mark.parametrize("layout", ["T", "loop"])
def test_furniture_text_and_axis_lines_are_no_walls(layout):
    """The furniture drawn against the walls, the printed names and the dashed axis line
    across the rooms are floor; the walls' lines stay walls."""
    img, s, t, furn, ax = cad(layout)
    kind = detect_kind(img, s)
    assert kind.kind == "wall raster"
    _, passable, _, _ = drawing_free(img, s, kind, factor=1)
    lab = space_labels(t, corridors=True)
    inside = np.zeros(passable.shape, bool)
    # (the synth's labels on the sheet's grid, a pixel in from the walls)
    small = cv2.resize((lab > 0).view(np.uint8) if lab.dtype == bool else (lab > 0).astype(np.uint8),
                       (passable.shape[1], passable.shape[0]), interpolation=cv2.INTER_NEAREST)
    inside = cv2.erode(small, np.ones((5, 5), np.uint8)) > 0
    assert np.mean(passable[furn & inside]) >= 0.99
    assert np.mean(passable[ax & inside]) >= 0.99
    wall_ink = (img[:, :, 3] >= 128) & np.all(img[:, :, :3] == WALL, axis=2)
    assert np.mean(~passable[wall_ink]) >= 0.99


@pytest.mark.parametrize("layout", ["T", "loop"])
def test_every_room_is_a_room_joined_to_the_corridor_by_its_door(layout):
    """Each room of the truth is a room of its own, and each door of the truth (its swing
    drawn in the door layer) is a door of the map within 0.3 m joining that room to the
    walkable network."""
    img, s, t, _, _ = cad(layout)
    m = perceive_array(img, s, {"scale": {"m_per_px": s}})
    lab = space_labels(t, corridors=False)

    held = [label_at(lab, r.label_px) for r in m.rooms()]
    got = set(held) - {0}
    assert len(got) == len(t["rooms"]), (len(got), len(t["rooms"]))
    # no room cut in two (by its furniture, its name or the axis line)
    assert all(held.count(k) == 1 for k in got), sorted(held)
    for d in t["doors"]:
        c = sheet_px(d["centre_px"])
        near = min(m.doors.values(), key=lambda x: math.dist(x.centre_px, c))
        assert math.dist(near.centre_px, c) * s <= 0.3, d["id"]
        kinds = {m.spaces[k].kind for k in near.spaces}
        assert "room" in kinds, (d["id"], kinds)
    # and every room's node is reachable from every other through the map's edges (one
    # walkable network, entered through the doors)
    adj: dict[str, set[str]] = {}
    for e in m.edges.values():
        adj.setdefault(e.u, set()).add(e.v)
        adj.setdefault(e.v, set()).add(e.u)
    start = m.rooms()[0].node
    seen, todo = {start}, [start]
    while todo:
        for v in adj.get(todo.pop(), ()):
            if v not in seen:
                seen.add(v)
                todo.append(v)
    assert all(r.node in seen for r in m.rooms()), [r.id for r in m.rooms() if r.node not in seen]


def test_a_space_a_door_swings_into_is_a_room_unless_long():
    """A door swings into the room it serves: a flat's living room (square, three doors,
    called a corridor by the doors clause) that the entrance door swings into is a room; a
    strip five times as long as wide stays a corridor whatever door swings into it."""
    from perception.pipeline import _rooms_swung_into
    from perception.rooms import Segmentation

    s = 0.05
    free = np.zeros((200, 400), bool)
    free[10:90, 10:90] = True        # 4 m x 4 m: the living room, space 1
    free[110:150, 10:390] = True     # 2 m x 19 m: a corridor, space 2
    labels = np.zeros(free.shape, np.int32)
    labels[10:90, 10:90] = 1
    labels[110:150, 10:390] = 2
    seg = Segmentation(labels, {1: "corridor", 2: "corridor"}, [])
    out = _rooms_swung_into(seg, free, s, [(0, 1), (1, 2)], 5.0)
    assert out.kinds == {1: "room", 2: "corridor"}
    # nothing swung into the square: it stays as segmented
    assert _rooms_swung_into(seg, free, s, [(1, 2)], 5.0).kinds == {1: "corridor", 2: "corridor"}


def test_text_read_off_a_colour_drawing_is_erased_in_its_colours(monkeypatch):
    """The OCR step erases the glyphs it read and keeps the drawing's colours and its
    transparent background (the layers are read after it); a wall the label is printed
    across stays."""
    import perception.text as text
    from perception.pipeline import _read_and_erase_text

    img = np.zeros((120, 300, 4), np.uint8)
    img[60, 10:290, :3], img[60, 10:290, 3] = WALL, 255          # a wall across the label
    glyphs = np.zeros((120, 300), np.uint8)
    cv2.putText(glyphs, "DEPTO", (60, 50), cv2.FONT_HERSHEY_SIMPLEX, 1.0, 1, 2)
    img[glyphs > 0, :3], img[glyphs > 0, 3] = TEXT, 255
    box = text.TextBox("DEPTO", 0.95, (55.0, 20.0, 170.0, 56.0))
    monkeypatch.setattr(text, "engine", lambda: "tesseract")
    monkeypatch.setattr(text, "read_text", lambda gray: [box])
    out, boxes, _, _ = _read_and_erase_text(img, text.NameRules(), None)
    assert boxes == [box]
    assert out.shape == img.shape and out.dtype == np.uint8
    assert not out[glyphs > 0, 3].any()                                  # glyphs gone: transparent
    assert (out[60, 10:290] == img[60, 10:290]).all()                     # the wall, in its colour


def test_a_wall_hollow_open_at_its_jamb_is_wall_and_a_doorway_stays_open():
    """A wall drawn as two lines 0.15 m apart whose jamb cap is in another layer (a door
    frame) leaves its hollow open to the room: that channel is wall, not floor joining the
    rooms either side; a 0.6 m doorway between two walls stays open."""
    from perception.drawing import _thin_paper_walls

    s = 0.02
    walls = np.zeros((100, 300), bool)
    walls[40, 10:120] = walls[47, 10:120] = True    # two faces, 0.14 m apart, open at col 120
    walls[40, 150:290] = walls[47, 150:290] = True  # the wall on, past a 0.6 m doorway
    walls[40:48, 10] = walls[40:48, 289] = True     # capped at its far ends
    out = _thin_paper_walls(walls, s)
    # the hollows, but for their mouths (within 0.25 m of the open end)
    assert out[41:47, 11:108].all() and out[41:47, 163:289].all()
    assert not out[30:58, 121:149].any()                                # the doorway, 0.6 m
    assert not out[:38].any() and not out[50:].any()                    # the rooms
