"""Detected doors (no door annotations) against the generator's truth: every door found
within 0.3 m of its opening, joining the right spaces, and never twice.

Door leaves drawn open are told from walls by their swing (perception.freespace.door_leaves)
and detected doorways are snapped to the wall gap they pass through and merged when closer
than a wall thickness (perception.wall_gaps); without these, blueprints drawn with door
swings gave doorways 0.33 m into the room beside the leaf and duplicates across the wall,
and rotated noisy scans doorways up to 1.2 m off.
"""

from __future__ import annotations

import math
from functools import lru_cache

import pytest

from perception.pipeline import perceive_array
from perception.synth import LAYOUTS, generate

TOL_M = 0.3
ROTATED_NOISY = {"rotation_deg": 17.0, "noise": 0.5}
# 0.9 m doors off a 0.8 m corridor are no narrowing of the free space (docs/rooms.md)
NO_NARROWING = "widths"


@lru_cache(maxsize=None)
def detected(layout: str, style: str, noisy: bool):
    o = dict(ROTATED_NOISY) if noisy else {}
    if layout == "floor":
        o["n_rooms"] = 6
    p = generate(layout, style=style, seed=0, **o)   # blueprints with door swings (default)
    ann = {k: v for k, v in p.annotations.items() if k != "doors"}
    return p, perceive_array(p.image, p.truth["m_per_px"], ann)


def _truth_spaces(p, m) -> dict[str, str]:
    """Truth room id -> my space id, by the room's label point."""
    out = {}
    for r in p.truth["rooms"]:
        c, rr = (int(round(v)) for v in r["label_px"])
        out[r["id"]] = f"S{int(m.labels[rr, c])}"
    return out


def _check_found(p, m):
    s = p.truth["m_per_px"]
    rooms = _truth_spaces(p, m)
    for td in p.truth["doors"]:
        d = min(m.doors.values(), key=lambda d: math.dist(d.centre_px, td["centre_px"]))
        err = math.dist(d.centre_px, td["centre_px"]) * s
        assert err <= TOL_M, f"{td['id']}: nearest doorway {err:.2f} m off"
        room = rooms[td["room"]]
        assert room in d.spaces, (td["id"], d.spaces, room)


def _check_no_duplicates(p, m):
    s = p.truth["m_per_px"]
    ds = list(m.doors.values())
    for i, a in enumerate(ds):
        for b in ds[i + 1:]:
            assert math.dist(a.centre_px, b.centre_px) * s > 0.5, (a.id, b.id)


@pytest.mark.parametrize("layout", [x for x in LAYOUTS if x != NO_NARROWING])
def test_detected_doors_on_rotated_noisy_scans(layout):
    p, m = detected(layout, "occupancy", True)
    _check_found(p, m)
    _check_no_duplicates(p, m)


@pytest.mark.parametrize("noisy", [False, True])
@pytest.mark.parametrize("layout", [x for x in LAYOUTS if x != NO_NARROWING])
def test_detected_doors_on_blueprints_with_door_swings(layout, noisy):
    p, m = detected(layout, "blueprint", noisy)
    _check_found(p, m)


@pytest.mark.parametrize("noisy", [False, True])
@pytest.mark.parametrize("layout", LAYOUTS)
def test_one_door_is_detected_once(layout, noisy):
    p, m = detected(layout, "blueprint", noisy)
    _check_no_duplicates(p, m)


def test_door_leaves_are_no_walls():
    # the same plan drawn with and without door swings has the same walls: the open leaf
    # (as thick as the thinnest wall at 0.05 m/px) and the arc are gone, no stub left at
    # the hinge, and no wall pixel lost
    from perception.freespace import blueprint_walls

    for o in ({}, ROTATED_NOISY, {"m_per_px": 0.025}):
        a = generate("T", style="blueprint", seed=0, **o)
        b = generate("T", style="blueprint", seed=0, door_arcs=False, **o)
        s = a.truth["m_per_px"]
        wa, wb = blueprint_walls(a.image, s), blueprint_walls(b.image, s)
        n = len(a.truth["doors"])
        # a leaf is ~0.9 m x 2-3 px: 40-50 px at 0.05 m/px; allow a pixel or three per door
        assert (wa & ~wb).sum() <= 3 * n, (o, int((wa & ~wb).sum()))
        assert (wb & ~wa).sum() <= 2 * n, (o, int((wb & ~wa).sum()))


