"""Real-looking drawings (issue 9): the kind of image is detected, the building's interior is
the walkable region (never the outside, a scale bar or a title block), entrances are the
openings of the outer wall, and a drawing that gives an implausible map fails with one line
(exit 2) and leaves no knowledge base behind. Plans are generated (perception.synth) with
exact ground truth; the public real plans are used when present."""

from __future__ import annotations

import math
import os
import subprocess
import sys
from functools import lru_cache
from pathlib import Path

import cv2
import numpy as np
import pytest

from perception.drawing import detect_kind
from perception.loading import read_image
from perception.pipeline import perceive_array
from perception.synth import generate, space_labels

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT.parent / "shared" / "data"

# style, options, the kind perception must say
CASES = {
    "lines-1px-arcs": ("lines", {}, "line drawing"),
    "lines-1px-arcs-rotated-jpeg": ("lines", {"rotation_deg": 6.0, "jpeg": 70}, "line drawing"),
    "lines-3px-rotated": ("lines", {"line_px": 3, "rotation_deg": 5.0}, None),
    "rgba-arcs-rotated": ("rgba", {"rotation_deg": -9.0}, "wall raster"),
    "filled-fills-arcs": ("filled", {}, "filled plan"),
    "filled-jpeg-rotated": ("filled", {"jpeg": 60, "rotation_deg": 4.0}, "filled plan"),
    # a sheet drawn at an angle to the paper (a wing of a building, a scan laid crooked):
    # its walls are no longer near the image axes
    "lines-1px-arcs-rotated-30": ("lines", {"rotation_deg": 30.0}, "line drawing"),
}


@lru_cache(maxsize=None)
def case(name: str, layout: str = "T"):
    style, opts, _ = CASES[name]
    p = generate(layout=layout, style=style, seed=0, **opts)
    # only the scale: rooms, doors and entrances are for perception to find
    ann = {"scale": {"m_per_px": p.truth["m_per_px"]}}
    report: dict = {}
    m = perceive_array(p.image, p.truth["m_per_px"], ann, report=report)
    return p, m, report


@pytest.mark.parametrize("name", CASES)
def test_kind_is_detected(name):
    _, _, report = case(name)
    want = CASES[name][2]
    if want:
        assert report["kind"].kind == want, report["kind"].line()
    assert report["kind"].kind != "occupancy map"
    if CASES[name][0] == "filled":
        assert report["kind"].fills, report["kind"].line()


@pytest.mark.parametrize("name,layout", [(n, lay) for n in CASES for lay in ("T", "loop")] +
                         [("lines-1px-arcs-rotated-30", "L")])
def test_rooms_and_doors_against_truth(name, layout):
    p, m, _ = case(name, layout)
    s = p.truth["m_per_px"]
    truth_rooms, truth_doors = p.truth["rooms"], p.truth["doors"]
    assert len(m.rooms()) >= math.ceil(0.8 * len(truth_rooms)), (len(m.rooms()), len(truth_rooms))
    # every truth room holds one perceived room's label point
    lab = space_labels(p.truth, corridors=False)
    got = {int(lab[int(round(r.label_px[1])), int(round(r.label_px[0]))]) for r in m.rooms()}
    assert len(got - {0}) >= math.ceil(0.8 * len(truth_rooms)), got
    found = 0
    for d in truth_doors:
        c = d["centre_px"]
        dist = min((math.hypot(x.centre_px[0] - c[0], x.centre_px[1] - c[1]) for x in m.doors.values()),
                   default=math.inf)
        found += dist * s <= 0.5
    assert found >= math.ceil(0.8 * len(truth_doors)), (found, len(truth_doors))


# drawings whose door arcs are drawn in a pen as fine as the walls' or finer, and the share
# of the truth's doors (all are drawn with a leaf and a swing) whose arcs must be found
SWUNG = {"lines-1px-arcs": 1.0, "lines-1px-arcs-rotated-jpeg": 1.0, "rgba-arcs-rotated": 1.0,
         "filled-fills-arcs": 0.9}


