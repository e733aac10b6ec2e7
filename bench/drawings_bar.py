"""Issue 9's bar on the public drawings: ``python -m bench drawings [--only NAME ...]``.

For each public drawing (``../shared/data``: rmf_hotel's hotel_L1..L3 PNGs with their scales,
the whole ``hotel.building.yaml``, mlstruct floor302 and floor848, stage 889_05):

1. **Build.** ``cogmap build`` as a user runs it (a subprocess of the ``cogmap`` beside this
   Python, into a fresh knowledge base under ``bench/results/drawings/``): its exit code,
   whether stderr holds a traceback, its last line when it fails. Two builds at a time.
2. **Rooms.** The rooms visible on the drawing, counted by eye (:data:`VISIBLE`: a point
   inside each, drawing pixels ``(col, row)``), against the knowledge base (``kbs.store``
   public API: ``load_model(labels=True)``): a visible room is *found* when the space under
   its point (the nearest labelled pixel within 0.5 m when the point falls on ink) is of kind
   ``room`` and no other visible room took that space first (two rooms merged into one space
   count once); *reachable* when that room also has a door (``doors``: a door joining it to
   another space) whose node lies on the walkable network: the connected part of the stored
   graph (``edges``) holding the entrances, or when there is none, the most corridor length.
   Share = found and reachable / visible, pass at >= 80 % (issue 9's bar: rooms "each
   reachable from the walkable network through a door").
3. **Walls crossed.** Every stored edge (its ``polyline_px``: corridor centre lines, doorway
   and room edges) and every stored route's walked path (``waypoints_px``, only the waypoints
   on this level for a route between levels) is rasterised 4-connected on the drawing's
   pixel grid and tested against the drawing's wall *core* (:func:`wall_core`): for
   floor302/floor848 the JSON's wall rectangles in metres (mapped to pixels by its scale and
   the ink's offset, as ``bench/wall_score.py`` does), for the hotel the thick dark ink, for
   889_05 its lines. A 4-connected path cannot slip between the pixels of an 8-connected
   wall line, so a path from one side of a wall to the other always shares a pixel with it.
   Each crossing is listed (edge id or route, where, how many pixels, a crop saved to
   ``bench/results/drawings/``).

Run from the project's root with the project's Python (``.venv/bin/python -m bench drawings``).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

from perception.rmf import NOT_DRAWN_TAG

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT.parent / "shared" / "data"
OUT = ROOT / "bench" / "results" / "drawings"
#: issue 9's bar: the share of the visible rooms that must become spaces of kind room
BAR = 0.80
#: how far from a room's hand-placed point its space is looked for when the point is on ink
#: (a printed name, a wall line): half a metre, less than any room's half-width
SNAP_M = 0.5

# ---------------------------------------------------------------------------------------
# Visible rooms, counted by eye on 2026-12-24 from the PNGs (viewed whole and in crops
# zoomed 2-3x with a grid every 50 px): rooms = enclosed spaces with a door or an opening
# (a door leaf, a swing arc or a gap in their wall onto another space); lifts and stairs are
# counted separately, and so are enclosed spaces drawn with no door and no opening
# ("closed": a robot cannot enter them from the drawing, they are listed, not in the bar's
# denominator). The halls and corridors a drawing's rooms open onto are the walkable
# network, not rooms. Points: (col, row) drawing pixels inside the room, clear of its text.
# ---------------------------------------------------------------------------------------

_HOTEL_UPPER = {  # hotel_L2 and hotel_L3 are the same floor (names #L2-xx / #L3-xx)
    "rooms": {
        "01": (172, 138), "02": (320, 140), "03": (172, 222), "04": (322, 226),
        "05": (172, 306), "06": (172, 392), "07": (172, 478), "08": (322, 478),
        "09": (448, 482), "10 Suite": (80, 560), "11": (193, 590), "12": (280, 590),
        "13": (370, 590), "14": (455, 590), "15": (540, 590),
    },
    "closed": {"maintenance": (360, 360)},
    "lifts": 3, "stairs": 1, "shafts": [(295, 290), (345, 290), (295, 380), (548, 465)],
    "what": "15 guest rooms #Lx-01..15 (door leaf and swing each; 10 is the suite); the "
            "maintenance closet beside the lower lift has no door drawn; 3 lift shafts, 1 stair",
}

VISIBLE: dict[str, dict] = {
    "hotel_L1": {
        "rooms": {"Restaurant": (250, 250), "shop": (130, 610), "Lobby": (380, 640)},
        "closed": {"Kitchen": (352, 178), "store": (503, 500), "washroom N": (533, 645),
                   "washroom S": (533, 700), "box beside the lower lift": (362, 437)},
        "lifts": 3, "stairs": 1, "shafts": [(305, 335), (355, 335), (305, 437), (572, 500)],
        "what": "the Restaurant (double door onto the lobby), the shop (double door in its "
                "curved wall) and the Lobby (named on the drawing; the hall with the two "
                "sliding entrance doors, the walkable network runs through it); Kitchen, store, both washrooms and the box beside the lower lift "
                "are drawn closed (no door, no gap); 3 lift shafts, 1 stair",
    },
    "hotel_L2": _HOTEL_UPPER,
    "hotel_L3": _HOTEL_UPPER,
    # structural walls only (the JSON's 80 rectangles are all of its ink): partitions hang
    # from the north wall and a broken corridor wall runs 5 m south of it; the bays that
    # have their four walls, the fourth with gaps (doors), are rooms: 7, x 1880-7250 px
    "floor848": {
        "rooms": {"bay 1880-2600": (2240, 1750), "bay 2600-3300": (2950, 1750),
                  "bay 3300-4130": (3715, 1750), "bay 4130-4870": (4500, 1750),
                  "bay 4870-5700": (5285, 1750), "bay 5700-6530": (6115, 1750),
                  "bay 6530-7250": (6890, 1750)},
        "lifts": 0, "stairs": 0,
        "what": "7 bays along the north wall closed by the broken corridor wall (x 1880-7250 "
                "px); the bays west of 1880 and east of 7250 have no fourth wall and the "
                "south-west wing is one hall with free-standing partitions: not rooms",
    },
    # mlstruct floor302 at 0.0053 m/px (100 px = 0.53 m), placed by eye on 2026-12-24 from
    # crops at 0.36-0.55x with the perceived spaces tinted and a grid every 100 px: 13 flats
    # (DEPTO. 701..713, numbered on the drawing) along one corridor, the lift lobby and the
    # stair in the middle of its south side. A room = a space closed by walls and doors (door
    # leaf, swing arc or a gap no wider than a door) that a person enters to stay: bedrooms,
    # living rooms (each with its open kitchen: no wall between them), bathrooms, the room
    # beside 703's bath; the studios 707, 708, 712 and 713 are one room each (their sleeping
    # area is open to the living room: the partition stops and a dashed line goes on, as
    # docs/rooms.md says; a point in the living part). Not counted: a flat's own hall (its circulation, like the corridor),
    # wardrobes and ducts narrower than 0.6 m (113 px: nobody walks in; the narrowest door
    # leaf, see the door-width note in perception/drawing.py), the two 0.6 m strips by the
    # lifts (S/E, fire doors F60), the stair's vestibule, lifts and stair (said apart).
    "floor302": {
        "rooms": {
            # north of the corridor, west to east
            "703 bedroom W": (450, 2800), "703 bedroom E": (880, 2720), "703 living": (1250, 2700),
            "703 bath": (960, 3080), "703 room by the bath": (300, 3100),
            "704 bedroom": (1950, 2550), "704 bath": (1850, 3030), "704 living": (2450, 2650),
            "705 living": (3000, 2700), "705 bedroom": (3580, 2500), "705 bath": (3600, 3000),
            "706 bedroom": (4100, 2500), "706 bath": (4000, 3050), "706 living": (4600, 2650),
            "707 studio": (5200, 2650), "707 bath": (5800, 3000),
            "708 bath": (6050, 3050), "708 studio": (6800, 2650),
            "709 living": (7300, 2650), "709 bedroom": (7850, 2550), "709 bath": (8000, 3000),
            # 710 holds the east end, both sides of the corridor's end
            "710 living": (8600, 2500), "710 bedroom NE": (8760, 3400),
            "710 bedroom E": (8750, 3900), "710 bath N": (8300, 3650),
            "710 bath S": (8330, 4250), "710 bedroom SE": (8800, 4150),
            # south of the corridor, west to east
            "702 bath": (420, 3740), "702 bedroom W": (400, 4150), "702 bedroom E": (800, 4000),
            "702 living": (1300, 4300),
            "701 bath W": (1950, 3700), "701 bedroom W": (1900, 4400), "701 living": (2400, 4150),
            "701 bath E": (2850, 3800), "701 bedroom E": (2800, 4300),
            "713 studio": (5200, 4300), "713 bath": (5880, 3700),
            "712 bath": (6100, 3800), "712 studio": (6600, 4050),
            "711 living": (7350, 4000), "711 bedroom": (7700, 4000), "711 bath": (7950, 3800),
        },
        "lifts": 3, "stairs": 1,
        "what": "43 rooms in 13 flats (bedrooms, living rooms with their kitchens, 4 studios, "
                "bathrooms, one room beside 703's bath); flats' own halls, wardrobes and ducts under 0.6 m "
                "not counted; 3 lifts, 1 stair",
    },
    # stage 889_05 at 0.05 m/px: walls drawn as the outlines of their (thick, masonry) bodies,
    # one corridor east-west (rows 120-165) and a south wing. Placed on 2026-12-24 from 3x
    # crops with a 10 px grid and a picture of the free components (the hollow bodies apart)
    # and the openings measured as runs of free pixels. A room = a space closed by walls
    # except for openings each no wider than the widest door (rules/doors.toml widest_door_m,
    # 2.0 m = 40 px) and narrower than the space behind: a space opening wider (the NW bay,
    # the big north bay cols 145-415, the NE bay cols 979-1074, the room cols 143-210 rows
    # 175-282 with its 2.65 m east opening, the west vestibule, the hall cols 548-815 with
    # its 2.8 m opening onto the corridor) is a bay of the space it opens on, not counted;
    # a niche as wide as its opening (the E-shaped body's fingers, the 1.2 m passage at col
    # 573) is a recess. The hollow insides of wall outlines (2-3 px) are no spaces. Three
    # rooms sit at the 2.0 m bound (openings of 40 px: north cols 438-477, cols 728-767,
    # south col 620-659).
    "889_05": {
        "rooms": {
            "W (door 1.2 m)": (70, 295), "S 143-247": (190, 320), "S 252-353": (300, 325),
            "S 358-459": (410, 320), "C 397-459": (430, 230), "C 465-539 (door 0.95 m)": (505, 265),
            "N 428-492 (2.0 m)": (460, 60), "N 588-631 (door 1.0 m)": (610, 50),
            "N 638-685": (660, 60), "N 706-795 (2.0 m)": (750, 65),
            "NE 822-858": (842, 60), "NE 885-935": (910, 60),
            "E 829-938": (850, 235), "E 961-1018": (988, 235), "E 1023-1079": (1050, 235),
            "SE hall 822-1083": (950, 320),
            "SW wing 557-615": (586, 400), "SW wing 620-749 (2.0 m)": (690, 405),
        },
        "lifts": 0, "stairs": 0,
        "what": "18 rooms (openings of at most a door, 2.0 m); bays opening wider, recesses "
                "as wide as their opening and the hollow insides of wall outlines not counted",
    },
}

#: drawings whose rooms are not counted, and why (none since 2026-12-24: 889_05 and
#: floor302 have a point per room)
NOT_COUNTED: dict[str, str] = {}

# ---------------------------------------------------------------------------------------
# The cases: how a user builds each drawing, and which plans of the knowledge base show
# which drawing with which wall truth.
# ---------------------------------------------------------------------------------------


@dataclass
class Drawing:
    plan: str            # the plan's name in the knowledge base
    png: Path            # the drawing whose pixels the plan's pixels are
    walls: str           # "json" (mlstruct rectangles), "thick" (thick dark ink), "lines" (ink)
    visible: str         # key of VISIBLE
    json: Path | None = None


@dataclass
class Case:
    name: str
    plan_file: Path
    m_per_px: float | None        # scale annotation (None: the file has its own)
    drawings: list[Drawing] = field(default_factory=list)


def _hotel(lv: str) -> Path:
    return DATA / "rmf_hotel" / f"hotel_{lv}.png"


# scales: look-at-real-plans' for L1, L2 (the YAML's own measurements, 3.4 m between two
# vertices of each level); L3's from its measurement in hotel.building.yaml (vertices 88-89,
# 3.4 m over 61.31 px = 0.05545 m/px, the same as L2's)
CASES = [
    Case("hotel_L1", _hotel("L1"), 0.05568, [Drawing("hotel_L1", _hotel("L1"), "thick", "hotel_L1")]),
    Case("hotel_L2", _hotel("L2"), 0.05545, [Drawing("hotel_L2", _hotel("L2"), "thick", "hotel_L2")]),
    Case("hotel_L3", _hotel("L3"), 0.05545, [Drawing("hotel_L3", _hotel("L3"), "thick", "hotel_L3")]),
    Case("hotel", DATA / "rmf_hotel" / "hotel.building.yaml", None,
         [Drawing(f"hotel_{lv}", _hotel(lv), "thick", f"hotel_{lv}") for lv in ("L1", "L2", "L3")]),
    Case("floor302", DATA / "mlstruct" / "floor302.png", 0.0053066,
         [Drawing("floor302", DATA / "mlstruct" / "floor302.png", "json", "floor302",
                  DATA / "mlstruct" / "floor302.json")]),
    Case("floor848", DATA / "mlstruct" / "floor848.png", 0.0091454,
         [Drawing("floor848", DATA / "mlstruct" / "floor848.png", "json", "floor848",
                  DATA / "mlstruct" / "floor848.json")]),
    Case("889_05", DATA / "stage" / "889_05.png", 0.05,
         [Drawing("889_05", DATA / "stage" / "889_05.png", "lines", "889_05")]),
]

# ---------------------------------------------------------------------------------------
# 1. build
# ---------------------------------------------------------------------------------------


def _cogmap() -> list[str]:
    exe = Path(sys.executable).parent / "cogmap"
    return [str(exe)] if exe.exists() else [sys.executable, "-m", "kbs"]


def build(case: Case) -> dict:
    """Run ``cogmap build`` on the case into a fresh knowledge base; exit code, seconds,
    whether stderr has a traceback, the last stderr line, stdout."""
    OUT.mkdir(parents=True, exist_ok=True)
    db = OUT / f"{case.name}.db"
    for p in OUT.glob(f"{case.name}.db*"):
        p.unlink()
    cmd = _cogmap() + ["build", str(case.plan_file), "--db", f"sqlite:///{db}"]
    if case.m_per_px is not None:
        ann = OUT / f"{case.name}.ann.yaml"
        ann.write_text(f"scale: {{m_per_px: {case.m_per_px}}}\n")
        cmd += ["--annotations", str(ann)]
    t0 = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True, cwd=OUT)
    secs = time.perf_counter() - t0
    err = p.stderr.strip().splitlines()
    return {"cmd": cmd, "rc": p.returncode, "seconds": secs, "db": db,
            "traceback": "Traceback (most recent call last)" in p.stderr,
            "last": err[-1] if err else "", "stdout": p.stdout,
            "read_as": next((ln.strip() for ln in p.stdout.splitlines() if "read as" in ln),
                            p.stdout.strip().splitlines()[0] if p.stdout.strip() else "")}


def _reused(case: Case) -> dict:
    db = OUT / f"{case.name}.db"
    return {"cmd": ["(reused)", str(db)], "rc": 0 if db.exists() else -1, "seconds": 0.0, "db": db,
            "traceback": False, "last": "" if db.exists() else "no knowledge base to reuse",
            "stdout": "", "read_as": "(reused)"}


# ---------------------------------------------------------------------------------------
# 2. rooms
# ---------------------------------------------------------------------------------------


def _space_at(model, pt, m_per_px: float):
    """The space id under drawing pixel ``pt`` = (col, row), or the nearest labelled pixel's
    within :data:`SNAP_M`; None when there is none (the point is in a wall or outside)."""
    import numpy as np

    lab = model.labels
    c, r = int(round(pt[0])), int(round(pt[1]))
    rad = max(1, int(math.ceil(SNAP_M / m_per_px)))
    r0, r1 = max(0, r - rad), min(lab.shape[0], r + rad + 1)
    c0, c1 = max(0, c - rad), min(lab.shape[1], c + rad + 1)
    win = lab[r0:r1, c0:c1]
    rr, cc = np.nonzero(win)
    if rr.size == 0:
        return None
    d = (rr + r0 - r) ** 2 + (cc + c0 - c) ** 2
    k = int(np.argmin(d))
    if d[k] > rad * rad:
        return None
    val = int(win[rr[k], cc[k]])
    return next((s.id for s in model.spaces.values() if s.label == val), None)


def _network(model) -> set[str]:
    """The walkable network's nodes: the connected part of the graph that holds an entrance,
    else the one with the most corridor-edge length."""
    adj: dict[str, set[str]] = {}
    for e in model.edges.values():
        adj.setdefault(e.u, set()).add(e.v)
        adj.setdefault(e.v, set()).add(e.u)
    seen: dict[str, int] = {}
    parts: list[set[str]] = []
    for n in adj:
        if n in seen:
            continue
        part, todo = {n}, [n]
        seen[n] = len(parts)
        while todo:
            for m in adj[todo.pop()]:
                if m not in seen:
                    seen[m] = len(parts)
                    part.add(m)
                    todo.append(m)
        parts.append(part)
    if not parts:
        return set()
    ent = {e.node for e in model.entrances.values() if e.node}
    with_ent = [p for p in parts if p & ent]
    if with_ent:
        return set().union(*with_ent)
    corr = [sum(e.length_m for e in model.edges.values() if e.kind == "corridor" and e.u in p)
            for p in parts]
    return parts[max(range(len(parts)), key=corr.__getitem__)]


def rooms(model, m_per_px: float, vis: dict) -> dict:
    """Visible rooms against the model's spaces (see the module's docstring). A drawing
    counted by number only (``vis["count"]``, no point per room) is scored by number: the
    room spaces reachable through a door, at most the visible count (an upper bound: a room
    space that is no visible room, or half of one, counts too)."""
    net = _network(model)
    if "count" in vis:
        rs = [s for s in model.spaces.values() if s.kind == "room"]
        door_ok = {s for d in model.doors.values() if d.node in net and len(set(d.spaces)) == 2
                   for s in d.spaces}
        reach = sum(1 for s in rs if s.node in net and s.id in door_ok)
        n = vis["count"]
        f = min(len(rs), n)
        return {"visible": n, "found": f, "reachable": min(reach, n), "share": min(reach, n) / n,
                "rows": [], "closed": {}, "room_spaces": len(rs), "extra": [], "by_count": True,
                "doors": len(model.doors), "lifts": vis.get("lifts", 0), "stairs": vis.get("stairs", 0)}
    doors_of: dict[str, list] = {}
    for d in model.doors.values():
        for s in d.spaces:
            doors_of.setdefault(s, []).append(d)
    taken: dict[str, str] = {}
    rows = []
    for name, pt in vis["rooms"].items():
        sid = _space_at(model, pt, m_per_px)
        sp = model.spaces.get(sid) if sid else None
        kind = sp.kind if sp else None
        found = kind == "room" and sid not in taken
        via = [d.id for d in doors_of.get(sid, ()) if d.node in net and len(set(d.spaces)) == 2]
        reach = found and sp.node in net and bool(via)
        why = ("" if found else "no space (wall or outside)" if sp is None
               else f"merged with {taken[sid]} in {sid}" if sid in taken else f"a {kind} ({sid})")
        if found:
            taken[sid] = name
        rows.append({"name": name, "space": sid, "found": found, "reachable": reach,
                     "doors": via, "why": why if not found else ("" if reach else
                                                               "not on the network through a door")})
    closed = {}
    for name, pt in vis.get("closed", {}).items():
        sid = _space_at(model, pt, m_per_px)
        sp = model.spaces.get(sid) if sid else None
        closed[name] = sp.kind if sp else None
    room_spaces = [s for s in model.spaces.values() if s.kind == "room"]
    for pt in vis.get("shafts", ()):  # lifts and stairs: said as such among the extra spaces
        sid = _space_at(model, pt, m_per_px)
        if sid and sid not in taken:
            taken[sid] = "lift/stair"
    for name, pt in vis.get("closed", {}).items():
        sid = _space_at(model, pt, m_per_px)
        if sid and sid not in taken:
            taken[sid] = name
    n = len(rows)
    f = sum(r["found"] for r in rows)
    reach = sum(r["reachable"] for r in rows)
    return {"visible": n, "found": f, "reachable": reach,
            "share": reach / n if n else float("nan"), "rows": rows, "closed": closed,
            "room_spaces": len(room_spaces), "by_count": False,
            "extra": sorted(s.id for s in room_spaces if s.id not in taken),
            "shafts": sorted(s.id for s in room_spaces if taken.get(s.id) == "lift/stair"),
            "doors": len(model.doors), "lifts": vis.get("lifts", 0), "stairs": vis.get("stairs", 0)}


# ---------------------------------------------------------------------------------------
# 3. walls
# ---------------------------------------------------------------------------------------


def wall_core(dr: Drawing, m_per_px: float):
    """The drawing's walls as a bool array of its pixel grid (rows, cols), shrunk to their
    core so that a path touching a wall's face is not a crossing:

    * ``json``: the JSON's wall rectangles (metres, y up) at the JSON's scale, offset so that
      their bounding box sits on the ink's, refined by phase correlation against the ink on a
      0.05 m grid (``bench/wall_score.py`` does the same against the perceived walls), then
      eroded by 0.05 m each side: the alignment's own error, one grid cell (walls are
      0.10-0.25 m thick, so a core remains);
    * ``thick`` (the hotel: walls drawn as solid grey bands 0.2-0.6 m thick, names, door
      leaves, swing arcs, stair treads and lift crosses in strokes of 1-2 px): dark ink
      (grey < 128) opened with a square of 0.12 m (3 px at 0.055 m/px: the strokes go, the
      thinnest partition of 4-5 px stays), then eroded by one pixel (anti-aliased faces);
    * ``lines`` (889_05: every wall is a 1 px outline, no text, no arcs): the dark ink as it
      is; nothing can be eroded, so a path running along a wall within half a pixel touches
      it too (the crops tell those apart).
    """
    import cv2
    import numpy as np

    from perception.drawing import drawing_gray
    from perception.loading import read_image

    img = read_image(dr.png)
    gray = drawing_gray(img)
    ink = gray < 128
    if dr.walls == "lines":
        return ink, gray
    if dr.walls == "thick":
        k = max(3, int(round(0.12 / m_per_px)) | 1)
        op = cv2.morphologyEx(ink.view(np.uint8), cv2.MORPH_OPEN, np.ones((k, k), np.uint8))
        return cv2.erode(op, np.ones((3, 3), np.uint8)) > 0, gray
    from bench.wall_score import _poly_mask

    doc = json.loads(dr.json.read_text())
    s = float(next(iter(doc["floor"].values()))["scale"])  # px per metre
    rects = [(r["x"], r["y"]) for r in doc["rect"].values()]
    xs = [x for r in rects for x in r[0]]
    ys = [y for r in rects for y in r[1]]
    r_, c_ = np.nonzero(ink)
    off = (c_.min() - min(xs) * s, r_.min() + max(ys) * s)
    f = max(1, int(math.floor(0.05 * s + 1e-6)))
    small = ink[::f, ::f].astype(np.float32)
    t_small = _poly_mask(small.shape, rects, s / f, (off[0] / f, off[1] / f)).astype(np.float32)
    (dx, dy), _ = cv2.phaseCorrelate(t_small, small)
    if math.hypot(dx, dy) * f / s < 2.0:  # at most 2 m off
        off = (off[0] + dx * f, off[1] + dy * f)
    truth = _poly_mask(ink.shape, rects, s, off)
    e = 2 * int(round(0.05 * s)) + 1
    return cv2.erode(truth.view(np.uint8), np.ones((e, e), np.uint8)) > 0, gray


def _path_pixels(pts) -> list[tuple[int, int]]:
    """The pixels (col, row) a polyline ``pts`` ((col, row) pixels) passes, in walking
    order, 4-connected: a diagonal step gets both pixels beside it (a path cannot slip
    between the two pixels of a diagonal wall line)."""
    out: list[tuple[int, int]] = []
    for (x0, y0), (x1, y1) in zip(pts, pts[1:]):
        n = max(1, int(math.ceil(2 * max(abs(x1 - x0), abs(y1 - y0)))))
        for i in range(n + 1):
            t = i / n
            p = (int(round(x0 + t * (x1 - x0))), int(round(y0 + t * (y1 - y0))))
            if out and p == out[-1]:
                continue
            if out and p[0] != out[-1][0] and p[1] != out[-1][1]:
                out.append((p[0], out[-1][1]))
                out.append((out[-2][0], p[1]))
            out.append(p)
    return out


#: radius of the neighbourhood in which a contact is judged (the bundled robot radius): a
#: path that meets the wall core and comes out on a side it can reach from where it went in
#: without crossing the core within this radius has cut a corner or run along a face (a
#: graze); one whose two sides are apart there has crossed a wall
SIDE_M = 0.25


def _contacts(core, pts, m_per_px: float) -> list[dict]:
    """Each run of the path on the wall core: where it starts (col, row), how many pixels,
    and whether it is a crossing (the path's pixels just before and after the run are not
    joined by non-wall pixels within :data:`SIDE_M` of the run) or a graze."""
    import cv2
    import numpy as np

    seq = _path_pixels(list(pts))
    h, w = core.shape
    seq = [(c, r) for c, r in seq if 0 <= c < w and 0 <= r < h]
    if not seq:
        return []
    on = [bool(core[r, c]) for c, r in seq]
    runs, i = [], 0
    while i < len(seq):
        if not on[i]:
            i += 1
            continue
        j = i
        while j + 1 < len(seq) and on[j + 1]:
            j += 1
        runs.append((i, j))
        i = j + 1
    out = []
    rad = max(2, int(math.ceil(SIDE_M / m_per_px)))
    for i, j in runs:
        run = np.array(seq[i:j + 1])
        before = seq[i - 1] if i > 0 else None
        after = seq[j + 1] if j + 1 < len(seq) else None
        crossing = False
        if before is not None and after is not None:
            c0, r0 = max(0, int(run[:, 0].min()) - rad), max(0, int(run[:, 1].min()) - rad)
            c1, r1 = min(w, int(run[:, 0].max()) + rad + 1), min(h, int(run[:, 1].max()) + rad + 1)
            free = (~core[r0:r1, c0:c1]).view(np.uint8)
            _, lab = cv2.connectedComponents(free, connectivity=4)
            crossing = lab[before[1] - r0, before[0] - c0] != lab[after[1] - r0, after[0] - c0]
        out.append({"at": seq[i], "px": j - i + 1, "crossing": bool(crossing),
                    "run": [seq[k] for k in range(i, j + 1)]})
    return out


def _crop(gray, core, pts, at, m_per_px: float, path: Path) -> None:
    """A picture of one crossing: 3 m either side of ``at``, the wall core tinted blue, the
    path red, the first hit yellow; upscaled to at least 360 px."""
    import cv2
    import numpy as np

    half = max(20, int(3.0 / m_per_px))
    h, w = gray.shape
    c0, r0 = max(0, at[0] - half), max(0, at[1] - half)
    c1, r1 = min(w, at[0] + half), min(h, at[1] + half)
    g = cv2.cvtColor(gray[r0:r1, c0:c1], cv2.COLOR_GRAY2BGR)
    m = core[r0:r1, c0:c1]
    g[m] = (0.5 * g[m] + 0.5 * np.array([255, 120, 0])).astype(np.uint8)
    sc = max(1.0, 360 / max(1, max(g.shape[:2])))
    g = cv2.resize(g, None, fx=sc, fy=sc, interpolation=cv2.INTER_NEAREST)
    q = np.rint((np.asarray(pts, float) - (c0, r0)) * sc).astype(np.int32).reshape(-1, 1, 2)
    cv2.polylines(g, [q], False, (0, 0, 255), max(1, int(sc / 2)), cv2.LINE_AA)
    cv2.circle(g, (int((at[0] - c0) * sc), int((at[1] - r0) * sc)), max(4, int(sc)), (0, 220, 255), 2)
    cv2.imwrite(str(path), g)


def _fname(key: str) -> str:
    return "".join(ch if ch.isalnum() or ch in "-_" else "_" for ch in key.replace("->", "-"))


def walls(st, info, dr: Drawing, max_crops: int = 30) -> dict:
    """Stored edges and routes of plan ``info`` against the drawing's wall core."""
    model = st.load_model(info, labels=True)
    m_per_px = info.scale.m_per_px
    core, gray = wall_core(dr, m_per_px)
    if core.shape != tuple(info.shape):
        return {"error": f"plan is {info.shape}, drawing {core.shape}: not on its pixel grid"}
    bad_e, bad_r = [], []
    for e in model.edges.values():
        cs = _contacts(core, e.polyline_px, m_per_px)
        if cs:
            bad_e.append((e.id, e.kind, cs, e.polyline_px))
    routes = st.routes(info, info.rules_hash)
    for r in routes:
        pts = r.waypoints_px
        if r.waypoint_levels:
            pts = [p for p, lv in zip(pts, r.waypoint_levels) if lv in (None, info.level)]
        cs = _contacts(core, pts, m_per_px)
        if cs:
            bad_r.append((f"{r.origin}->{r.target}", "route", cs, pts))
    # a crossing within a stored door's half-width (+ 0.3 m) of its centre is where the
    # knowledge base has a door and the drawing a wall (a source such as a building YAML
    # that declares a door the drawing does not show); one within 1.5 m of a lift node is a
    # lift's door in a shaft drawn closed
    doors = [(d.centre_px, (d.width_m / 2 + 0.3) / m_per_px, d) for d in model.doors.values()]
    lifts = [n for n in model.nodes.values() if n.kind == "lift"]
    for _, _, cs, _ in bad_e + bad_r:
        for c in cs:
            if not c["crossing"]:
                continue
            at = c["at"]
            lab = model.labels
            # perception's own free space there: free all along the crossing (the wall was
            # not perceived) or not (the edge's geometry left the free space)
            c["free"] = ("in the stored free space" if lab is not None and all(lab[r, q] > 0 for q, r in c["run"])
                         else "off the stored free space")
            door = next((d for p, r, d in doors if math.dist(at, p) <= r), None)
            lift = next((n for n in lifts if math.dist(at, n.px) <= 1.5 / m_per_px), None)
            # a door the source declares where the drawing draws wall (a building YAML's
            # door tagged NOT_DRAWN_TAG by perception.rmf, or a YAML lift's cabin door in a
            # shaft drawn closed) is a door, not a wall crossed: said apart (policy in
            # docs/plan-formats.md, "When the YAML and the drawing disagree")
            if door is not None and NOT_DRAWN_TAG in door.tags:
                c["where"] = f"at declared door {door.name or door.id}, not drawn"
                c["declared"] = door.name or door.id
            elif door is not None:
                c["where"] = "at a stored door"
            elif lift is not None:
                c["where"] = f"at lift {lift.name or lift.id}'s declared door, not drawn"
                c["declared"] = f"lift {lift.name or lift.id}"
            else:
                c["where"] = "through a wall"
    crops = 0
    for key, kind, cs, pts in bad_e + bad_r:
        c = next((c for c in cs if _crosses(c)), None)
        if c is not None and crops < max_crops:
            crops += 1
            _crop(gray, core, pts, c["at"], m_per_px, OUT / f"{dr.plan}_{_fname(key)}.png")
    return {"edges": len(model.edges), "routes": len(routes), "edges_touching": bad_e,
            "routes_touching": bad_r, "wall_px": int(core.sum()),
            "edges_crossing": [x for x in bad_e if any(_crosses(c) for c in x[2])],
            "routes_crossing": [x for x in bad_r if any(_crosses(c) for c in x[2])],
            "edges_declared": [x for x in bad_e if _declared_only(x[2])],
            "routes_declared": [x for x in bad_r if _declared_only(x[2])]}


