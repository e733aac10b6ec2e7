"""Thin walls (0.1 m, 1-3 px) on filled plans drawn a few degrees off the paper's axes.

A 0.1 m wall at 0.033-0.04 m/px is 2.5-3 px in metres; the generator's filled style draws it
1-3 px wide (the floor fills take a pixel of it here and there), rotated it is a staircase,
and through JPEG its lightest pixels fade: the stroke test (walls at least ``wall_min_m``
thick) keeps it in pieces and a line drawing's stroke-length test drops the short pieces as
glyphs, so rooms leaked into each other and the corridor through the breaks (before:
0 rooms of 12 on the T at 3.5 and 7 degrees, 0 of 16 on the office at 3.5). The wall lines
are made whole along the wall direction (:func:`perception.freespace.wall_dashes`, gaps under
0.6 m, less than the narrowest door) and, on a filled plan's reading, joined to the walls the
stroke test kept (:func:`perception.freespace.thin_wall_lines`). Rooms and doors are checked
against the generator's truth: every room a room of its own, every door between its room and
the corridor, and as many rooms and doors as the truth has.
"""

from __future__ import annotations

import math
from functools import lru_cache

import cv2
import numpy as np
import pytest

from perception.freespace import wall_dashes
from perception.pipeline import perceive_array
from perception.synth import generate, space_labels

JPEG = 70
# (layout, m_per_px, rotation in degrees): 0.1 m walls 3 px (0.033 m/px) and 2.5 px (0.04)
CASES = [("T", 0.033, 2.0), ("T", 0.033, 3.5), ("T", 0.033, 7.0),
         ("office", 0.033, 3.5), ("office", 0.033, 7.0), ("loop", 0.033, 2.0),
         ("office", 0.04, 2.0)]
# Not here, as measured on 2026-12-24: at 0.04 m/px the T at 3.5 and 7 degrees has every
# room and door right and one doorway more (13 for 12), the office at 3.5 and 7 degrees one
# door missed (15 of 16); the sweep of docs/plan-formats.md ("Thin walls drawn dashed")
# gives the figures over three scales, three layouts and two seeds.


@lru_cache(maxsize=None)
def case(layout: str, m_per_px: float, rotation: float):
    p = generate(layout=layout, style="filled", seed=0, m_per_px=m_per_px, wall_m=0.1,
                 rotation_deg=rotation, jpeg=JPEG)
    s = p.truth["m_per_px"]
    m = perceive_array(p.image, s, {"scale": {"m_per_px": s}})
    return p, m


def _truth_of_spaces(p, m) -> dict[str, str]:
    """Each perceived space -> the truth room id it mostly covers, or "corridor"."""
    lab = space_labels(p.truth)
    n_rooms = len(p.truth["rooms"])
    out = {}
    for sp in m.spaces.values():
        sel = (m.labels == sp.label) & (lab > 0)
        if sel.any():
            k = int(np.bincount(lab[sel]).argmax())
            out[sp.id] = p.truth["rooms"][k - 1]["id"] if k <= n_rooms else "corridor"
    return out


@pytest.mark.parametrize("layout,m_per_px,rotation", CASES)
def test_every_room_is_a_room_of_its_own(layout, m_per_px, rotation):
    """No room leaks into another or into the corridor through a break of its thin wall:
    each truth room's label point lies in a perceived room holding no other truth room's
    point, and there are as many perceived rooms as truth rooms."""
    p, m = case(layout, m_per_px, rotation)
    held = {}
    for r in p.truth["rooms"]:
        c, rr = (int(round(v)) for v in r["label_px"])
        held[r["id"]] = int(m.labels[rr, c])
    kind = {sp.label: sp.kind for sp in m.spaces.values()}
    shared = {k: v for k, v in held.items() if list(held.values()).count(v) > 1}
    assert not shared, f"rooms sharing a space: {shared}"
    not_rooms = {k: kind.get(v) for k, v in held.items() if kind.get(v) != "room"}
    assert not not_rooms, f"truth rooms not perceived as rooms: {not_rooms}"
    assert len(m.rooms()) == len(p.truth["rooms"]), (len(m.rooms()), len(p.truth["rooms"]))