@pytest.mark.parametrize("layout", ["T", "loop"])
@pytest.mark.parametrize("name", SWUNG)
def test_door_arcs_are_doors_at_their_openings(name, layout):
    """Each door-swing arc found is a door of the map: at the opening (within 0.3 m of the
    truth's door centre), as wide as the door (within 0.1 m), and opening into the truth's
    room (the space the sweep lies in holds that room's label point)."""
    p, m, report = case(name, layout)
    s = p.truth["m_per_px"]
    rooms = {r["id"]: r for r in p.truth["rooms"]}
    swings = report.get("door_swings", [])
    leafed = [d for d in p.truth["doors"] if "opening" not in d["tags"]]
    assert len(swings) >= math.ceil(SWUNG[name] * len(leafed)), (len(swings), len(leafed))
    matched = set()
    for sw in swings:
        d = min(leafed, key=lambda d: math.dist(d["centre_px"], sw["centre_px"]))
        assert math.dist(d["centre_px"], sw["centre_px"]) * s <= 0.3, (sw, d["id"])
        assert abs(sw["width_m"] - d["width_m"]) <= 0.1, (sw, d["id"], d["width_m"])
        lp = rooms[d["room"]]["label_px"]
        assert sw["into"] is not None and \
            m.spaces[sw["into"]].label == int(m.labels[int(round(lp[1])), int(round(lp[0]))]), (sw, d["room"])
        # the map's door is that door, between the corridor and that room
        door = m.doors[sw["door"]]
        assert sw["into"] in door.spaces and math.dist(door.centre_px, sw["centre_px"]) < 1e-6
        matched.add(d["id"])
    assert len(matched) == len(swings)  # one door per arc, never two


@pytest.mark.parametrize("layout", ["T", "loop"])
def test_door_arcs_under_jpeg_noise_and_rotation(layout):
    """A filled plan passed through JPEG (quality 60: ringing around every 1-px arc on the
    coloured floors) and rotated 4 degrees: the door arcs of at least 80 % of the truth's
    doors are found within 0.3 m of their openings (half of them were, before the arcs
    were looked for on the ink without its specks)."""
    p, m, report = case("filled-jpeg-rotated", layout)
    s = p.truth["m_per_px"]
    swings = report.get("door_swings", [])
    leafed = [d for d in p.truth["doors"] if "opening" not in d["tags"]]
    found = sum(min((math.dist(d["centre_px"], sw["centre_px"]) for sw in swings),
                    default=math.inf) * s <= 0.3 for d in leafed)
    assert found >= math.ceil(0.8 * len(leafed)), (found, len(leafed))


def test_door_arcs_join_each_room_to_its_corridor():
    """With every door's arc found, every room of the truth is a room of its own and each
    arc's door joins a corridor to a room (the cut at the opening leaves no sliver of the
    room with the corridor, nor of the corridor with the room)."""
    p, m, report = case("lines-1px-arcs", "loop")
    lab = space_labels(p.truth, corridors=False)
    rooms = {int(lab[int(round(r.label_px[1])), int(round(r.label_px[0]))]) for r in m.rooms()}
    assert len(rooms - {0}) == len(p.truth["rooms"])
    assert len(report["door_swings"]) == len(p.truth["doors"])
    # every room's door joins it to a corridor
    kinds = {k: v.kind for k, v in m.spaces.items()}
    for sw in report["door_swings"]:
        a, b = m.doors[sw["door"]].spaces
        assert {kinds[a], kinds[b]} == {"corridor", "room"}, (sw, kinds[a], kinds[b])