def test_snapping_moves_doorways_into_the_opening_and_merges_duplicates():
    # without the snap, rotated noisy scans have doorways 0.4 m off and doors found twice
    from perception.loading import parse_annotations
    from perception.pipeline import free_space, main_region, spaces

    worst, extra = {}, {}
    for snap in (False, True):
        errs, more = [], 0
        for layout in ("straight", "loop", "office"):
            p, _ = detected(layout, "occupancy", True)
            s = p.truth["m_per_px"]
            ann = parse_annotations({k: v for k, v in p.annotations.items() if k != "doors"}, None)
            free, passable, _ = free_space(p.image, s)
            reg = main_region(free, s, 0.25, [], passable)
            # (wall-line continuation, docs/rooms.md step 0, closes most of these doors along
            # their wall line, where no snap is needed: the snap is tested on the saddles')
            seg = spaces(reg.free_main, s, ann, snap=snap, continue_walls=False)
            errs += [min(math.dist(g.centre_px, td["centre_px"]) for g in seg.doorways) * s
                     for td in p.truth["doors"]]
            more += len(seg.doorways) - len(p.truth["doors"])
        worst[snap], extra[snap] = max(errs), more
    assert worst[False] > TOL_M and extra[False] > 0, (worst, extra)
    assert worst[True] <= TOL_M and extra[True] == 0, (worst, extra)


@pytest.mark.parametrize("style", ["blueprint", "occupancy"])
@pytest.mark.parametrize("layout,seed,rotation", [("oblique", 2, 39.0), ("office", 1, 28.0),
                                                  ("loop", 3, 50.0), ("cross", 4, 61.0)])
def test_detected_doors_on_other_seeds_and_angles(layout, seed, rotation, style):
    # other door positions and hinges, other angles (oblique at 39 deg has a door in the
    # wedge where two walls meet, which a snap without fixed chord ends got wrong)
    p = generate(layout, style=style, seed=seed, rotation_deg=rotation, noise=0.5)
    ann = {k: v for k, v in p.annotations.items() if k != "doors"}
    m = perceive_array(p.image, p.truth["m_per_px"], ann)
    _check_found(p, m)
    _check_no_duplicates(p, m)


def test_snapped_doorways_keep_the_detected_spaces():
    # two rooms over a corridor, a door from each to the corridor, and a 0.4 m slit in the
    # wall between the rooms (too narrow for a door): snapping the doorways must not join
    # the rooms through the slit (cutting again at the doors alone did)
    import numpy as np

    from perception.loading import parse_annotations
    from perception.pipeline import spaces
    from perception.rooms import segment_spaces

    s = 0.05
    free = np.zeros((150, 260), bool)
    free[100:140, 10:250] = True                       # corridor, 2 m x 12 m
    free[10:96, 10:128] = True                         # room A, 0.2 m wall below it
    free[10:96, 132:250] = True                        # room B, 0.2 m wall between A and B
    free[96:100, 50:68] = True                         # 0.9 m door A <-> corridor
    free[96:100, 190:208] = True                       # 0.9 m door B <-> corridor
    free[40:48, 128:132] = True                        # 0.4 m slit A <-> B
    seg = spaces(free, s, parse_annotations(None, None))
    a, b, c = (int(seg.labels[r, cc]) for r, cc in ((50, 60), (50, 200), (120, 130)))
    assert len({a, b, c}) == 3 and 0 not in (a, b, c), (a, b, c)
    assert np.array_equal(seg.labels, segment_spaces(free, s).labels)
    assert sorted(tuple(sorted(d.spaces)) for d in seg.doorways) == sorted(
        [tuple(sorted((a, c))), tuple(sorted((b, c)))])
    for d, (col, row) in zip(sorted(seg.doorways, key=lambda d: d.centre_px[0]),
                             ((58.5, 97.5), (198.5, 97.5))):
        assert math.dist(d.centre_px, (col, row)) * s <= 0.1, d.centre_px
        assert abs(d.width_px * s - 0.9) <= 0.1, d.width_px