@pytest.mark.parametrize("layout,m_per_px,rotation", CASES)
def test_every_door_joins_its_room_to_the_corridor(layout, m_per_px, rotation):
    """Each truth door has a perceived door within 0.5 m whose two spaces are that door's
    room and the corridor (the pair), and there are as many doors as the truth's."""
    p, m = case(layout, m_per_px, rotation)
    s = p.truth["m_per_px"]
    of = _truth_of_spaces(p, m)
    wrong = []
    for td in p.truth["doors"]:
        near = [d for d in m.doors.values() if math.dist(d.centre_px, td["centre_px"]) * s <= 0.5]
        if not any({of.get(x) for x in d.spaces} == {td["room"], "corridor"} for d in near):
            wrong.append((td["id"], td["room"], [(d.id, [of.get(x) for x in d.spaces]) for d in near]))
    assert not wrong, wrong
    assert len(m.doors) == len(p.truth["doors"]), (len(m.doors), len(p.truth["doors"]))


def _dashed_line(shape, angle_deg: float, y0: float, x_range, gaps_px, width: int = 1):
    """A line at ``angle_deg`` (counter-clockwise on screen) through row ``y0`` at column
    ``x_range[0]``, drawn from ``x_range[0]`` to ``x_range[1]`` (columns along it) with the
    stretches ``gaps_px`` ((start, end) along it, px) left out."""
    img = np.zeros(shape, np.uint8)
    t = math.radians(angle_deg)
    d = np.array([math.cos(t), -math.sin(t)])
    p0 = np.array([x_range[0], y0], float)
    s = 0.0
    cuts = sorted(gaps_px)
    pieces, a = [], 0.0
    for g0, g1 in cuts:
        pieces.append((a, g0))
        a = g1
    pieces.append((a, x_range[1] - x_range[0]))
    for a, b in pieces:
        if b > a:
            q0, q1 = p0 + a * d, p0 + b * d
            cv2.line(img, (int(round(q0[0] * 16)), int(round(q0[1] * 16))),
                     (int(round(q1[0] * 16)), int(round(q1[1] * 16))), 1, width, cv2.LINE_8, 4)
    del s
    return img.astype(bool), p0, d


@pytest.mark.parametrize("angle", [2.0, 3.5, 7.0])
def test_wall_dashes_close_breaks_not_doorways(angle):
    """On a 0.05 m/px grid, a 1-px wall line at ``angle`` broken by 0.1-0.4 m here and there
    is made whole, while a 0.8 m doorway in it (the narrowest door is 0.7 m) stays open, also
    with a 3-px speck of ink (0.15 m, JPEG ringing) in it; a free-standing 0.5 m line with a
    break (shorter than the metre of a wall line) is left as it is."""
    m = 0.05
    breaks = [(20, 22), (40, 44), (60, 68), (140, 142), (160, 166)]
    door = (95, 111)                      # 16 px = 0.8 m
    ink, p0, d = _dashed_line((120, 260), angle, 60.0, (10, 250), breaks + [door])
    sp = p0 + 102 * d                     # the speck, on the line in the doorway
    ink[int(round(sp[1])), int(round(sp[0])):int(round(sp[0])) + 3] = True
    ink[20, 30:34] = ink[20, 36:40] = True  # 0.5 m line with a 2-px break, far from the wall
    chains, gaps = wall_dashes(ink, m, angle)
    whole = ink | gaps

    def on_line(a: float) -> bool:
        q = p0 + a * d
        r, c = int(round(q[1])), int(round(q[0]))
        return bool(whole[r - 1:r + 2, c - 1:c + 2].any())

    for g0, g1 in breaks:
        assert all(on_line(a + 0.5) for a in range(g0, g1)), (g0, g1)
    assert not all(on_line(a + 0.5) for a in range(*door)), "the doorway was closed"
    assert not gaps[15:26, :].any() and not chains[15:26, :].any()