@pytest.mark.parametrize("name", CASES)
def test_walkable_region_is_the_inside_and_entrances_are_the_openings(name):
    p, m, report = case(name)
    s = p.truth["m_per_px"]
    inside = space_labels(p.truth) > 0
    # the free space perception kept lies in the building (a wall's width of slack), never
    # in the title block, scale bar or the paper around
    grown = cv2.dilate(inside.view(np.uint8), np.ones((2 * int(0.4 / s) + 1,) * 2, np.uint8)) > 0
    rows, cols = np.nonzero(m.labels)
    assert rows.size and np.mean(grown[rows, cols]) > 0.999
    assert np.count_nonzero(m.labels) * s * s > 0.7 * np.count_nonzero(inside) * s * s
    # one building: the paper between it and its dimension line, scale bar or title block is
    # no second one
    assert len(report["interior"].buildings_m2) == 1, report["interior"].buildings_m2
    # the drawn entrance gap is found as an entrance, where the truth has it
    ents = list(m.entrances.values())
    assert len(ents) == len(p.truth["entrances"]), [e.px for e in ents]
    for e in p.truth["entrances"]:
        d = min(math.hypot(x.px[0] - e["px"][0], x.px[1] - e["px"][1]) for x in ents) * s
        assert d <= 1.5, d


@pytest.mark.parametrize("layout", ["L", "loop"])
@pytest.mark.parametrize("angle", [35.0, 60.0])
def test_line_drawing_at_any_angle_is_read_as_lines(layout, angle):
    """A 1-px line drawing laid at an angle to the paper (its wall outlines touch in
    places, so the stroke test keeps up to a third of its ink): still a line drawing, with
    its rooms (as a filled plan it had 1 of 26 rooms at 35 degrees, 2 of 13 at 60)."""
    p = generate(layout=layout, style="lines", seed=0, rotation_deg=angle)
    s = p.truth["m_per_px"]
    report: dict = {}
    m = perceive_array(p.image, s, {"scale": {"m_per_px": s}}, report=report)
    assert report["kind"].kind == "line drawing", report["kind"].line()
    lab = space_labels(p.truth, corridors=False)
    got = {int(lab[int(round(r.label_px[1])), int(round(r.label_px[0]))]) for r in m.rooms()}
    assert len(got - {0}) >= math.ceil(0.8 * len(p.truth["rooms"])), (len(got), len(p.truth["rooms"]))


def test_rgba_and_grey_read_alike():
    """The same drawing as grey, RGBA on transparent, 16-bit and palette-like colour gives the
    same walls (the kind may differ, the rooms may not)."""
    p = generate(layout="L", style="lines", seed=1, door_arcs=False)
    grey = p.image
    rgba = np.zeros(grey.shape + (4,), np.uint8)
    rgba[..., :3] = (40, 160, 20)
    rgba[..., 3] = 255 - grey
    wide = grey.astype(np.uint16) * 257
    bgr = cv2.cvtColor(grey, cv2.COLOR_GRAY2BGR)
    counts = set()
    for img in (grey, rgba, wide, bgr):
        m = perceive_array(img, p.truth["m_per_px"], {"scale": {"m_per_px": p.truth["m_per_px"]}})
        counts.add((len(m.rooms()), len(m.doors)))
    assert len(counts) == 1 and next(iter(counts))[0] == len(p.truth["rooms"]), counts


PUBLIC = [("stage/889_05.png", "line drawing"), ("mlstruct/floor848.png", "wall raster"),
          ("rmf_hotel/hotel_L2.png", "filled plan"), ("rmf_hotel/hotel_L1.png", "filled plan"),
          ("ipa/office_a.png", "occupancy map"), ("ipa/NLB.png", "occupancy map")]


@pytest.mark.parametrize("rel,kind", PUBLIC, ids=[r for r, _ in PUBLIC])
def test_public_plans_kind(rel, kind):
    path = DATA / rel
    if not path.exists():
        pytest.skip(f"{path} not present")
    assert detect_kind(read_image(path)).kind in (kind, "filled plan" if kind == "line drawing" else kind)


def test_thin_line_public_plan_builds_its_interior():
    path = DATA / "stage" / "889_05.png"
    if not path.exists():
        pytest.skip(f"{path} not present")
    report: dict = {}
    m = perceive_array(read_image(path), 0.05, {"scale": {"m_per_px": 0.05}}, report=report)
    assert report["kind"].kind == "line drawing"
    assert len(m.rooms()) >= 15          # about 25 rooms drawn; it found none before
    assert not report["interior"].open


