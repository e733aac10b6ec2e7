"""When an Open-RMF building YAML and its level's drawing disagree on a door (issue 9: the
hotel's L1 kitchen and store doors are declared in the YAML where the drawing draws closed
wall): a declared door is a real door, kept; the drawing's opening places it when it lies
within a door width; a door the drawing shows closed is tagged ``not drawn`` and the build
says so in one line; docs/plan-formats.md, "When the YAML and the drawing disagree".

The generated building has known truth, at 0.05 m/px: a corridor 20 m x 2 m with three
rooms north of it, each behind one door in the corridor's north wall. The drawing (walls
0.2 m thick, dark grey on white) draws the west door where the YAML declares it, the middle
door not at all (closed wall), and the east door 1.2 m east of where the YAML declares it
(drawn slightly off: within its own width, 1.6 m). Two YAMLs over the same drawing: one with
floors and walls (the YAML's geometry is the plan), one with neither (the drawing is what is
perceived, the YAML's doors are notes on it).
"""

from __future__ import annotations

import math
import re
import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest
import yaml

from perception.rmf import (NOT_DRAWN_TAG, door_on_drawing, drawn_walls, read_building)

M = 0.05                       # metres per pixel
PAD_M = 1.0                    # the canvas' margin
WALL_M = 0.2                   # drawn wall thickness
# the doors: name -> (declared x0, x1 on the wall y = 4 m, drawn x0, x1 or None)
DOORS = {"west_door": (3.0, 4.0, 3.0, 4.0),
         "mid_door": (10.2, 11.8, None, None),
         "east_door": (16.2, 17.8, 17.4, 19.0)}
ROOMS = {"west": (1.0, 8.0), "mid": (8.0, 14.0), "east": (14.0, 21.0)}   # x extents, y 0..4


def px(x_m: float, y_m: float) -> tuple[float, float]:
    return ((x_m + PAD_M) / M, (y_m + PAD_M) / M)


def _drawing(path: Path, thin: bool = False) -> None:
    """The drawing: the outline 1..21 x 0..6 m, the corridor's north wall y = 4 with the
    drawn door gaps, the rooms' party walls at x = 8 and 14. ``thin``: walls of 1 px."""
    rows, cols = int(round((6 + 2 * PAD_M) / M)), int(round((22 + 2 * PAD_M) / M))
    img = np.full((rows, cols), 255, np.uint8)
    t = 1 if thin else max(1, int(round(WALL_M / M)))

    def wall(a, b):
        cv2.line(img, tuple(int(round(v)) for v in px(*a)), tuple(int(round(v)) for v in px(*b)), 100, t)

    for a, b in [((1, 0), (21, 0)), ((21, 0), (21, 6)), ((21, 6), (1, 6)), ((1, 6), (1, 0)),
                 ((8, 0), (8, 4)), ((14, 0), (14, 4))]:
        wall(a, b)
    cuts = sorted((d[2], d[3]) for d in DOORS.values() if d[2] is not None)
    x = 1.0
    for x0, x1 in cuts:
        wall((x, 4), (x0, 4))
        x = x1
    wall((x, 4), (21, 4))
    cv2.imwrite(str(path), img)


def _building(folder: Path, *, geometry: bool, thin: bool = False) -> Path:
    """The YAML over the drawing: doors as declared in :data:`DOORS`, a place in each room
    and one in the corridor; with ``geometry`` a floor over the whole and the walls
    (traffic-editor style: the north wall stops at each declared door)."""
    _drawing(folder / "level.png", thin)
    verts: list[list] = []

    def v(x, y, name=""):
        verts.append(list(px(x, y)) + [0, name])
        return len(verts) - 1

    doors = []
    for name, (x0, x1, _, _) in DOORS.items():
        doors.append([v(x0, 4), v(x1, 4), {"name": [1, name], "type": [1, "hinged"]}])
    for room, (x0, x1) in ROOMS.items():
        v((x0 + x1) / 2, 2.0, f"{room}_place")
    v(2.0, 5.0, "corridor_place")
    m0, m1 = v(1, 7), v(11, 7)
    lv = {"elevation": 0.0, "drawing": {"filename": "level.png"}, "vertices": verts,
          "doors": doors, "measurements": [[m0, m1, {"distance": [3, 10.0]}]]}
    if geometry:
        c = [v(1, 0), v(21, 0), v(21, 6), v(1, 6)]
        lv["floors"] = [{"vertices": c}]
        walls = [[c[0], c[1], {}], [c[1], c[2], {}], [c[2], c[3], {}], [c[3], c[0], {}],
                 [v(8, 0), v(8, 4), {}], [v(14, 0), v(14, 4), {}]]
        x = v(1, 4)
        for name, (x0, x1, _, _) in sorted(DOORS.items(), key=lambda kv: kv[1][0]):
            walls.append([x, v(x0, 4), {}])
            x = v(x1, 4)
        walls.append([x, v(21, 4), {}])
        lv["walls"] = walls
    path = folder / "drawn.building.yaml"
    path.write_text(yaml.safe_dump({"name": "drawn", "coordinate_system": "reference_image",
                                    "levels": {"L1": lv}}), encoding="utf-8")
    return path


def _model(path: Path):
    from perception.pipeline import perceive_level

    b = read_building(path)
    return perceive_level(b, "L1")


def _space_at(model, x_m: float, y_m: float) -> str | None:
    c, r = (int(round(q)) for q in px(x_m, y_m))
    lab = int(model.labels[r, c])
    return next((s.id for s in model.spaces.values() if s.label == lab), None) if lab else None


def _door(model, name: str):
    got = [d for d in model.doors.values() if d.name == name]
    assert len(got) == 1, f"doors named {name}: {[d.name for d in model.doors.values()]}"
    return got[0]