def _crosses(c: dict) -> bool:
    """A contact that crosses a wall line of the drawing where no declared door is."""
    return c["crossing"] and not c.get("declared")


def _declared_only(cs: list[dict]) -> bool:
    """The path passes declared doors the drawing does not show, and crosses no wall."""
    return any(c["crossing"] and c.get("declared") for c in cs) and not any(_crosses(c) for c in cs)


# ---------------------------------------------------------------------------------------
# the report
# ---------------------------------------------------------------------------------------


def evaluate(case: Case, b: dict) -> list[dict]:
    from kbs.store import Store

    out = []
    if b["rc"] != 0 or not b["db"].exists():
        return [{"plan": d.plan, "build": b} for d in case.drawings]
    st = Store(str(b["db"]), create=False)
    plans = {p.name: p for p in st.plans()}
    for dr in case.drawings:
        info = plans.get(dr.plan)
        row = {"plan": dr.plan, "case": case.name, "build": b, "walls_mode": dr.walls}
        if info is None:
            row["error"] = f"no plan {dr.plan} in the knowledge base ({', '.join(plans)})"
            out.append(row)
            continue
        model = st.load_model(info, labels=True)
        row["empty"] = not model.spaces or not model.edges
        if dr.visible in VISIBLE:
            row["rooms"] = rooms(model, info.scale.m_per_px, VISIBLE[dr.visible])
        row["walls"] = walls(st, info, dr)
        out.append(row)
    return out