def proc(*args, cwd=ROOT):
    return subprocess.run([sys.executable, "-m", "kbs", *args], capture_output=True, text=True,
                          cwd=cwd, timeout=120)


def test_build_prints_the_kind_and_style_overrides_it(tmp_path):
    files = generate(layout="T", style="lines", seed=0, door_arcs=False).write(tmp_path, "t")
    db = tmp_path / "kb.db"
    r = proc("build", files["image"], "--annotations", files["annotations"], "--db", str(db), "-q")
    assert r.returncode == 0, r.stderr
    line = [x for x in r.stdout.splitlines() if "read as" in x]
    assert len(line) == 1 and "line drawing" in line[0], r.stdout
    r = proc("build", files["image"], "--annotations", files["annotations"], "--db", str(db), "-q",
             "--style", "occupancy")
    # read as an occupancy map the paper is free: whatever it gives, it says so
    assert "occupancy map" in (r.stdout + r.stderr)


def test_sheet_without_a_building_fails_in_one_line_and_leaves_no_db(tmp_path):
    """A sheet with only a title block and a scale bar (the building missing): never a map of
    the inside of the title block, never an empty knowledge base."""
    img = np.full((600, 900), 255, np.uint8)
    cv2.rectangle(img, (500, 400), (860, 560), 0, 2)           # title block
    cv2.line(img, (500, 480), (860, 480), 0, 2)
    cv2.putText(img, "FLOOR 4", (520, 460), cv2.FONT_HERSHEY_SIMPLEX, 1.2, 0, 2)
    for i in range(5):                                        # scale bar
        cv2.rectangle(img, (40 + 40 * i, 500), (80 + 40 * i, 512), 0, -1 if i % 2 == 0 else 1)
    plan = tmp_path / "sheet.png"
    cv2.imwrite(str(plan), img)
    ann = tmp_path / "sheet.yaml"
    ann.write_text("scale: {m_per_px: 0.05}\n")
    db = tmp_path / "kb.db"
    r = proc("build", str(plan), "--annotations", str(ann), "--db", str(db), "-q")
    assert r.returncode == 2, (r.returncode, r.stdout, r.stderr)
    err = r.stderr.strip().splitlines()
    assert len(err) == 1 and "Traceback" not in r.stderr, r.stderr
    assert "sheet.png" in err[0] and "--style" in err[0], err
    assert not any(os.path.exists(str(db) + x) for x in ("", "-journal", "-wal")), os.listdir(tmp_path)


def test_failed_rebuild_keeps_the_knowledge_base(tmp_path):
    good = generate(layout="T", style="lines", seed=0, door_arcs=False).write(tmp_path, "t")
    db = tmp_path / "kb.db"
    r = proc("build", good["image"], "--annotations", good["annotations"], "--db", str(db), "-q",
             "--name", "p")
    assert r.returncode == 0, r.stderr
    before = db.read_bytes()
    blank = np.full((300, 300), 255, np.uint8)
    cv2.rectangle(blank, (20, 20), (60, 40), 0, 2)
    cv2.imwrite(str(tmp_path / "b.png"), blank)
    r = proc("build", str(tmp_path / "b.png"), "--annotations", good["annotations"], "--db", str(db),
             "-q", "--name", "p")
    assert r.returncode == 2 and "Traceback" not in r.stderr, r.stderr
    assert db.read_bytes() == before


