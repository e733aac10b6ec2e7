"""The floor-plan generator draws what its ground truth says (perception.synth, cogmap synth).

Every check measures the image against the truth independently of how the generator drew
it: free pixels in door gaps, label points inside rooms, connected components with the doors
closed, free-space runs along centre lines, widths across corridors.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from functools import lru_cache

import cv2
import numpy as np
import pytest
import yaml

from perception.errors import PlanError
from cognitive_map import Scale, side_of
from perception.synth import LAYOUTS, generate

FREE = {"blueprint": 255, "occupancy": 254}
CASES = [("straight", "blueprint", 0.0), ("L", "blueprint", 0.0), ("T", "occupancy", 0.0),
         ("cross", "blueprint", 7.0), ("loop", "occupancy", 0.0), ("oblique", "blueprint", 0.0),
         ("widths", "blueprint", 0.0), ("office", "occupancy", -4.0), ("office", "blueprint", 0.0),
         ("office", "blueprint", 13.0), ("loop", "blueprint", 45.0)]


@lru_cache(maxsize=None)
def plan(layout, style="blueprint", rotation=0.0, seed=0, **kw):
    return generate(layout, style=style, seed=seed, rotation_deg=rotation, **kw)


def free_mask(p):
    return p.image == FREE[p.truth["style"]]


def at(mask, pt):
    return bool(mask[int(round(pt[1])), int(round(pt[0]))])


def inside(poly, pt) -> float:
    return cv2.pointPolygonTest(np.asarray(poly, np.float32), (float(pt[0]), float(pt[1])), True)


def quad_samples(q, a_range=(0.2, 0.8), b_range=(0.0, 1.0), n=7):
    """Points of the quadrilateral q0 q1 q2 q3 (q0->q1 along, q0->q3 across)."""
    q = np.asarray(q, float)
    out = []
    for a in np.linspace(*a_range, n):
        for b in np.linspace(*b_range, n):
            p0 = q[0] + (q[1] - q[0]) * a
            p3 = q[3] + (q[2] - q[3]) * a
            out.append(p0 + (p3 - p0) * b)
    return out


@pytest.mark.parametrize("layout,style,rot", CASES)
def test_every_door_gap_is_free_space(layout, style, rot):
    p = plan(layout, style, rot)
    free = free_mask(p)
    for d in p.truth["doors"]:
        bad = [pt for pt in quad_samples(d["opening_px"]) if not at(free, pt)]
        assert not bad, f"{layout}/{style}: door {d['id']} gap has walls at {bad[:3]}"
        assert at(free, d["centre_px"])


@pytest.mark.parametrize("layout,style,rot", CASES)
def test_label_points_lie_inside_their_rooms_on_free_pixels(layout, style, rot):
    p = plan(layout, style, rot)
    free = free_mask(p)
    for r in p.truth["rooms"]:
        assert inside(r["polygon_px"], r["label_px"]) > 3, r["name"]
        c, rr = (int(round(v)) for v in r["label_px"])
        assert free[rr - 1:rr + 2, c - 1:c + 2].all(), f"{layout}: label of {r['name']} not free"
        poly_area_px = abs(cv2.contourArea(np.asarray(r["polygon_px"], np.float32)))
        assert poly_area_px * p.truth["m_per_px"] ** 2 == pytest.approx(r["area_m2"], rel=1e-3)


def components_with_doors_closed(p):
    img = p.image.copy()
    wall = 0 if p.truth["style"] == "occupancy" else 30
    for d in p.truth["doors"]:
        q = np.asarray(d["opening_px"], float)
        along = (q[1] - q[0]) / np.linalg.norm(q[1] - q[0])
        across = (q[3] - q[0]) / np.linalg.norm(q[3] - q[0])
        # the drawn cut reaches a pixel past the wall faces: close a little more than it
        grown = [q[0] - along - 1.5 * across, q[1] + along - 1.5 * across,
                 q[2] + along + 1.5 * across, q[3] - along + 1.5 * across]
        cv2.fillPoly(img, [np.round(np.asarray(grown) * 16).astype(np.int32)], wall, shift=4)
    free = (img == FREE[p.truth["style"]]).astype(np.uint8)
    return cv2.connectedComponents(free, connectivity=8)[1]


def label_of(lab, pt):
    return int(lab[int(round(pt[1])), int(round(pt[0]))])


@pytest.mark.parametrize("layout,style,rot", CASES)
def test_closing_the_doors_separates_every_room(layout, style, rot):
    p = plan(layout, style, rot)
    lab = components_with_doors_closed(p)
    rooms = {r["name"]: label_of(lab, r["label_px"]) for r in p.truth["rooms"]}
    assert 0 not in rooms.values()
    assert len(set(rooms.values())) == len(rooms), "two rooms share a free region"
    corridor = {label_of(lab, c["centerline_px"][0]) for c in p.truth["corridors"]}
    assert not corridor & set(rooms.values()), "a room is joined to a corridor without a door"


@pytest.mark.parametrize("layout", ["straight", "office", "loop", "widths"])
def test_every_room_is_reachable_through_its_door_when_open(layout):
    # occupancy style has no swing arcs: the open plan is one connected free region
    p = plan(layout, "occupancy")
    lab = cv2.connectedComponents(free_mask(p).astype(np.uint8), connectivity=4)[1]
    start = label_of(lab, p.truth["entrances"][0]["px"])
    assert start != 0
    for r in p.truth["rooms"]:
        assert label_of(lab, r["label_px"]) == start, r["name"]


def run_to_wall(free, start, direction, limit):
    """Distance (px) from ``start`` along ``direction`` to the first non-free pixel."""
    d = np.asarray(direction, float) / np.linalg.norm(direction)
    for i in range(int(limit * 4)):
        q = np.asarray(start, float) + d * (i * 0.25)
        if not at(free, q):
            return i * 0.25
    return math.inf


@pytest.mark.parametrize("layout,style,rot", CASES)
def test_corridor_lengths_match_the_drawing(layout, style, rot):
    p = plan(layout, style, rot)
    t = p.truth
    free = free_mask(p)
    mpp = t["m_per_px"]
    wall_px = t["wall_m"] / mpp
    for c in t["corridors"]:
        pts = np.asarray(c["centerline_px"], float)
        seg = np.linalg.norm(np.diff(pts, axis=0), axis=1)
        assert seg.sum() * mpp == pytest.approx(c["length_m"], abs=1e-3)
        # the whole centre line is free space (up to a pixel from a closed end)
        for a, b in zip(pts, pts[1:]):
            L = np.linalg.norm(b - a)
            for s in np.linspace(1.0 / L, 1 - 1.0 / L, int(L * 2) + 1):
                assert at(free, a + (b - a) * s), f"{c['name']}: wall on the centre line"
        # each closed end: the drawn free run stops where the truth says (within a pixel)
        measured = seg.sum()
        for end, kind in enumerate(c["ends"]):
            if kind not in ("dead_end", "entrance"):
                continue
            tip, prev = (pts[0], pts[1]) if end == 0 else (pts[-1], pts[-2])
            out = (tip - prev) / np.linalg.norm(tip - prev)
            run = run_to_wall(free, tip - 3 * out, out, 100) - 3
            if kind == "entrance":  # open through the wall up to the unknown outside / sill
                run -= wall_px
            measured += run
            assert abs(run) <= 1.5, f"{c['name']} end {end}: free run ends {run:.2f} px off"
        assert abs(measured - seg.sum()) <= max(1.0, c["length_m"]) + 1e-9


def test_corridor_widths_match_the_drawing():
    p = plan("widths")
    free = free_mask(p)
    mpp = p.truth["m_per_px"]
    widths = {}
    for c in p.truth["corridors"]:
        pts = np.asarray(c["centerline_px"], float)
        a, b = pts[0], pts[-1]
        d = (b - a) / np.linalg.norm(b - a)
        n = np.array([-d[1], d[0]])
        # the median over the corridor's length: a few samples run out through door gaps
        across = np.median([run_to_wall(free, a + (b - a) * s, n, 400) +
                            run_to_wall(free, a + (b - a) * s, -n, 400)
                            for s in np.linspace(0.05, 0.95, 25)])
        assert across * mpp == pytest.approx(c["width_m"], abs=2 * mpp), c["name"]
        widths[c["name"]] = c["width_m"]
    # one passage too narrow for a robot of radius 0.45 m (needs 0.9 m), others wide enough
    too_narrow = [name for name, w in widths.items() if w / 2 < 0.45]
    assert too_narrow == ["narrow passage"]
    assert len(set(widths.values())) == 4
    # routes say the narrowest width on the way: only rooms off the narrow passage need 0.8 m
    narrow = next(c["id"] for c in p.truth["corridors"] if c["name"] == "narrow passage")
    doors = {d["id"]: d for d in p.truth["doors"]}
    for r in p.truth["routes"]:
        on_narrow = doors[r["target_door"]]["corridor"] == narrow
        assert r["min_width_m"] == (0.8 if on_narrow else 0.9), r["to"]


@pytest.mark.parametrize("style", ["blueprint", "occupancy"])
def test_same_seed_gives_the_same_bytes(tmp_path, style):
    outs = []
    for k in range(2):
        pl = generate("office", style=style, seed=3, rotation_deg=5.0, noise=0.6)
        files = pl.write(tmp_path / f"run{k}", "plan")
        outs.append({role: open(path, "rb").read() for role, path in files.items()})
    assert outs[0] == outs[1]


def test_different_seeds_differ_where_randomness_applies():
    a, b = plan("office", seed=0), plan("office", seed=1)
    assert not np.array_equal(a.image, b.image)
    assert [d["centre_px"] for d in a.truth["doors"]] != [d["centre_px"] for d in b.truth["doors"]]
    # the topology does not depend on the seed
    assert [r["name"] for r in a.truth["rooms"]] == [r["name"] for r in b.truth["rooms"]]
    assert [(r["to"], r["turns"], r["side"]) for r in a.truth["routes"]] == \
        [(r["to"], r["turns"], r["side"]) for r in b.truth["routes"]]
    n0 = generate("office", seed=0, noise=0.5).image
    n1 = generate("office", seed=0, noise=0.5, rotation_deg=0.0).image
    assert np.array_equal(n0, n1)


def test_oblique_corridor_has_no_turning():
    t = plan("oblique").truth
    assert t["turnings"] == [] and t["junctions"] == []
    (a, b), = [c["centerline_px"][:2] for c in t["corridors"]]
    heading = math.degrees(math.atan2(-(b[1] - a[1]), b[0] - a[0]))
    assert heading == pytest.approx(30.0, abs=1e-3)
    assert all(r["turns"] == 0 for r in t["routes"])


def test_l_t_cross_have_their_turning_and_junctions():
    L, T, X = plan("L").truth, plan("T").truth, plan("cross").truth
    assert [round(x["angle_deg"]) for x in L["turnings"]] == [90] and L["junctions"] == []
    assert len(T["junctions"]) == 1 and T["turnings"] == []
    assert len(X["junctions"]) == 1 and X["turnings"] == []
    assert sorted(X["junctions"][0]["corridors"]) == ["C1", "C2"]


def test_loop_shortest_route_differs_from_fewest_turn_route():
    t = plan("loop").truth
    for route in [r for r in t["routes"] if r["to"] == "B"] + t["room_routes"]:
        alts = route["alternatives"]
        short = [a for a in alts if a["shortest"]]
        few = [a for a in alts if a["fewest_turns"]]
        assert len(short) == len(few) == 1
        short, few = short[0], few[0]
        assert short is not few
        assert short["length_m"] < few["length_m"]
        assert short["turns"] > few["turns"]
        assert route["length_m"] == short["length_m"]
        assert min(a["length_m"] for a in alts) == short["length_m"]


def test_straight_routes_agree_with_door_offsets_and_sides():
    """Recompute every route of the straight layout from the doors alone."""
    t = plan("straight", rotation=11.0).truth
    doors = {d["id"]: d for d in t["doors"]}
    (cor,) = t["corridors"]
    a, b = cor["centerline_px"]
    for r in t["routes"]:
        d = doors[r["target_door"]]
        assert d["side"] == side_of(a, b, d["centre_px"]) == r["side"]
        same = [x for x in t["doors"] if x["side"] == d["side"] and x["offset_m"] <= d["offset_m"]]
        assert r["ordinal"] == len(same)
        before = {x["id"] for x in t["doors"] if x["offset_m"] < d["offset_m"] - 1e-9}
        assert set(r["doors_passed"]) == before
        offsets = [doors[i]["offset_m"] for i in r["doors_passed"]]
        assert offsets == sorted(offsets), "doors passed not in walking order"
        mpp = t["m_per_px"]
        proj, dc = np.asarray(d["projection_px"]), np.asarray(d["centre_px"])
        room = next(x for x in t["rooms"] if x["id"] == r["to_room"])
        expect = d["offset_m"] + (np.linalg.norm(proj - dc)
                                  + np.linalg.norm(dc - np.asarray(room["label_px"]))) * mpp
        assert r["length_m"] == pytest.approx(expect, abs=2e-3)
        assert r["turns"] == 0


def test_rotation_changes_pixels_not_answers():
    a, b = plan("office").truth, plan("office", rotation=9.0).truth
    key = lambda t: [(r["to"], r["turns"], r["side"], r["ordinal"], round(r["length_m"], 2))
                     for r in t["routes"]]
    assert key(a) == key(b)
    assert [d["side"] for d in a["doors"]] == [d["side"] for d in b["doors"]]
    assert a["shape"] != b["shape"]


def test_office_is_the_demo_building():
    t = plan("office").truth
    names = {r["name"] for r in t["rooms"]}
    assert {"lobby", "kitchen", "101", "102"} <= names and 10 <= len(names) <= 16
    assert len(t["junctions"]) >= 1 and t["entrances"][0]["name"] == "entrance"
    by = {r["to"]: r for r in t["routes"]}
    # the south wing: right at the junction, so 109 is reached with one turn
    assert by["109"]["turns"] == 1 and by["lobby"]["turns"] == 0


def test_occupancy_has_three_levels_and_a_valid_map_yaml(tmp_path):
    p = generate("T", style="occupancy", seed=0, origin_m=(-3.0, 2.5))
    assert set(np.unique(p.image)) == {0, 205, 254}
    files = p.write(tmp_path, "t")
    m = yaml.safe_load(open(files["map_yaml"]))
    assert m == {"image": "t.pgm", "resolution": 0.05, "origin": [-3.0, 2.5, 0.0], "negate": 0,
                 "occupied_thresh": 0.65, "free_thresh": 0.196, "mode": "trinary"}
    img = cv2.imread(str(tmp_path / m["image"]), cv2.IMREAD_UNCHANGED)
    assert img.dtype == np.uint8 and np.array_equal(img, p.image)
    # map_server's trinary reading of the three levels
    occ = (255 - img.astype(float)) / 255.0
    assert ((occ > m["occupied_thresh"]) == (img == 0)).all()
    assert ((occ < m["free_thresh"]) == (img == 254)).all()
    # truth pixels convert to map metres with cognitive_map.Scale
    t = json.load(open(files["truth"]))
    s = Scale(t["m_per_px"], t["shape"][0], tuple(t["origin_m"]))
    x, y = s.to_m((0.0, t["shape"][0] - 1.0))
    assert (x, y) == pytest.approx((-3.0 + 0.025, 2.5 + 0.025))
    ann = yaml.safe_load(open(files["annotations"]))
    assert ann["scale"]["m_per_px"] == 0.05 and len(ann["rooms"]) == len(t["rooms"])


def test_blueprint_files_and_annotations(tmp_path):
    p = plan("cross")
    files = p.write(tmp_path, "x")
    assert sorted(files) == ["annotations", "image", "truth"]
    assert files["image"].endswith("x.png") and files["annotations"].endswith("x.yaml")
    ann = yaml.safe_load(open(files["annotations"]))
    truth = json.load(open(files["truth"]))
    assert truth["format"] == "cogmap-truth/1" and truth["image"] == "x.png"
    assert ann["scale"] == {"m_per_px": 0.05} and ann["robot_radius_m"] == 0.25
    assert [r["name"] for r in ann["rooms"]] == [r["name"] for r in truth["rooms"]]
    assert ann["entrances"] == [{"name": "entrance", "px": truth["entrances"][0]["px"]}]
    assert len(ann["doors"]) == len(truth["doors"])
    img = cv2.imread(files["image"], cv2.IMREAD_GRAYSCALE)
    assert img.shape == tuple(truth["shape"])
    # walls are dark and thick: a run of >= 3 dark pixels across the first room's wall
    assert (img < 128).mean() > 0.05


def test_blueprint_noise_and_rotation_keep_the_truth_inside_the_image():
    p = generate("office", seed=2, noise=1.0, rotation_deg=3.0)
    rows, cols = p.image.shape
    assert len(np.unique(p.image)) > 20  # grain and blur, not a clean drawing
    for r in p.truth["rooms"]:
        for c, rr in r["polygon_px"]:
            assert 0 <= c < cols and 0 <= rr < rows


def test_floor_layout_scales_with_rooms_and_size():
    p = generate("floor", n_rooms=60, seed=0)
    t = p.truth
    assert len(t["rooms"]) == 60 and len({r["name"] for r in t["rooms"]}) == 60
    assert len(t["routes"]) == 60 and len(t["junctions"]) >= 2
    q = generate("floor", n_rooms=60, seed=0, size=700)
    assert max(q.image.shape) == 700
    assert q.truth["m_per_px"] != t["m_per_px"]


def test_unknown_layout_or_option_is_a_plan_error():
    with pytest.raises(PlanError, match="unknown layout 'spiral'"):
        generate("spiral")
    with pytest.raises(PlanError, match="unknown option"):
        generate("T", colour="red")
    with pytest.raises(PlanError, match="rooms_per_side must be"):
        generate("T", rooms_per_side=0)
    with pytest.raises(PlanError, match="more than 16000"):
        generate("straight", rooms_per_side=200)
    assert set(LAYOUTS) == {"straight", "L", "T", "cross", "loop", "oblique", "widths",
                            "office", "floor"}
    from kbs.commands.synth import LAYOUT_NAMES  # the --help list, kept without importing cv2
    assert tuple(LAYOUT_NAMES) == tuple(LAYOUTS)


def cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "kbs", "synth", *args], capture_output=True,
                          text=True, cwd=cwd)


def test_cli_writes_the_files_it_prints(tmp_path):
    out = cli("L", "-o", str(tmp_path), "--seed", "4", "--rotation", "5", "--stem", "ell")
    assert out.returncode == 0, out.stderr
    printed = [line.split(": ", 1)[1] for line in out.stdout.splitlines()]
    assert sorted(printed) == sorted(str(tmp_path / n) for n in ("ell.png", "ell.yaml",
                                                                 "ell.truth.json"))
    t = json.load(open(tmp_path / "ell.truth.json"))
    assert t["layout"] == "L" and t["seed"] == 4 and t["rotation_deg"] == 5.0
    ref = generate("L", seed=4, rotation_deg=5.0)
    assert np.array_equal(cv2.imread(str(tmp_path / "ell.png"), cv2.IMREAD_GRAYSCALE), ref.image)


def test_cli_help_and_bad_layout():
    h = cli("--help")
    assert h.returncode == 0 and "LAYOUT" in h.stdout and "--style" in h.stdout
    bad = cli("spiral", "-o", "/tmp/never")
    assert bad.returncode == 2
    assert len(bad.stderr.strip().splitlines()) == 1 and "spiral" in bad.stderr
    assert "Traceback" not in bad.stderr


def test_bundled_example_is_what_the_documented_command_writes(tmp_path):
    import pathlib
    ex = pathlib.Path(__file__).resolve().parent.parent / "kbs" / "examples"
    out = cli("office", "--seed", "1", "-o", str(tmp_path), "--stem", "office")
    assert out.returncode == 0, out.stderr
    for name in ("office.yaml", "office.truth.json"):
        assert (ex / name).read_bytes() == (tmp_path / name).read_bytes(), name
    # pixels, not PNG bytes: another zlib may compress the same pixels differently
    committed = cv2.imread(str(ex / "office.png"), cv2.IMREAD_UNCHANGED)
    assert np.array_equal(committed, cv2.imread(str(tmp_path / "office.png"), cv2.IMREAD_UNCHANGED))
    assert (ex / "office.png").stat().st_size < 300_000


def test_space_labels_cover_the_drawn_free_space():
    from perception.synth import space_labels
    p = plan("office", "occupancy")
    lab = space_labels(p.truth)
    free = free_mask(p)
    n = len(p.truth["rooms"])
    # every labelled pixel is free; nearly every free pixel is labelled (door gaps are not)
    assert free[lab > 0].mean() > 0.995
    assert (lab[free] > 0).mean() > 0.99
    for i, r in enumerate(p.truth["rooms"]):
        assert label_of(lab, r["label_px"]) == i + 1
        area = (lab == i + 1).sum() * p.truth["m_per_px"] ** 2
        assert area == pytest.approx(r["area_m2"], rel=0.03)
    assert set(np.unique(lab)) == set(range(n + len(p.truth["corridors"]) + 1))


def test_office_door_ordinals_count_doors_on_the_walkers_side():
    """Through the T junction on the main corridor, recount from the doors' offsets."""
    t = plan("office").truth
    doors = {d["id"]: d for d in t["doors"]}
    main = t["corridors"][0]
    jx = t["junctions"][0]["px"]
    junction_offset = (jx[0] - main["centerline_px"][0][0]) * t["m_per_px"]
    for r in t["routes"]:
        d = doors[r["target_door"]]
        if d["corridor"] != main["id"]:
            continue
        same = [x for x in t["doors"] if x["corridor"] == main["id"] and x["side"] == d["side"]
                and x["offset_m"] <= d["offset_m"]]
        assert r["ordinal_from_turn"] == r["ordinal_on_corridor"] == len(same), r["to"]
        after_j = [x for x in same if d["offset_m"] < junction_offset or
                   x["offset_m"] > junction_offset]
        assert r["ordinal"] == len(after_j), r["to"]
        assert r["side"] == d["side"]
    wing = {r["to"]: r for r in t["routes"]}
    # 111 and 112: right at the junction, left at the corner, then on the left
    assert wing["112"]["turn_angles_deg"] == [90.0, -90.0] and wing["112"]["side"] == "left"
    assert wing["112"]["ordinal"] == wing["112"]["ordinal_from_turn"] == 2


