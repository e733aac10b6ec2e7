"""Doorways and rooms (perception.rooms) against the generator's ground truth.

A plan from perception.synth is reduced to its free space (blueprints through
perception.freespace, occupancy maps by Nav2's free value) and segmented with the truth's
doors given and without any annotation (detected). Checks, all from the truth: every room's
label point in a space of its own, one space per room plus the corridors, every door found
within 0.3 m joining the right two spaces, corridors told from rooms.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
import pytest

from perception.rooms import Doorway, Segmentation, segment_spaces
from perception.synth import generate

DOOR_TOL_M = 0.3
LAYOUTS = ("straight", "L", "T", "cross", "loop", "oblique", "office")
VARIANTS = {"plain": {}, "rotated": {"rotation_deg": 30.0}, "noisy": {"noise": 0.5}}


@lru_cache(maxsize=None)
def plan(layout: str, style: str, variant: str = "plain", m_per_px: float = 0.05):
    # blueprints without door-swing arcs: stage 1 (perception.freespace) still leaves a
    # stub of the door leaf at the hinge, which moves the narrowest chord off the wall
    extra = {"door_arcs": False} if style == "blueprint" else {}
    return generate(layout, style=style, seed=0, m_per_px=m_per_px, **VARIANTS[variant], **extra)


def free_of(p) -> np.ndarray:
    if p.truth["style"] == "occupancy":
        return p.image == 254  # map_server trinary: 254 is free
    from perception.freespace import blueprint_free

    return blueprint_free(p.image, p.truth["m_per_px"])


@lru_cache(maxsize=None)
def segmented(layout: str, style: str, variant: str, given: bool, m_per_px: float = 0.05):
    p = plan(layout, style, variant, m_per_px)
    doors = ([{"centre_px": d["centre_px"], "width_m": d["width_m"]} for d in p.truth["doors"]]
             if given else None)
    return p, segment_spaces(free_of(p), p.truth["m_per_px"], doors=doors)


def label_at(seg: Segmentation, pt) -> int:
    c, r = pt
    return int(seg.labels[int(round(r)), int(round(c))])


def corridor_space(seg: Segmentation, corridor: dict) -> set[int]:
    """Labels met along a corridor's centre line (at 1/4, 1/2, 3/4 of each segment)."""
    pts = np.asarray(corridor["centerline_px"], float)
    labs = set()
    for a, b in zip(pts[:-1], pts[1:]):
        for f in (0.25, 0.5, 0.75):
            labs.add(label_at(seg, a + f * (b - a)))
    return labs


def spaces_of_truth(p, seg: Segmentation) -> dict[str, int]:
    out = {r["id"]: label_at(seg, r["label_px"]) for r in p.truth["rooms"]}
    for c in p.truth["corridors"]:
        labs = corridor_space(seg, c)
        assert len(labs) == 1, f"corridor {c['id']} ({c['name']}) crosses spaces {labs}"
        out[c["id"]] = labs.pop()
    return out


def check_spaces(p, seg: Segmentation) -> dict[str, int]:
    space = spaces_of_truth(p, seg)
    assert 0 not in space.values(), f"unlabelled: {[k for k, v in space.items() if v == 0]}"
    rooms = [space[r["id"]] for r in p.truth["rooms"]]
    corridors = {space[c["id"]] for c in p.truth["corridors"]}
    assert len(set(rooms)) == len(rooms), "two rooms share a space"
    assert not set(rooms) & corridors, "a room is merged with a corridor"
    # connected corridors may form one corridor space; nothing else may be left over
    assert seg.n_spaces == len(rooms) + len(corridors), (
        f"{seg.n_spaces} spaces for {len(rooms)} rooms and {len(corridors)} corridor spaces")
    return space


def check_doors(p, seg: Segmentation, space: dict[str, int]) -> None:
    tol_px = DOOR_TOL_M / p.truth["m_per_px"]
    for d in p.truth["doors"]:
        near = [g for g in seg.doorways
                if math.dist(g.centre_px, d["centre_px"]) <= tol_px]
        assert near, f"door {d['id']} at {d['centre_px']} not found within {DOOR_TOL_M} m"
        best = min(near, key=lambda g: math.dist(g.centre_px, d["centre_px"]))
        want = {space[s] for s in d["spaces"]}
        assert set(best.spaces) == want, f"door {d['id']} joins {best.spaces}, not {want}"