def test_several_buildings_on_one_sheet_are_each_kept():
    """Two buildings drawn side by side: both are found, largest first, and the rooms of
    both are rooms of the map."""
    a = generate(layout="T", style="lines", seed=0, extras=False)
    b = generate(layout="straight", style="lines", seed=0, extras=False)
    h = max(a.image.shape[0], b.image.shape[0])
    pad = lambda im: np.pad(im, ((0, h - im.shape[0]), (0, 0)), constant_values=255)  # noqa: E731
    sheet = np.hstack([pad(a.image), np.full((h, 60), 255, np.uint8), pad(b.image)])
    report: dict = {}
    m = perceive_array(sheet, 0.05, {"scale": {"m_per_px": 0.05}}, report=report)
    areas = report["interior"].buildings_m2
    assert len(areas) == 2 and areas[0] > areas[1], areas
    n_truth = len(a.truth["rooms"]) + len(b.truth["rooms"])
    assert len(m.rooms()) >= math.ceil(0.8 * n_truth), (len(m.rooms()), n_truth)
    # rooms on both sides of the gap between them
    cols = [r.label_px[0] for r in m.rooms()]
    assert min(cols) < a.image.shape[1] < max(cols)


@pytest.mark.parametrize("style,kind", [("blueprint", "filled plan"), ("occupancy", "occupancy map")])
def test_existing_styles_keep_their_kind(style, kind):
    """The two older generated styles are read as before: a drawing with thick walls, and an
    occupancy map (white free, black wall, grey unknown) even without its map YAML."""
    from perception.pipeline import free_space

    p = generate(layout="T", style=style, seed=0, rotation_deg=17.0, noise=0.5)
    info: dict = {}
    free_space(p.image, p.truth["m_per_px"], info=info)
    assert info["kind"].kind == kind, info["kind"].line()


def test_light_on_dark_drawing_is_inverted():
    p = generate(layout="T", style="lines", seed=0)
    report: dict = {}
    m = perceive_array(255 - p.image, 0.05, {"scale": {"m_per_px": 0.05}}, report=report)
    assert report["kind"].polarity == "light on dark", report["kind"].line()
    assert len(m.rooms()) >= math.ceil(0.8 * len(p.truth["rooms"]))


def test_palette_and_cmyk_files_read_as_the_grey_drawing(tmp_path):
    """The same drawing saved as grey PNG, palette PNG and CMYK JPEG: the same rooms."""
    Image = pytest.importorskip("PIL.Image")
    p = generate(layout="T", style="filled", seed=0, extras=False)
    rgb = Image.fromarray(cv2.cvtColor(p.image, cv2.COLOR_BGR2RGB))
    files = {"grey": tmp_path / "g.png", "palette": tmp_path / "p.png", "cmyk": tmp_path / "c.jpg"}
    rgb.convert("L").save(files["grey"])
    rgb.convert("P", palette=Image.ADAPTIVE, colors=32).save(files["palette"])
    rgb.convert("CMYK").save(files["cmyk"], quality=92)
    got = {}
    for k, f in files.items():
        img = read_image(f)
        m = perceive_array(img, 0.05, {"scale": {"m_per_px": 0.05}})
        got[k] = len(m.rooms())
    assert set(got.values()) == {len(p.truth["rooms"])}, got


def test_widest_door_rule_decides_what_is_an_entrance(tmp_path):
    """The 1.6 m entrance gap is an entrance under the default widest door (2.0 m); with a
    rule base whose widest door is 1.0 m it lets the outside in, and the build refuses the
    map that is left rather than store it."""
    import shutil

    from perception.pipeline import free_space

    p = generate(layout="T", style="lines", seed=0)
    info: dict = {}
    free_space(p.image, 0.05, info=info)
    assert len(info["interior"].entrances_px) == 1
    files = p.write(tmp_path, "t")
    rules = tmp_path / "rules"
    shutil.copytree(ROOT / "rules", rules)
    doors = rules / "doors.toml"
    doors.write_text(doors.read_text().replace("widest_door_m = 2.0", "widest_door_m = 1.0"))
    r = proc("build", files["image"], "--annotations", files["annotations"], "--db",
             str(tmp_path / "kb.db"), "-q", "--rules", str(rules))
    assert r.returncode == 2 and "implausible" in r.stderr, (r.returncode, r.stderr)