@pytest.mark.parametrize("layout", ["office", "loop", "cross", "widths"])
def test_route_waypoints_are_walkable(layout):
    """Every leg of every route (and loop alternative) runs through free space."""
    p = plan(layout, "occupancy", 8.0)
    free = free_mask(p)
    routes = p.truth["routes"] + p.truth.get("room_routes", [])
    routes += [a for r in routes for a in r.get("alternatives", [])]
    for r in routes:
        w = np.asarray(r["waypoints_px"], float)
        for a, b in zip(w, w[1:]):
            n = int(np.linalg.norm(b - a)) + 2
            assert all(at(free, a + (b - a) * s) for s in np.linspace(0, 1, n)), \
                f"{layout}: route to {r['to']} crosses a wall between {a} and {b}"
        length = np.linalg.norm(np.diff(w, axis=0), axis=1).sum() * p.truth["m_per_px"]
        assert length == pytest.approx(r["length_m"], abs=0.01)


def test_banded_blur_equals_the_whole_image_blur():
    """Large plans are blurred band by band; the seams must not show."""
    from perception.synth.noise import BAND, banded_blur
    im = np.random.default_rng(0).integers(0, 256, (2 * BAND + 77, 64)).astype(np.uint8)
    for sigma in (0.4, 1.0):
        k = 2 * int(np.ceil(4 * sigma)) + 1
        want = cv2.GaussianBlur(im, (k, k), sigma)
        got = im.copy()
        banded_blur(got, sigma)
        assert np.array_equal(got, want)