@pytest.mark.parametrize("style", ["blueprint", "occupancy"])
@pytest.mark.parametrize("layout", LAYOUTS)
def test_given_doors_cut_the_plan_into_its_rooms(layout, style):
    p, seg = segmented(layout, style, "plain", True)
    space = check_spaces(p, seg)
    check_doors(p, seg, space)
    assert len(seg.doorways) == len(p.truth["doors"])


@pytest.mark.parametrize("variant", list(VARIANTS))
@pytest.mark.parametrize("style", ["blueprint", "occupancy"])
@pytest.mark.parametrize("layout", LAYOUTS)
def test_detected_doorways_split_rooms_from_corridors(layout, style, variant):
    p, seg = segmented(layout, style, variant, False)
    space = check_spaces(p, seg)
    check_doors(p, seg, space)


@pytest.mark.parametrize("variant", ["plain", "rotated", "noisy"])
@pytest.mark.parametrize("style", ["blueprint", "occupancy"])
def test_door_wider_than_its_corridor_is_detected(style, variant):
    # a 0.9 m door off a 0.8 m corridor is no narrowing of the free space: the corridor's
    # side wall goes on beyond it in the same line (wall-line continuation, docs/rooms.md)
    p, seg = segmented("widths", style, variant, False)
    check_doors(p, seg, check_spaces(p, seg))


@pytest.mark.parametrize("given", [True, False])
@pytest.mark.parametrize("layout", ["T", "loop", "office"])
def test_corridors_are_told_from_rooms(layout, given):
    p, seg = segmented(layout, "occupancy", "plain", given)
    space = spaces_of_truth(p, seg)
    for c in p.truth["corridors"]:
        assert seg.kinds[space[c["id"]]] == "corridor", c["name"]
    for r in p.truth["rooms"]:
        assert seg.kinds[space[r["id"]]] == "room", r["name"]


def test_doorway_geometry_is_the_opening():
    p, seg = segmented("office", "occupancy", "plain", False)
    m = p.truth["m_per_px"]
    for d in p.truth["doors"]:
        g = min(seg.doorways, key=lambda g: math.dist(g.centre_px, d["centre_px"]))
        assert isinstance(g, Doorway)
        assert abs(g.width_px * m - d["width_m"]) <= 0.15, (d["id"], g.width_px * m)
        (c0, r0), (c1, r1) = g.ends_px
        assert abs(math.dist((c0, r0), (c1, r1)) - g.width_px - 1) <= 1.5
        mid = ((c0 + c1) / 2, (r0 + r1) / 2)
        assert math.dist(mid, g.centre_px) < 1.0


def test_every_free_pixel_of_a_space_is_labelled_and_walls_are_zero():
    p, seg = segmented("loop", "occupancy", "noisy", False)
    free = free_of(p)
    assert seg.labels.dtype == np.int32 and seg.labels.shape == free.shape
    assert not seg.labels[~free].any()
    assert set(np.unique(seg.labels[free])) - {0} == set(range(1, seg.n_spaces + 1))
    assert set(seg.kinds) == set(range(1, seg.n_spaces + 1))
    # noise specks of free space may stay unlabelled, nothing else
    assert (seg.labels[free] == 0).sum() * p.truth["m_per_px"] ** 2 < 1.0


def test_thresholds_are_metres_not_pixels():
    """The same building drawn at half the pixel size gives the same rooms and doors."""
    coarse = segmented("office", "occupancy", "plain", False, 0.05)[1]
    p, fine = segmented("office", "occupancy", "plain", False, 0.025)
    assert fine.n_spaces == coarse.n_spaces
    check_doors(p, fine, check_spaces(p, fine))


def test_named_seeds_name_their_spaces():
    p = plan("T", "occupancy")
    seeds = [(r["name"], tuple(r["label_px"])) for r in p.truth["rooms"]]
    seg = segment_spaces(free_of(p), p.truth["m_per_px"], room_seeds_px=seeds)
    for name, pt in seeds:
        assert seg.names[label_at(seg, pt)] == name


def test_seeds_keep_two_rooms_apart_that_a_wide_opening_joins():
    # two 4 x 4 m rooms joined by a 3 m opening: too wide for a door, so one space unless
    # each room carries a seed
    m = 0.05
    free = np.zeros((100, 200), bool)
    free[10:90, 10:90] = True
    free[10:90, 110:190] = True
    free[20:80, 90:110] = True
    assert segment_spaces(free, m).n_spaces == 1
    seg = segment_spaces(free, m, room_seeds_px=[("A", (50, 50)), ("B", (150, 50))])
    assert seg.labels[50, 50] != seg.labels[50, 150]