def _edges_through_drawn_walls(p, m, layout: str, rotation_deg: float) -> list:
    """The edges of map ``m`` (perceived from plan ``p``) that run through a wall of the
    building the generator drew: ``[(edge id, kind)]``."""
    # the same building on the same placement, drawn filled without doors' arcs, furniture
    # or noise: its ink is exactly the walls
    q = generate(layout=layout, style="filled", seed=0, door_arcs=False, furniture=False,
                 rotation_deg=rotation_deg)
    assert q.image.shape[:2] == p.image.shape[:2]
    wall = np.all(q.image == 30, axis=2) & (space_labels(q.truth) == 0)
    wall = cv2.erode(wall.view(np.uint8), np.ones((3, 3), np.uint8)) > 0  # a pixel's rounding
    h, w = wall.shape
    out = []
    for e in m.edges.values():
        pts = np.asarray(e.polyline_px, float)
        t = np.linspace(0, 1, 20)[:, None]
        samples = (np.vstack([a + (b - a) * t for a, b in zip(pts[:-1], pts[1:])])
                   if len(pts) > 1 else pts)
        r = np.clip(np.rint(samples[:, 1]).astype(int), 0, h - 1)
        c = np.clip(np.rint(samples[:, 0]).astype(int), 0, w - 1)
        if wall[r, c].any():
            out.append((e.id, e.kind))
    return out


@pytest.mark.parametrize("name", CASES)
def test_no_edge_crosses_a_drawn_wall(name):
    """No edge of the map (corridor centre lines, the ways into rooms through their doors)
    runs through a wall of the building the generator drew."""
    p, m, _ = case(name)
    _, opts, _ = CASES[name]
    assert _edges_through_drawn_walls(p, m, "T", opts.get("rotation_deg", 0.0)) == []


def _doors_against_truth(p, m) -> tuple[int, int, int, int]:
    """``(doors found, truth doors, found within 0.5 m of a truth door, truth doors with a
    found door within 0.5 m)``."""
    s = p.truth["m_per_px"]
    truth = [d["centre_px"] for d in p.truth["doors"]]
    got = [d.centre_px for d in m.doors.values()]
    near = lambda q, pts: min((math.dist(q, x) for x in pts), default=math.inf) * s <= 0.5  # noqa: E731
    return len(got), len(truth), sum(near(g, truth) for g in got), sum(near(t, got) for t in truth)


@pytest.mark.parametrize("style,layout", [("filled", "T"), ("lines", "T"), ("filled", "loop")])
def test_doorways_are_openings_in_walls_whatever_the_wall_direction(style, layout, monkeypatch):
    """A plan drawn at 4 degrees whose wall-line gaps are searched row by row, as they were
    when the wall direction was read as 1.4 degrees (a staircase's gradients lean towards
    the axes): the cuts that search gives along the walls' faces, a pixel or two beside a
    closed wall, are no doorways (a doorway crosses a wall's line with free space on both
    sides), and no doorway edge crosses a drawn wall (each line is checked pixel by pixel,
    a diagonal squeeze between two wall pixels included). Before: 41 doorways for the 12
    doors of the filled T and 5 doorway edges through walls."""
    import perception.wall_lines as wall_lines

    monkeypatch.setattr(wall_lines, "dominant_angle_deg", lambda free: 0.0)
    p = generate(layout=layout, style=style, seed=0, rotation_deg=4.0)
    s = p.truth["m_per_px"]
    m = perceive_array(p.image, s, {"scale": {"m_per_px": s}})
    n_got, n_truth, tp_got, tp_truth = _doors_against_truth(p, m)
    assert tp_got >= 0.9 * n_got and tp_truth >= 0.9 * n_truth, (n_got, n_truth, tp_got, tp_truth)
    assert _edges_through_drawn_walls(p, m, layout, 4.0) == []