def _print(rows: list[dict]) -> None:
    print("\n| drawing | build | rc | traceback | s | rooms found / visible | of them reachable through a door "
          "| share | bar 80 % | room spaces (other: pieces, recesses) | doors | closed rooms "
          "found as rooms | edges crossing a wall / edges (grazing only) | routes crossing / routes (grazing only) |")
    print("|" + "---|" * 14)
    for r in rows:
        b = r["build"]
        head = f"| {r['plan']} | {r.get('case', '')} | {b['rc']} | {'yes' if b['traceback'] else 'no'} | {b['seconds']:.0f} "
        if b["rc"] != 0 or "error" in r:
            print(head + f"| {r.get('error', b['last'])} |" + " |" * 9)
            continue
        ro, w = r.get("rooms"), r["walls"]
        if ro:
            closed = sum(1 for k in ro["closed"].values() if k == "room")
            rtxt = (f"| {ro['found']} / {ro['visible']} | {ro['reachable']} / {ro['visible']} "
                    f"| {100 * ro['share']:.0f} % | {'pass' if ro['share'] >= BAR else 'FAIL'} "
                    f"| {ro['room_spaces']} ({'by count' if ro['by_count'] else len(ro['extra'])}) | {ro['doors']} | {closed} / {len(ro['closed'])} ")
        else:
            rtxt = f"| not counted{' (see below)' if r['plan'] in NOT_COUNTED else ''} | | | | | | "
        if "error" in w:
            print(head + rtxt + f"| {w['error']} | |")
        else:
            ge = len(w["edges_touching"]) - len(w["edges_crossing"])
            gr = len(w["routes_touching"]) - len(w["routes_crossing"])
            ge -= len(w["edges_declared"])
            gr -= len(w["routes_declared"])
            de = f", {len(w['edges_declared'])} at declared doors" if w["edges_declared"] else ""
            dr = f", {len(w['routes_declared'])} at declared doors" if w["routes_declared"] else ""
            print(head + rtxt + f"| {len(w['edges_crossing'])} / {w['edges']} ({ge}{de}) | "
                  f"{len(w['routes_crossing'])} / {w['routes']} ({gr}{dr}) |")
    for r in rows:
        ro, w = r.get("rooms"), r.get("walls")
        b = r["build"]
        print(f"\n{r['plan']} ({r.get('case', '')}): {b['read_as'] or b['last']}")
        if r["plan"] in NOT_COUNTED:
            print(f"  rooms not counted: {NOT_COUNTED[r['plan']]}")
        if r.get("empty"):
            print("  EMPTY MAP (no space or no edge)")
        if ro:
            miss = [f"{x['name']} ({x['why']})" for x in ro["rows"] if not x["found"] or not x["reachable"]]
            if miss:
                print("  rooms missed or unreachable: " + "; ".join(miss))
            print("  closed rooms (no door drawn): " + ", ".join(f"{k}: {v}" for k, v in ro["closed"].items()))
            if ro.get("shafts"):
                print(f"  room spaces on a lift or stair: {', '.join(ro['shafts'])}")
            if ro["extra"]:
                print(f"  room spaces that are no visible room, lift, stair or closed room (pieces, "
                      f"door recesses): {', '.join(ro['extra'])}")
        if w and "error" not in w:
            dec = w["edges_declared"] + w["routes_declared"]
            if dec:
                by: dict[str, int] = {}
                for _, _, cs, _ in dec:
                    for name in {c["declared"] for c in cs if c["crossing"] and c.get("declared")}:
                        by[name] = by.get(name, 0) + 1
                print(f"  through doors the source declares and the drawing does not show (no wall "
                      f"crossed): {len(w['edges_declared'])} edges, {len(w['routes_declared'])} routes; "
                      + ", ".join(f"{k}: {v}" for k, v in sorted(by.items())))
            for key, kind, cs, _ in w["edges_crossing"] + w["routes_crossing"]:
                xs = [c for c in cs if _crosses(c)]
                print(f"  crosses a wall: {kind} {key}: {len(xs)} time(s), at px "
                      + ", ".join(f"{c['at'][0]},{c['at'][1]} ({c['px']} px, {c['where']}, {c['free']})" for c in xs)
                      + f" -> bench/results/drawings/{r['plan']}_{_fname(key)}.png")
            gz = [(k, c) for k, _, cs, _ in w["edges_touching"] + w["routes_touching"] for c in cs
                  if not c["crossing"]]
            if gz:
                print(f"  grazes (a corner cut or a face touched, not crossed): {len(gz)}, at most "
                      f"{max(c['px'] for _, c in gz)} px; e.g. " + ", ".join(
                          f"{k} at {c['at'][0]},{c['at'][1]}" for k, c in gz[:4]))


