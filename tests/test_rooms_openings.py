"""Rooms behind wide openings and in bays along a hall (issue 13), against the generator's
ground truth: the "openings" layout (a 3.2 m ring corridor; rooms open onto it through
gaps of 1.2-3 m, no door leaf) and the "hall" layout (a 6 m hall with shallow bays open
along their whole side but for 0.4 m of wall at each end). Detected, with no annotation:
every room is a space of its own, the corridors are not split, and every opening is a
doorway within 0.3 m of its middle, about as wide as the opening, joining the room to the
corridor. Also the wall-line finder on small hand-drawn masks."""

from __future__ import annotations

import math
from functools import lru_cache
from pathlib import Path

import numpy as np
import pytest

from perception.rooms import segment_spaces
from perception.synth import generate
from perception.wall_lines import dominant_angle_deg, wall_gap_chords
from test_rooms import check_doors, check_spaces, free_of

VARIANTS = {"plain": {}, "rotated": {"rotation_deg": 25.0}, "noisy": {"noise": 0.5}}
IPA = Path(__file__).resolve().parents[2] / "shared" / "data" / "ipa"


@lru_cache(maxsize=None)
def detected(layout: str, style: str, variant: str):
    p = generate(layout, style=style, seed=1, m_per_px=0.05, **VARIANTS[variant])
    return p, segment_spaces(free_of(p), p.truth["m_per_px"])


@pytest.mark.parametrize("variant", list(VARIANTS))
@pytest.mark.parametrize("style", ["occupancy", "blueprint"])
@pytest.mark.parametrize("layout", ["openings", "hall"])
def test_rooms_behind_wide_openings_are_rooms_of_their_own(layout, style, variant):
    p, seg = detected(layout, style, variant)
    assert any(d["width_m"] >= 2.0 for d in p.truth["doors"])  # the plan has wide openings
    space = check_spaces(p, seg)          # one space per room, corridors whole
    check_doors(p, seg, space)            # a doorway at every opening, the right two spaces
    rooms = {space[r["id"]] for r in p.truth["rooms"]}
    assert all(seg.kinds[k] == "room" for k in rooms)
    assert all(seg.kinds[space[c["id"]]] == "corridor" for c in p.truth["corridors"])


@pytest.mark.parametrize("layout", ["openings", "hall"])
def test_the_doorway_spans_the_opening(layout):
    p, seg = detected(layout, "occupancy", "plain")
    m = p.truth["m_per_px"]
    for d in p.truth["doors"]:
        g = min(seg.doorways, key=lambda g: math.dist(g.centre_px, d["centre_px"]))
        assert abs(g.width_px * m - d["width_m"]) <= 0.15, (d["id"], g.width_px * m, d["width_m"])


def test_each_room_is_covered_by_its_own_space():
    """Pixel overlap with the truth rooms (ipa's recall): the cut is at the opening, not
    a metre into the room or the corridor."""
    from perception.synth import space_labels

    p, seg = detected("openings", "occupancy", "plain")
    truth = space_labels(p.truth, corridors=False)
    for i, r in enumerate(p.truth["rooms"], start=1):
        mine = truth == i
        lab = np.bincount(seg.labels[mine]).argmax()
        assert np.count_nonzero(seg.labels[mine] == lab) >= 0.97 * np.count_nonzero(mine), r["name"]


def _wall(mask, r0, r1, c0, c1):
    mask[r0:r1, c0:c1] = False


def test_a_gap_in_a_thin_wall_line_is_closed_and_a_corridor_is_not():
    m = 0.05
    free = np.ones((200, 300), bool)
    free[:2], free[-2:], free[:, :2], free[:, -2:] = False, False, False, False
    _wall(free, 100, 104, 0, 120)          # a wall from the west ...
    _wall(free, 100, 104, 160, 300)        # ... and its continuation: a 2 m gap
    got = wall_gap_chords(free, m, angle_deg=0.0)
    assert len(got) == 1
    (a, b, w) = got[0]
    assert 100 <= a[1] <= 104 and abs(w * m - 2.0) < 0.06 and {a[0], b[0]} == {119.0, 160.0}
    # the same gap between two thick masses (outer walls with unknown space behind) is none
    thick = np.ones((200, 300), bool)
    thick[:2], thick[-2:], thick[:, :2], thick[:, -2:] = False, False, False, False
    _wall(thick, 80, 124, 0, 120)
    _wall(thick, 80, 124, 160, 300)
    assert wall_gap_chords(thick, m, angle_deg=0.0) == []