@pytest.mark.parametrize("rotation", [3.0, 5.0, 8.0])
@pytest.mark.parametrize("style", ["filled", "lines"])
def test_rotated_drawings_have_their_doors_and_few_more(style, rotation):
    """Drawn at a few degrees (the wall direction found within 0.1 degree, the wall lines
    searched along it), the filled and line T plans have at least 90 % of the truth's
    doors within 0.5 m and at least 90 % of the doorways found are doors (before: 37-44
    doorways for 12 doors at 3-5 degrees)."""
    p = generate(layout="T", style=style, seed=0, rotation_deg=rotation)
    s = p.truth["m_per_px"]
    m = perceive_array(p.image, s, {"scale": {"m_per_px": s}})
    n_got, n_truth, tp_got, tp_truth = _doors_against_truth(p, m)
    assert tp_got >= 0.9 * n_got and tp_truth >= 0.9 * n_truth, (n_got, n_truth, tp_got, tp_truth)


def test_a_line_across_a_diagonal_wall_crosses_it():
    """A wall drawn at 45 degrees one pixel wide is 8-connected: a line across it can pass
    between two of its pixels without landing on one. The doorway edges' check sees it."""
    from perception.topology.doorways import _through_wall

    free = np.ones((40, 40), bool)
    for i in range(40):
        free[i, i] = False          # the wall: pixels touching at their corners
    assert _through_wall(free, np.array([[30.0, 10.0], [10.0, 30.0]]))
    assert _through_wall(free, np.array([[20.5, 19.5], [19.5, 20.5]]))  # between two pixels
    assert not _through_wall(free, np.array([[30.0, 10.0], [38.0, 2.0]]))  # beside it


@pytest.mark.parametrize("layout", ["office", "loop", "L", "straight", "widths"])
def test_dimension_strip_and_title_cell_are_no_building(layout):
    """A dimension line 1.5 m above a long building encloses a strip of paper with the outer
    wall (its ends narrower than the widest door), and a title block's cell is a framed box
    beside a small building: neither is a second building, nothing outside is free."""
    from perception.pipeline import free_space

    p = generate(layout=layout, style="lines", seed=0)
    info: dict = {}
    free, _, _ = free_space(p.image, 0.05, info=info)
    assert len(info["interior"].buildings_m2) == 1, info["interior"].buildings_m2
    inside = cv2.dilate((space_labels(p.truth) > 0).view(np.uint8), np.ones((9, 9), np.uint8)) > 0
    assert not (free & ~inside).any()


@pytest.mark.parametrize("style", ["lines", "filled"])
def test_building_cut_by_the_image_edge_keeps_its_cut_rooms(style):
    """A sheet that crops the building through two rooms and the corridor: the rooms cut by
    the edge (walls on their other sides) are rooms of the map, the paper around the uncut
    sides is not free, and the one-line kind report says the building is cut."""
    p = generate(layout="T", style=style, seed=0, extras=False)
    inside = space_labels(p.truth)
    # 1 m left of the leftmost rooms' label points: those rooms are cut, open to the edge
    x0 = int(min(r["label_px"][0] for r in p.truth["rooms"]) - 1.0 / 0.05)
    crop = np.ascontiguousarray(p.image[:, x0:])
    report: dict = {}
    m = perceive_array(crop, 0.05, {"scale": {"m_per_px": 0.05}}, report=report)
    assert "cut by the image edge" in report["kind"].line(), report["kind"].line()
    cut = [r for r in p.truth["rooms"]
           if min(q[0] for q in r["polygon_px"]) < x0 and r["label_px"][0] - x0 > 0.5 / 0.05]
    assert len(cut) >= 2
    room_labels = {s.label for s in m.rooms()}
    for r in cut + [r for r in p.truth["rooms"] if min(q[0] for q in r["polygon_px"]) >= x0]:
        c, w = int(round(r["label_px"][0])) - x0, int(round(r["label_px"][1]))
        assert int(m.labels[w, c]) in room_labels, r["id"]
    grown = cv2.dilate((inside[:, x0:] > 0).view(np.uint8), np.ones((9, 9), np.uint8)) > 0
    rows, cols = np.nonzero(m.labels)
    assert np.mean(grown[rows, cols]) > 0.999