def run(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(prog="python -m bench drawings", description=__doc__.split("\n\n")[0])
    ap.add_argument("--only", nargs="*", help="case names (default: all): " + ", ".join(c.name for c in CASES))
    ap.add_argument("--jobs", type=int, default=2, help="builds at a time (default 2)")
    ap.add_argument("--json", help="also write the figures as JSON to this file")
    ap.add_argument("--no-ocr", action="store_true",
                    help="build without the OCR engine (printed names not read), as where tesseract is missing")
    ap.add_argument("--reuse", action="store_true",
                    help="evaluate the knowledge bases of the last run again, without building")
    args = ap.parse_args(argv)
    cases = [c for c in CASES if not args.only or c.name in args.only]
    missing = [c.name for c in cases if not c.plan_file.exists()]
    if missing:
        print(f"not present in {DATA}: {', '.join(missing)}", file=sys.stderr)
        cases = [c for c in cases if c.plan_file.exists()]
    OUT.mkdir(parents=True, exist_ok=True)
    for old in OUT.glob("*.png"):
        old.unlink()
    if args.no_ocr:
        # a PATH without tesseract: perception.text finds no OCR engine, as on a machine
        # without it (the build's own Python is called by its absolute path)
        nobin = OUT / "no-ocr-bin"
        nobin.mkdir(exist_ok=True)
        os.environ["PATH"] = str(nobin)
        os.environ.pop("COGMAP_TESSERACT", None)
    import shutil

    ocr = shutil.which("tesseract")
    if ocr:
        v = subprocess.run([ocr, "--version"], capture_output=True, text=True)
        ocr = f"{ocr} ({(v.stdout or v.stderr).splitlines()[0].strip()})"
    print(f"OCR engine for printed names: {ocr or 'none (names are not read)'}")
    t0 = time.perf_counter()
    # the slowest first, so that two lanes finish together
    order = sorted(cases, key=lambda c: -os.path.getsize(c.plan_file))
    with ThreadPoolExecutor(max(1, args.jobs)) as ex:
        builds = dict(zip([c.name for c in order], ex.map(_reused if args.reuse else build, order)))
    t1 = time.perf_counter()
    rows = [r for c in cases for r in evaluate(c, builds[c.name])]
    t2 = time.perf_counter()
    for c in cases:
        b = builds[c.name]
        print(f"{c.name}: {' '.join(b['cmd'][1:])} -> exit {b['rc']} in {b['seconds']:.1f} s"
              + (" (TRACEBACK)" if b["traceback"] else "") + (f": {b['last']}" if b["rc"] else ""))
    _print(rows)
    print(f"\nbuilds {t1 - t0:.0f} s ({args.jobs} at a time), evaluation {t2 - t1:.0f} s")
    if args.json:
        def _clean(r):
            r = dict(r)
            r["build"] = {k: (str(v) if isinstance(v, Path) else v) for k, v in r["build"].items()}
            if "walls" in r and "edges_crossing" in r["walls"]:
                r["walls"] = dict(r["walls"])
                for k in ("edges_crossing", "routes_crossing", "edges_touching", "routes_touching",
                          "edges_declared", "routes_declared"):
                    r["walls"][k] = [(x[0], x[1], [{q: v for q, v in c.items() if q != "run"} for c in x[2]])
                                     for x in r["walls"][k]]
            return r
        Path(args.json).write_text(json.dumps([_clean(r) for r in rows], indent=1, default=str))
    bad = any(r["build"]["traceback"] for r in rows)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(run(sys.argv[1:]))