def test_furniture_in_a_row_is_no_wall_line():
    m = 0.05
    free = np.ones((200, 300), bool)
    free[:2], free[-2:], free[:, :2], free[:, -2:] = False, False, False, False
    for c in range(20, 280, 50):            # desks 1 x 0.3 m in a row, 1.5 m apart
        _wall(free, 100, 106, c, c + 20)
    assert wall_gap_chords(free, m, angle_deg=0.0) == []


@pytest.mark.parametrize("deg", [0.0, 12.0, 30.0, -20.0, 3.5, 4.0, -5.0])
def test_the_walls_direction_is_found(deg):
    p = generate("straight", style="occupancy", seed=0, rotation_deg=deg)
    got = dominant_angle_deg(p.image == 254)
    assert abs(((got - deg) + 45) % 90 - 45) <= 1.0


@pytest.mark.skipif(not (IPA / "lab_a_scan.png").exists(), reason="shared ipa maps absent")
def test_lab_bays_off_the_ring_corridor_are_rooms():
    """lab_a_scan: the bays of the two blocks in the ring corridor's middle open along
    their side; the ground truth closes them. Their segments must each lie in one room."""
    import cv2

    from perception.pipeline import spaces
    from perception.loading import parse_annotations

    free = cv2.imread(str(IPA / "lab_a_scan.png"), cv2.IMREAD_GRAYSCALE) > 250
    _, gt = cv2.connectedComponents((cv2.imread(str(IPA / "lab_a_scan_gt_segmentation.png"),
                                                cv2.IMREAD_GRAYSCALE) > 250).view(np.uint8),
                                    connectivity=4)
    seg = spaces(free, 0.05, parse_annotations(None, None)).labels
    prec = []
    for k in range(1, int(seg.max()) + 1):
        on = seg == k
        if on.sum() > 100:
            prec.append(np.bincount(gt[on & (gt > 0)]).max() / on.sum())
    assert np.mean(prec) >= 0.95


def test_free_specks_apart_from_the_spaces_join_the_space_beside_them():
    from perception.rooms import attach_stray_free

    free = np.zeros((100, 200), bool)
    free[10:60, 10:60] = True                 # a room
    labels = np.where(free, 3, 0).astype(np.int32)
    free[30, 62] = free[31, 63] = True       # scan specks in its wall, 0.1-0.15 m away
    free[30, 150] = True                     # a speck 4.5 m away
    got = attach_stray_free(labels.copy(), free, 0.05)
    assert got[30, 62] == got[31, 63] == 3 and got[30, 150] == 0
    assert np.array_equal(got[free & (labels > 0)], labels[free & (labels > 0)])


def test_bench_scores_what_cogmap_exports(tmp_path):
    """bench rooms scores perceive + kbs.export.label_image; `cogmap build` then `cogmap
    export rooms --format png` writes the same image (the product and the benchmark cannot
    drift apart), and it segments the generated rooms behind wide openings."""
    import cv2

    from bench.eval_rooms import cli_labels, product_labels, recall_precision
    from perception.synth import space_labels

    p = generate("openings", style="occupancy", seed=2, m_per_px=0.05)
    img = tmp_path / "lab.png"
    cv2.imwrite(str(img), np.where(p.image == 254, 255, 0).astype(np.uint8))  # ipa colours
    mine, _ = product_labels(img, tmp_path)
    assert np.array_equal(cli_labels(img, tmp_path), mine)
    truth = space_labels(p.truth)
    truth[truth > len(p.truth["rooms"])] = len(p.truth["rooms"]) + 1  # the ring is one corridor
    r, prec, _, _ = recall_precision(mine, truth, p.image == 254)
    assert r >= 0.97 and prec >= 0.97, (r, prec)