# ------------------------------------------------------------------------ the pure judge

@pytest.fixture(scope="module")
def walls(tmp_path_factory):
    folder = tmp_path_factory.mktemp("judge")
    _drawing(folder / "d.png")
    return drawn_walls(cv2.imread(str(folder / "d.png"), cv2.IMREAD_GRAYSCALE), M)


def _judge(walls, name: str):
    x0, x1, _, _ = DOORS[name]
    return door_on_drawing(walls, px(x0, 4), px(x1, 4), M, name)


def test_a_door_drawn_where_declared_is_drawn(walls):
    k = _judge(walls, "west_door")
    assert k.status == "drawn" and k.shift_m < 0.25


def test_a_door_drawn_off_its_declared_place_is_found_there(walls):
    k = _judge(walls, "east_door")
    assert k.status == "offset"
    assert k.shift_m == pytest.approx(1.2, abs=0.1)
    assert k.drawn_px[0] * M - PAD_M == pytest.approx(18.2, abs=0.1)


def test_a_door_the_drawing_shows_closed_is_not_drawn(walls):
    k = _judge(walls, "mid_door")
    assert k.status == "not drawn" and k.closed_share > 0.9


def test_a_sliding_door_drawn_shut_between_its_pockets_is_drawn(walls):
    """Leaves as thick as the wall across the opening, the wall broken beside both ends."""
    w = walls.copy()
    r = int(round(px(0, 4)[1]))
    t = int(round(WALL_M / M))
    c0, c1 = (int(round(px(x, 4)[0])) for x in (10.2, 11.8))
    w[r - t:r + t + 1, c0 - 16:c1 + 16] = False          # the pockets: 0.8 m each side open
    w[r - 2:r + 2, c0:c1] = True                         # the leaves, shut
    k = door_on_drawing(w, px(10.2, 4), px(11.8, 4), M, "slide")
    assert k.status == "drawn shut"


def test_a_drawing_of_thin_lines_is_not_judged(tmp_path):
    """Walls of 1 px cannot be told from door leaves and arcs: nothing is claimed."""
    _drawing(tmp_path / "t.png", thin=True)
    w = drawn_walls(cv2.imread(str(tmp_path / "t.png"), cv2.IMREAD_GRAYSCALE), M)
    assert {door_on_drawing(w, px(x0, 4), px(x1, 4), M).status
            for x0, x1, _, _ in DOORS.values()} == {"unknown"}


# ------------------------------------------------------------------------ whole builds

@pytest.fixture(scope="module")
def geometry_model(tmp_path_factory):
    return _model(_building(tmp_path_factory.mktemp("geom"), geometry=True))


@pytest.fixture(scope="module")
def drawing_model(tmp_path_factory):
    return _model(_building(tmp_path_factory.mktemp("draw"), geometry=False))


@pytest.mark.parametrize("which", ["geometry", "drawing"])
def test_the_declared_door_the_drawing_shows_closed_is_kept_and_tagged(which, geometry_model,
                                                                          drawing_model):
    model = geometry_model if which == "geometry" else drawing_model
    d = _door(model, "mid_door")
    assert NOT_DRAWN_TAG in d.tags
    # it is the door between the corridor and the middle room, where the YAML declares it
    room, corridor = _space_at(model, 11.0, 2.0), _space_at(model, 11.0, 5.0)
    assert set(d.spaces) == {room, corridor}
    assert abs(d.centre_px[0] * M - PAD_M - 11.0) < 0.3
    # the doors the drawing shows are not tagged
    for name in ("west_door", "east_door"):
        assert NOT_DRAWN_TAG not in _door(model, name).tags


def test_a_door_drawn_off_its_place_is_where_the_drawing_opens(drawing_model):
    """The drawing is perceived: its opening 1.2 m east of the declared door is that door
    (named after it, not an unnamed doorway beside a lost name)."""
    d = _door(drawing_model, "east_door")
    assert abs(d.centre_px[0] * M - PAD_M - 18.2) < 0.3
    assert set(d.spaces) == {_space_at(drawing_model, 18.0, 2.0), _space_at(drawing_model, 18.0, 5.0)}


def test_with_the_yamls_geometry_the_door_stays_where_its_walls_open(geometry_model):
    d = _door(geometry_model, "east_door")
    assert abs(d.centre_px[0] * M - PAD_M - 17.0) < 0.3


def test_the_build_says_which_door_the_drawing_shows_closed(tmp_path):
    path = _building(tmp_path, geometry=True)
    r = subprocess.run([sys.executable, "-m", "kbs", "build", str(path), "--db",
                        f"sqlite:///{tmp_path / 'kb.db'}"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    lines = [ln for ln in r.stderr.splitlines() if ln.startswith("note: level L1: door")]
    assert len(lines) == 2, r.stderr
    closed = [ln for ln in lines if "mid_door" in ln]
    assert len(closed) == 1 and "closed wall" in closed[0] and NOT_DRAWN_TAG in closed[0]
    off = [ln for ln in lines if "east_door" in ln]
    assert len(off) == 1
    shift = re.search(r"drawn (\d+\.\d+) m along its wall", off[0])
    assert shift and abs(float(shift.group(1)) - 1.2) < 0.1, off[0]
    assert not any("west_door" in ln for ln in lines)
    # the stored door keeps its tag: answers and `why` read it from the knowledge base
    from kbs.store import Store

    st = Store(str(tmp_path / "kb.db"), create=False)
    m = st.load_model(st.plans()[0])
    assert [d.name for d in m.doors.values() if NOT_DRAWN_TAG in d.tags] == ["mid_door"]
    assert math.isfinite(m.scale.m_per_px)