def test_bad_mask_is_rejected():
    with pytest.raises(ValueError):
        segment_spaces(np.ones((3, 3, 3), bool), 0.05)
    with pytest.raises(ValueError):
        segment_spaces(np.ones((30, 30), bool), 0.0)


@pytest.mark.parametrize("off_m", [0.0, 0.2])
def test_given_doors_a_little_off_the_opening_still_cut_it(off_m):
    """Annotated door centres 0.2 m into the room (a careless click) cut the same doors."""
    p = plan("office", "occupancy")
    m = p.truth["m_per_px"]
    rooms = {r["id"]: r for r in p.truth["rooms"]}
    doors = []
    for d in p.truth["doors"]:
        c, r = d["centre_px"]
        room = rooms.get(d.get("room"))
        if room is not None:  # shift towards the room's label point
            lc, lr = room["label_px"]
            n = math.hypot(lc - c, lr - r) or 1.0
            c, r = c + (lc - c) / n * off_m / m, r + (lr - r) / n * off_m / m
        doors.append({"centre_px": (c, r), "width_m": d["width_m"]})
    seg = segment_spaces(free_of(p), m, doors=doors)
    check_doors(p, seg, check_spaces(p, seg))


def test_a_crack_in_a_wall_belongs_to_the_room_it_opens_into():
    # two rooms behind a 0.5 m wall; a 0.15 m crack runs from room A 0.4 m into the wall,
    # ending 0.1 m from room B: it is part of A (it opens into A), though B lies nearer
    s = 0.05
    free = np.zeros((80, 130), bool)
    free[5:75, 5:60] = True                  # room A
    free[5:75, 70:125] = True                # room B, wall cols 60..69 (0.5 m)
    free[38:41, 60:68] = True                # the crack: 3 px wide, 8 px deep
    seg = segment_spaces(free, s)
    a, b = int(seg.labels[40, 30]), int(seg.labels[40, 100])
    assert a and b and a != b
    assert (seg.labels[38:41, 60:68] == a).all(), seg.labels[38:41, 58:72]


def test_the_pipeline_skips_the_speck_clean_up_only_where_free_space_did_it():
    # perceive_array lets segment_spaces skip its wall-speck clean-up because free_space
    # already made larger specks free; that holds only while the defaults agree
    import inspect

    from perception import pipeline

    seg = inspect.signature(segment_spaces).parameters
    fs = inspect.signature(pipeline.free_space).parameters
    assert seg["speck_m"].default == pipeline._SPECK_M
    assert seg["work_m_per_px"].default == pipeline._SEG_WORK_M
    assert fs["speck_max_m"].default == pipeline._SPECK_MAX_M > pipeline._SPECK_M
    # and the spaces are the same with and without it on a noisy scan with specks
    p = generate("office", style="occupancy", seed=0, rotation_deg=17.0, noise=0.5)
    s = p.truth["m_per_px"]
    free, passable, _ = pipeline.free_space(p.image, s)
    reg = pipeline.main_region(free, s, 0.25, [], passable)
    a = segment_spaces(reg.free_main, s)
    b = segment_spaces(reg.free_main, s, speck_m=0.0)
    assert np.array_equal(a.labels, b.labels) and a.doorways == b.doorways


def test_a_given_clearance_of_the_whole_free_space_gives_the_same_spaces():
    # the pipeline hands over the clearance of all free space; free_main is whole
    # components of it, so its clearance there is free_main's own
    import cv2

    from perception import pipeline

    p = generate("office", style="occupancy", seed=0, rotation_deg=17.0, noise=0.5)
    s = p.truth["m_per_px"]
    free, passable, _ = pipeline.free_space(p.image, s)
    free[5:9, 5:9] = True                    # a free speck apart from the plan
    reg = pipeline.main_region(free, s, 0.25, [], passable)
    assert not reg.free_main[5:9, 5:9].any()
    cl = cv2.distanceTransform(free.view(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
    # stage 3 sees free_main's own clearance: the speck apart from the plan is no free space
    from perception.rooms.fill import _edt
    from perception.rooms.segment import _prepared

    _, own = _prepared(reg.free_main, 0.0, cl)
    assert cl[5:9, 5:9].any() and np.array_equal(own, _edt(reg.free_main))
    a = segment_spaces(reg.free_main, s, speck_m=0.0)
    b = segment_spaces(reg.free_main, s, speck_m=0.0, clearance_px=cl)
    assert np.array_equal(a.labels, b.labels) and a.doorways == b.doorways and a.kinds == b.kinds
