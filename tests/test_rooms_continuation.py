"""Wall-line continuation (perception.rooms.continuation, docs/rooms.md step 0) against the
generator's ground truth and on small hand-drawn masks.

A gap of door width in a thin straight wall that goes on beyond it in the same line is a
doorway even when it is as wide as the corridor (the "widths" layout's 0.9 m doors off a
0.8 m passage: tests/test_rooms.py::test_door_wider_than_its_corridor_is_detected). It must
not invent doorways: a side corridor leaving another (T, cross, loop, office, floor, also
with corridors no wider than a door) is a junction, and the open sides of the bays and
rooms of the "openings" and "hall" layouts get a closing line only at their truth opening.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
import pytest

from perception.rooms import segment_spaces
from perception.rooms.continuation import across_corridor, continuation_chords
from perception.rooms.segment import _prepared
from perception.synth import generate
from test_rooms import check_doors, check_spaces, free_of

M = 0.05
VARIANTS = {"plain": {}, "rotated": {"rotation_deg": 30.0}, "noisy": {"noise": 0.5},
            "rotated-noisy": {"rotation_deg": 17.0, "noise": 0.5}}
# (layout, options): corridors of the default 2 m (a side corridor's mouth is a gap as
# wide as the widest door) and of 1 m (a side corridor no wider than a door)
LAYOUTS = [("T", {}), ("cross", {}), ("loop", {}), ("office", {}), ("floor", {"n_rooms": 6}),
           ("T", {"corridor_width_m": 1.0}), ("cross", {"corridor_width_m": 1.0}),
           ("office", {"corridor_width_m": 1.0}), ("widths", {}), ("openings", {}), ("hall", {})]


@lru_cache(maxsize=None)
def plan(layout, style, variant, opts=()):
    extra = {"door_arcs": False} if style == "blueprint" else {}
    return generate(layout, style=style, seed=0, m_per_px=M, **VARIANTS[variant], **dict(opts),
                    **extra)


def chords_of(p):
    space, _ = _prepared(free_of(p), 0.15 / p.truth["m_per_px"])
    return continuation_chords(space, p.truth["m_per_px"])


def _mid(c):
    (a, b, _) = c
    return ((a[0] + b[0]) / 2, (a[1] + b[1]) / 2)


@pytest.mark.parametrize("variant", list(VARIANTS))
@pytest.mark.parametrize("style", ["blueprint", "occupancy"])
@pytest.mark.parametrize("layout,opts", LAYOUTS, ids=[
    f"{lay}{'-' + '-'.join(f'{k}={v}' for k, v in o.items()) if o else ''}" for lay, o in LAYOUTS])
def test_walls_are_continued_only_across_doors(layout, opts, style, variant):
    p = plan(layout, style, variant, tuple(sorted(opts.items())))
    m = p.truth["m_per_px"]
    doors = p.truth["doors"]
    chords = chords_of(p)
    for c in chords:
        d = min(doors, key=lambda d: math.dist(_mid(c), d["centre_px"]))
        # every closed gap is a door of the truth, about as wide (no junction, no hall; scan
        # noise frays a drawn jamb by a few pixels)
        assert math.dist(_mid(c), d["centre_px"]) * m <= 0.3, (layout, _mid(c), c[2] * m)
        assert abs(c[2] * m - d["width_m"]) <= 0.3, (d["id"], c[2] * m, d["width_m"])
    for j in p.truth["junctions"]:
        assert all(math.dist(_mid(c), j["px"]) * m > 1.0 for c in chords), j["id"]


@pytest.mark.parametrize("variant", ["plain", "rotated", "rotated-noisy"])
@pytest.mark.parametrize("style", ["blueprint", "occupancy"])
def test_the_narrow_passages_doors_are_closed(style, variant):
    # widths: the 0.8 m passage's 0.9 m doors are no narrowing; each is a continuation gap
    p = plan("widths", style, variant)
    m = p.truth["m_per_px"]
    chords = chords_of(p)
    c4 = next(c for c in p.truth["corridors"] if c["width_m"] == 0.8)["id"]
    for d in p.truth["doors"]:
        if d["corridor"] == c4:
            assert any(math.dist(_mid(c), d["centre_px"]) * m <= 0.3 for c in chords), d["id"]


def _wall(free, r0, r1, c0, c1):
    free[r0:r1, c0:c1] = False


def _corridor_with_rooms(door_m: float, corridor_m: float = 0.8):
    """A corridor ``corridor_m`` wide running east-west, walls 0.2 m, two 4 x 4 m rooms
    north of it, each with a door ``door_m`` wide in the corridor's north wall."""
    free = np.zeros((200, 260), bool)
    top, bot = 40, 40 + 4 + 80                       # rooms' rows (4 m), then the wall
    free[top:bot, 20:240] = True                     # rooms
    _wall(free, top, bot, 128, 132)                  # partition between the rooms
    cw = int(round(corridor_m / M))
    free[bot + 4:bot + 4 + cw, 20:240] = True        # corridor below the 0.2 m wall
    dw = int(round(door_m / M))
    doors = [(60, 60 + dw), (170, 170 + dw)]
    for c0, c1 in doors:
        free[bot:bot + 4, c0:c1] = True
    return free, doors, bot


def test_a_door_as_wide_as_its_corridor_is_closed_along_the_wall():
    free, doors, wall_row = _corridor_with_rooms(0.9)
    got = continuation_chords(free, M, angle_deg=0.0)
    assert len(got) == 2
    for (c0, c1), (a, b, w) in zip(sorted(doors), sorted(got, key=lambda c: c[0][0])):
        assert abs(w - (c1 - c0)) <= 1                     # the gap's clear width
        assert wall_row <= a[1] <= wall_row + 3 and a[1] == b[1]   # along the wall's line
        assert a[0] == c0 - 1 and b[0] == c1               # first wall pixels either side
    seg = segment_spaces(free, M)
    assert seg.n_spaces == 3 and len(seg.doorways) == 2    # two rooms, one corridor


def test_a_side_corridor_at_a_junction_is_not_closed():
    # a T: a 0.8 m corridor leaves a 0.8 m corridor; both jambs are corners
    free = np.zeros((200, 200), bool)
    free[100:116, 10:190] = True                      # main corridor, 0.8 m
    free[20:100, 92:108] = True                       # side corridor north, 0.8 m
    assert continuation_chords(free, M, angle_deg=0.0) == []
    assert segment_spaces(free, M).n_spaces == 1


def test_a_jog_in_the_wall_is_no_line():
    # the corridor's north wall steps by 0.3 m at the gap: the pieces are not one line
    free, doors, wall_row = _corridor_with_rooms(0.9)
    c0, c1 = doors[0]
    free[wall_row:wall_row + 4, 20:c1] = True         # west piece taken away ...
    _wall(free, wall_row - 6, wall_row - 2, 20, c0)   # ... and drawn 0.3 m further north
    got = continuation_chords(free, M, angle_deg=0.0)
    assert all(a[0] > c1 for a, _, _ in got)          # only the other door


def test_a_chord_across_a_corridor_is_told_from_a_door():
    free, doors, wall_row = _corridor_with_rooms(0.9)
    r = wall_row + 4
    across = ((100.0, float(wall_row + 3)), (100.0, float(r + 16)), 15.0)   # mid-corridor
    c0, c1 = doors[0]
    door = ((float(c0 - 1), float(wall_row + 2)), (float(c1), float(wall_row + 2)), float(c1 - c0))
    assert across_corridor([across, door], free, M, angle_deg=0.0).tolist() == [True, False]
