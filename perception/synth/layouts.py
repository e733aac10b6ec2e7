"""Layouts: functions that build an abstract :class:`~perception.synth.building.Building`.

All lengths in metres, building coordinates (u right, v down, see ``building.py``). Each
layout takes the options of :func:`perception.synth.generate` and a seeded
``numpy.random.Generator``; randomness only jitters room widths, door positions along
their rooms and door hinge sides, so the topology (and the route answers) of a layout is
the same for every seed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from perception.errors import PlanError
from perception.synth.building import (Building, Corridor, Door, Entrance, Room, Vec, add,
                                       right_normal, sub, unit)


@dataclass
class Opts:
    corridor_width_m: float = 2.0
    door_width_m: float = 0.9
    wall_m: float = 0.2
    room_depth_m: float = 5.0
    room_width_m: float = 4.0
    rooms_per_side: int | None = None
    n_rooms: int | None = None
    oblique_deg: float = 30.0


class _Builder:
    """Collects corridors, rooms and doors, numbering them C1.., R1.., D1.. in creation order."""

    def __init__(self, o: Opts, rng):
        self.o, self.rng = o, rng
        self.b = Building(corridors=[], wall=o.wall_m)

    def corridor(self, name: str, points: list[Vec], width: float | None = None) -> Corridor:
        c = Corridor(f"C{len(self.b.corridors) + 1}", name, [(float(x), float(y)) for x, y in points],
                     float(width if width is not None else self.o.corridor_width_m))
        self.b.corridors.append(c)
        return c

    def entrance(self, c: Corridor, end: int, name: str = "entrance") -> Entrance:
        e = Entrance(f"E{len(self.b.entrances) + 1}", name, c.id, end,
                     min(c.width, max(self.o.door_width_m, 1.6)))
        self.b.entrances.append(e)
        return e

    def rooms(self, c: Corridor, seg: int, side: str, s0: float, s1: float,
              names: list[str] | int, depth: float | None = None,
              openings: list[float] | None = None) -> list[Room]:
        """Rooms in a row beside segment ``seg`` of corridor ``c``, on ``side`` ("left"/"right"
        for someone walking the segment in point order), spanning ``s0..s1`` metres along it
        from the segment's first point, one door each into the corridor. ``names`` may be a
        count: then the rooms are named later (see :func:`_number`). ``openings``: the clear
        width of each room's opening in metres instead of a door (no leaf; tagged
        "opening"), centred on the room, cycled when shorter than the row; an opening of 0
        or less is the room's whole width but for 0.4 m of wall at each end."""
        o, t = self.o, self.o.wall_m
        depth = depth or o.room_depth_m
        a, b = c.segment(seg)
        d = unit(sub(b, a))
        n = right_normal(d) if side == "right" else (d[1], -d[0])
        count = names if isinstance(names, int) else len(names)
        if count <= 0:
            return []
        usable = (s1 - s0) - (count - 1) * t
        weights = [1.0 + self.rng.uniform(-0.15, 0.15) for _ in range(count)]
        widths = [usable * w / sum(weights) for w in weights]
        dw = o.door_width_m
        if openings:
            return self._open_rooms(c, a, d, n, s0, widths, names, depth, openings)
        if min(widths) < dw + 0.8:
            raise PlanError(None, f"rooms {min(widths):.2f} m wide cannot hold a {dw} m door",
                            "use fewer rooms per side or a narrower door_width_m")
        near, far = c.width / 2 + t, c.width / 2 + t + depth
        out, s = [], s0
        for i, w in enumerate(widths):
            p0, p1 = add(a, d, s), add(a, d, s + w)
            poly = [add(p0, n, near), add(p1, n, near), add(p1, n, far), add(p0, n, far)]
            label = add(add(a, d, s + w / 2), n, (near + far) / 2)
            name = names[i] if not isinstance(names, int) else ""
            room = Room(f"R{len(self.b.rooms) + 1}", name, poly, label)
            margin = 0.3
            sd = s + margin + dw / 2 + self.rng.uniform(0.0, max(0.0, w - 2 * margin - dw))
            centre = add(add(a, d, sd), n, c.width / 2 + t / 2)
            hinge = 1 if self.rng.uniform() < 0.5 else -1
            self.b.doors.append(Door(f"D{len(self.b.doors) + 1}", c.id, room.id, centre, dw,
                                     d, n, hinge))
            self.b.rooms.append(room)
            out.append(room)
            s += w + t
        return out


    def _open_rooms(self, c, a, d, n, s0, widths, names, depth, openings) -> list[Room]:
        """:meth:`rooms` with a wide opening (no door leaf) in the middle of each room's
        wall onto the corridor."""
        t = self.o.wall_m
        near, far = c.width / 2 + t, c.width / 2 + t + depth
        out, s = [], s0
        for i, w in enumerate(widths):
            ow = openings[i % len(openings)]
            ow = w - 0.8 if ow <= 0 else ow
            if ow > w - 0.6:
                raise PlanError(None, f"a {w:.2f} m room cannot hold a {ow} m opening",
                                "use fewer rooms or narrower openings")
            p0, p1 = add(a, d, s), add(a, d, s + w)
            poly = [add(p0, n, near), add(p1, n, near), add(p1, n, far), add(p0, n, far)]
            label = add(add(a, d, s + w / 2), n, (near + far) / 2)
            room = Room(f"R{len(self.b.rooms) + 1}", names[i] if not isinstance(names, int) else "",
                        poly, label)
            centre = add(add(a, d, s + w / 2), n, c.width / 2 + t / 2)
            self.b.doors.append(Door(f"D{len(self.b.doors) + 1}", c.id, room.id, centre,
                                     round(ow, 3), d, n, 1, ["opening"]))
            self.b.rooms.append(room)
            out.append(room)
            s += w + t
        return out


def _number(rooms: list[Room], first: int, skip: set[str] = frozenset()) -> None:
    """Name rooms that have no name yet 101, 102, ... in the order given."""
    k = first
    for r in rooms:
        if not r.name:
            while str(k) in skip:
                k += 1
            r.name = str(k)
            k += 1


def _finish(b: Building) -> Building:
    for r in b.rooms:
        if r.name and not r.aliases:
            r.aliases = [f"room {r.name}"] if r.name[:1].isdigit() else []
    # doors sorted by room so D1 is the door of R1 (rooms are numbered in walking order)
    order = {r.id: i for i, r in enumerate(b.rooms)}
    # a door between two corridors (a suite's front door) has no room: after the rooms' doors
    b.doors.sort(key=lambda d: order.get(d.room, len(order)))
    for i, d in enumerate(b.doors):
        d.id = f"D{i + 1}"
    return b


def _per_side(o: Opts, default: int) -> int:
    n = o.rooms_per_side or (math.ceil(o.n_rooms / 2) if o.n_rooms else default)
    if n < 1:
        raise PlanError(None, f"rooms_per_side must be >= 1, not {n}", None)
    return n


def _run(o: Opts, n: int) -> float:
    """Length of a corridor stretch holding ``n`` rooms in a row."""
    return n * o.room_width_m + (n - 1) * o.wall_m


# --- the layouts ---------------------------------------------------------------------------

def straight(o: Opts, rng) -> Building:
    """One corridor west -> east, rooms on both sides, the entrance at its west end."""
    k = _Builder(o, rng)
    n = _per_side(o, 4)
    L = _run(o, n)
    c = k.corridor("main corridor", [(0, 0), (L, 0)])
    k.entrance(c, 0)
    left = k.rooms(c, 0, "left", 0, L, n)
    right = k.rooms(c, 0, "right", 0, L, n if not o.n_rooms else o.n_rooms - n)
    _number([r for pair in zip(left, right) for r in pair] + left[len(right):], 101)
    return _finish(k.b)


def oblique(o: Opts, rng) -> Building:
    """The straight layout drawn at ``oblique_deg`` (30 by default) to the image rows: a
    corridor that is not axis-aligned yet has no turning."""
    b = straight(o, rng)
    b.angle_deg = o.oblique_deg
    return b


def ell(o: Opts, rng) -> Building:
    """An L: east, then a right turn south; rooms on both sides of both legs."""
    k = _Builder(o, rng)
    n = _per_side(o, 3)
    w, t, D = o.corridor_width_m, o.wall_m, o.room_depth_m
    A = _run(o, n) + w / 2 + t
    B = w / 2 + t + D + t + _run(o, n)
    c = k.corridor("corridor", [(0, 0), (A, 0), (A, B)])
    k.entrance(c, 0)
    r1 = k.rooms(c, 0, "left", 0, A + w / 2, n)
    r2 = k.rooms(c, 0, "right", 0, A - w / 2 - t, n)
    r3 = k.rooms(c, 1, "left", -w / 2, B, n + 1)
    r4 = k.rooms(c, 1, "right", w / 2 + t + D + t, B, n)
    _number(r1 + r2 + r3 + r4, 101)
    return _finish(k.b)


def tee(o: Opts, rng) -> Building:
    """A T: a west -> east main corridor and a branch south from its middle."""
    k = _Builder(o, rng)
    n = _per_side(o, 2)
    w, t, D = o.corridor_width_m, o.wall_m, o.room_depth_m
    half = _run(o, n)
    xb = half + t + w / 2
    L = 2 * xb
    B = w / 2 + t + D + t + _run(o, n)
    main = k.corridor("main corridor", [(0, 0), (L, 0)])
    branch = k.corridor("south corridor", [(xb, 0), (xb, B)])
    k.entrance(main, 0)
    rooms = k.rooms(main, 0, "left", 0, L, 2 * n)
    rooms += k.rooms(main, 0, "right", 0, xb - w / 2 - t, n)
    rooms += k.rooms(main, 0, "right", xb + w / 2 + t, L, n)
    rooms += k.rooms(branch, 0, "left", w / 2 + t + D + t, B, n)
    rooms += k.rooms(branch, 0, "right", w / 2 + t + D + t, B, n)
    _number(rooms, 101)
    return _finish(k.b)


def cross(o: Opts, rng) -> Building:
    """A cross: a west -> east corridor crossed in its middle by a north -> south one."""
    k = _Builder(o, rng)
    n = _per_side(o, 2)
    w, t, D = o.corridor_width_m, o.wall_m, o.room_depth_m
    half = _run(o, n)
    xc = half + t + w / 2
    L = 2 * xc
    arm = w / 2 + t + D + t + _run(o, n)
    main = k.corridor("east-west corridor", [(0, 0), (L, 0)])
    ns = k.corridor("north-south corridor", [(xc, -arm), (xc, arm)])
    k.entrance(main, 0)
    rooms = []
    for side in ("left", "right"):
        rooms += k.rooms(main, 0, side, 0, xc - w / 2 - t, n)
        rooms += k.rooms(main, 0, side, xc + w / 2 + t, L, n)
    inner = w / 2 + t + D + t
    for side in ("left", "right"):
        rooms += k.rooms(ns, 0, side, 0, arm - inner, n)
        rooms += k.rooms(ns, 0, side, arm + inner, 2 * arm, n)
    _number(rooms, 101)
    return _finish(k.b)


def loop(o: Opts, rng) -> Building:
    """A ring (north, east and south corridors) with a zig-zag short cut through its middle.

    From the entrance (west end of the north corridor) to the rooms on the south corridor,
    the zig-zag is shorter (4 turns) and the ring longer with fewer turns (2). Room "A"
    (north side, near the entrance) -> room "B" (south corridor) is recorded as a room pair.
    """
    k = _Builder(o, rng)
    w, t = o.corridor_width_m, o.wall_m
    if not 0.6 <= w <= 3.0:
        raise PlanError(None, f"the loop layout needs corridor_width_m in 0.6..3.0, not {w}", None)
    h = w / 2
    north = k.corridor("north corridor", [(0, 0), (40, 0)], w)
    east = k.corridor("east corridor", [(40, 0), (40, 18)], w)
    south = k.corridor("south corridor", [(24, 18), (40, 18)], w)
    zig = k.corridor("short cut", [(8, 0), (8, 9), (24, 9), (24, 18)], w)
    k.entrance(north, 0)
    rooms = k.rooms(north, 0, "left", 0, 40 + h, ["A", "101", "102", "103", "104", "105",
                                                  "106", "107"])
    rooms += k.rooms(north, 0, "right", 0, 8 - h - t, ["108"])
    rooms += k.rooms(north, 0, "right", 8 + h + t, 40 - h - t, ["109", "110", "111", "112"],
                     depth=9 - h - t - (h + t))
    rooms += k.rooms(east, 0, "left", -h, 18 + h, ["113", "114", "115", "116"])
    rooms += k.rooms(south, 0, "left", 24 + h + t - 24, 40 - h - t - 24, ["117", "118", "119"],
                     depth=18 - h - t - (9 - h))
    rooms += k.rooms(south, 0, "right", -h, 16 + h, ["B", "120", "121"])
    rooms += k.rooms(zig, 1, "right", -h, 16 - h - t, ["122", "123", "124"])
    k.b.room_pairs = [("A", "B")]
    return _finish(k.b)


def widths(o: Opts, rng) -> Building:
    """A 2.4 m main corridor with branches 1.6 m, 1.2 m and 0.8 m wide (the last too narrow
    for a robot of radius >= 0.4 m); rooms along every branch."""
    k = _Builder(o, rng)
    t, D = o.wall_m, o.room_depth_m
    wm = 2.4
    spec = [("north corridor", 8.0, -1, 1.6), ("south corridor", 20.0, 1, 1.2),
            ("narrow passage", 32.0, -1, 0.8)]
    L = 40.0
    main = k.corridor("main corridor", [(0, 0), (L, 0)], wm)
    k.entrance(main, 0)
    arm = wm / 2 + t + D + t + _run(o, 2)
    branches = [(k.corridor(nm, [(x, 0), (x, s * arm)], wb), x, s, wb) for nm, x, s, wb in spec]
    rooms = []
    # rooms along the main corridor between the branches, on both sides
    for side, sgn in (("left", -1), ("right", 1)):
        cuts = sorted([x for _, x, s, _ in branches if s == sgn])
        wb = {x: w_ for _, x, s, w_ in branches}
        a = 0.0
        for x in cuts + [None]:
            b_ = L if x is None else x - wb[x] / 2 - t
            n = max(1, int((b_ - a + t) // (o.room_width_m + t)))
            rooms += k.rooms(main, 0, side, a, b_, n)
            if x is not None:
                a = x + wb[x] / 2 + t
    inner = wm / 2 + t + D + t
    for c, _, _, _ in branches:
        for side in ("left", "right"):
            rooms += k.rooms(c, 0, side, inner, arm, 2)
    _number(rooms, 101)
    return _finish(k.b)


def office(o: Opts, rng) -> Building:
    """The demo office: a main corridor from the entrance east, a south wing leaving it at a
    T junction and turning east at its end; 16 rooms incl. a lobby and a kitchen."""
    k = _Builder(o, rng)
    w, t, D = o.corridor_width_m, o.wall_m, o.room_depth_m
    h = w / 2
    main = k.corridor("main corridor", [(0, 0), (34, 0)])
    xb = 22.0
    yb = h + t + D + t + 8.4
    wing = k.corridor("south wing", [(xb, 0), (xb, yb), (34, yb)])
    k.entrance(main, 0)
    rooms = k.rooms(main, 0, "left", 0, 34, ["lobby", "101", "102", "103", "104"])
    rooms += k.rooms(main, 0, "right", 0, xb - h - t, ["kitchen", "105", "106"])
    rooms += k.rooms(main, 0, "right", xb + h + t, 34, ["107", "108"])
    top = h + t + D + t
    rooms += k.rooms(wing, 0, "right", top, yb + h, ["109", "110"])
    rooms += k.rooms(wing, 1, "left", h + t, 34 - xb, ["111", "112"], depth=yb - h - t - top)
    rooms += k.rooms(wing, 1, "right", -h, 34 - xb, ["meeting room", "113"])
    # the big rooms read better with a longer label
    for r in rooms:
        if r.name == "meeting room":
            r.aliases = ["meeting"]
    return _finish(k.b)


def floor(o: Opts, rng) -> Building:
    """A parametric floor for benchmarks: parallel east-west corridors with rooms on both
    sides, joined by a west and an east spine (so there are loops); ``n_rooms`` rooms
    (default 200), the entrance at the south end of the west spine."""
    k = _Builder(o, rng)
    n = o.n_rooms or 200
    if n < 2:
        raise PlanError(None, f"the floor layout needs n_rooms >= 2, not {n}", None)
    w, t, D = o.corridor_width_m, o.wall_m, o.room_depth_m
    pitch = w + 3 * t + 2 * D
    rows = max(1, round(math.sqrt(n * (o.room_width_m + t) * pitch / 2) / pitch))
    sides = 2 * rows
    per = [n // sides + (1 if i < n % sides else 0) for i in range(sides)]
    kmax = max(per)
    span = _run(o, kmax)
    Lr = w + 2 * t + span
    vs = [i * pitch for i in range(rows)]
    west = k.corridor("west spine", [(0, vs[0]), (0, vs[-1] + w / 2 + t + D)])
    if rows > 1:
        k.corridor("east spine", [(Lr, vs[0]), (Lr, vs[-1])])
    k.entrance(west, 1)
    rooms = []
    pad = max(3, len(str(2 * kmax)))  # room numbers: row, then the index on the row
    for i, v in enumerate(vs):
        row = k.corridor(f"corridor {i + 1}", [(0, v), (Lr, v)])
        for j, side in enumerate(("left", "right")):
            cnt = per[2 * i + j]
            if cnt:
                got = k.rooms(row, 0, side, w / 2 + t, w / 2 + t + span, cnt)
                for m, r in enumerate(got):
                    r.name = f"{i + 1}{m * 2 + j + 1:0{pad}d}"
                rooms += got
    return _finish(k.b)


#: clear widths of the openings of the "openings" layout's rooms, metres: wider than a door,
#: narrower than the 3.2 m ring corridor and the rooms
OPENINGS_M = (1.2, 1.6, 2.0, 2.4, 2.8, 3.0)


def openings(o: Opts, rng) -> Building:
    """A lab floor: a ring corridor 3.2 m wide (north, east, south and west arms) with rooms
    outside and inside the ring that open onto it through gaps of 1.2-3 m (OPENINGS_M, no
    door leaf), a few with ordinary doors; the entrance at the end of a short corridor west
    from the west arm.
    The gaps are wider than a door and narrower than the corridor and the rooms."""
    k = _Builder(o, rng)
    w, t = 3.2, o.wall_m
    h = w / 2
    L, H = 34.0, 17.0
    north = k.corridor("north corridor", [(0, 0), (L, 0)], w)
    east = k.corridor("east corridor", [(L, 0), (L, H)], w)
    south = k.corridor("south corridor", [(L, H), (0, H)], w)
    k.corridor("west corridor", [(0, H), (0, 0)], w)
    lobby = k.corridor("entrance corridor", [(0, H / 2), (-5.0, H / 2)], o.corridor_width_m)
    k.entrance(lobby, 1)
    inner = H - 2 * (h + t)                         # between the arms' inner walls
    depth_in = (inner - t) / 2
    rooms = k.rooms(north, 0, "left", h + t, L - h - t, 6, openings=list(OPENINGS_M))
    rooms += k.rooms(north, 0, "right", h + t, L - h - t, 6, depth=depth_in,
                     openings=list(OPENINGS_M[::-1]))
    rooms += k.rooms(south, 0, "left", h + t, L - h - t, 5, openings=[2.2, 1.4, 2.6])
    rooms += k.rooms(south, 0, "right", h + t, L - h - t, 3, depth=depth_in)  # doors
    rooms += k.rooms(east, 0, "left", h + t, H - h - t, 2, openings=[1.8, 2.4])
    _number(rooms, 101)
    return _finish(k.b)


def hall(o: Opts, rng) -> Building:
    """A hall 6 m wide and 28 m long (a corridor by its shape) with shallow bays on both
    sides, 3.2 m wide and 2.6 m deep, each open along its whole side but for 0.4 m of wall
    at each end (lab bays, cubicles); the entrance at the hall's west end."""
    k = _Builder(o, rng)
    t = o.wall_m
    L, W = 28.0, 6.0
    hall_ = k.corridor("hall", [(0, 0), (L, 0)], W)
    k.entrance(hall_, 0)
    rooms = k.rooms(hall_, 0, "left", 0.5, L - 0.5, 8, depth=2.6, openings=[0.0])
    rooms += k.rooms(hall_, 0, "right", 0.5, L - 0.5, 8, depth=2.6, openings=[0.0])
    _number(rooms, 101)
    return _finish(k.b)


# --- suites: a corridor door into a small hall with rooms off it ----------------------------

#: a suite's front door, its hall's clear width and length, metres (issue 11: apartments, hotel
#: suites, an office suite behind a reception; mlstruct floor302's flats each open off the
#: central corridor through one front door): a hall a person walks, not a room
SUITE_DOOR_M = (0.8, 1.0)
SUITE_HALL_WIDTH_M = (1.2, 1.8)
SUITE_HALL_LENGTH_M = (3.0, 7.0)
#: a far-side door of an "along" hall not straight across from the front door is at least
#: this far along the hall from it (twice rules/doors.toml ahead_offset_m, 0.5 m: clearly beside
#: the walker once they have turned, never on the edge of "the door ahead")
SUITE_CLEAR_M = 1.0
#: depth of a suite's rooms beside its hall and of the room at its end, metres
SUITE_ROOM_DEPTH_M = (2.6, 3.8)
#: a room beside a hall needs a door and 0.4 m of wall each side of it; with the +-15 % width
#: jitter of :meth:`_Builder.rooms` a row of n needs n * (door + 0.8) * 1.15 / 0.85 metres
_JITTER = 1.15 / 0.85


def _u(rng, lo_hi: tuple[float, float]) -> float:
    return round(float(rng.uniform(*lo_hi)), 2)


def _side_name(h: Vec, n: Vec) -> str:
    """"right" when ``n`` is on the right of heading ``h`` (v down), else "left"."""
    r = right_normal(h)
    return "right" if r[0] * n[0] + r[1] * n[1] > 0 else "left"


class _Suite:
    """One suite's drawn sizes (metres) and room counts, drawn from ``rng``; ``kind``
    "across" (the hall runs away from the corridor, its front door in the hall's near end)
    or "along" (the hall runs beside the corridor, its front door in the hall's side near
    one end, the walker turns inside)."""

    def __init__(self, o: Opts, rng, side: str, kind: str):
        self.side, self.kind = side, kind
        self.door = _u(rng, SUITE_DOOR_M)
        self.hw = _u(rng, SUITE_HALL_WIDTH_M)
        dw, t = o.door_width_m, o.wall_m
        one = (dw + 0.8) * _JITTER              # the length a row of one room needs
        if kind == "across":
            n_in = int(rng.integers(2, 5))      # rooms off the hall, the end room included
            sides = n_in - 1                    # beside the hall: 1, 2 or 3
            if sides == 1:
                counts = [1, 0] if rng.uniform() < 0.5 else [0, 1]
            elif sides == 2:
                counts = [1, 1]
            else:
                counts = [2, 1] if rng.uniform() < 0.5 else [1, 2]
        else:
            n_in = int(rng.integers(2, 4))      # the end room and 1-2 on the far side
            counts = [n_in - 1]
        need = max(counts) * one + (max(counts) - 1) * t
        lo = max(SUITE_HALL_LENGTH_M[0], need)
        self.length = _u(rng, (lo, max(lo, SUITE_HALL_LENGTH_M[1])))
        self.counts = counts
        self.depths = [_u(rng, SUITE_ROOM_DEPTH_M) for _ in counts]
        self.end_depth = _u(rng, SUITE_ROOM_DEPTH_M)
        self.back = rng.uniform() < 0.5         # "along": the hall runs back towards the entrance
        self.door_in = round(0.3 + self.door / 2 + float(rng.uniform(0.0, 0.3)), 2)
        t = o.wall_m
        if kind == "across":
            self.width = self.hw + sum(dd + t for c, dd in zip(counts, self.depths) if c)
        else:
            self.width = self.length + t + self.end_depth

    def _axis(self, a: float, t: float) -> float:
        """"across": the hall's axis, metres along the corridor, for a block from ``a``."""
        cnt = dict(zip(("left", "right"), self.counts))
        dep = dict(zip(("left", "right"), self.depths))
        # the hall heads away from the corridor: its side towards the corridor's start is its
        # left for a suite on the corridor's left (v down: heading (0,-1), its right (1,0)),
        # its right for a suite on the right
        low = self.side
        return a + (dep[low] + t if cnt[low] else 0.0) + self.hw / 2

    def front_s(self, a: float, t: float) -> float:
        """The front door's offset along the corridor, metres, for a block from ``a``."""
        if self.kind == "across":
            return self._axis(a, t)
        return a + self.width - self.door_in if self.back else a + self.door_in

    def build(self, k: _Builder, main: Corridor, a: float, letter: str) -> list[Room]:
        """The suite's hall (a corridor), front door and rooms, its block spanning ``a`` ..
        ``a + width`` metres along ``main`` (a straight corridor) on ``self.side``."""
        o, t, rng = k.o, k.o.wall_m, k.rng
        p0, p1 = main.segment(0)
        d = unit(sub(p1, p0))
        n = right_normal(d) if self.side == "right" else (d[1], -d[0])
        w, hw = main.width, self.hw
        at = lambda s, across: add(add(p0, d, s), n, across)  # noqa: E731
        name = f"suite {letter} hall"
        if self.kind == "across":
            cnt = dict(zip(("left", "right"), self.counts))
            dep = dict(zip(("left", "right"), self.depths))
            axis = self._axis(a, t)
            assert (_side_name(n, d) == "right") == (self.side == "left")  # as _axis says
            h0 = at(axis, w / 2 + t)
            h1 = at(axis, w / 2 + t + self.length)
            hall = k.corridor(name, [h0, h1], hw)
            centre = at(axis, w / 2 + t / 2)
            self._front(k, main, hall, centre, d, n)
            rooms = []
            for side in ("left", "right"):
                if cnt[side]:
                    rooms += k.rooms(hall, 0, side, 0.0, self.length, cnt[side], depth=dep[side])
            hn = n
            e_lo = -(hw / 2 + (t + dep["left"] if cnt["left"] else 0.0))
            e_hi = hw / 2 + (t + dep["right"] if cnt["right"] else 0.0)
            across_u = right_normal(hn)
        else:
            hd = (-d[0], -d[1]) if self.back else d
            s_h0 = a + self.width if self.back else a
            off = w / 2 + t + hw / 2
            h0 = at(s_h0, off)
            h1 = at(s_h0 + (-1 if self.back else 1) * self.length, off)
            hall = k.corridor(name, [h0, h1], hw)
            centre = at(s_h0 + (-1 if self.back else 1) * self.door_in, w / 2 + t / 2)
            self._front(k, main, hall, centre, d, n)
            far = _side_name(hd, n)
            rooms = k.rooms(hall, 0, far, 0.0, self.length, self.counts[0], depth=self.depths[0])
            self._clear_of_front(k, hall, rooms)
            hn = hd
            across_u = right_normal(hd)
            # across the hall: from the corridor's wall to the far rooms' outer wall
            sgn = 1.0 if far == "right" else -1.0
            e_lo, e_hi = sorted((-sgn * hw / 2, sgn * (hw / 2 + t + self.depths[0])))
        # the room at the hall's end, its door in the end wall (straight ahead of the walker)
        q0 = add(h1, hn, t)
        q1 = add(h1, hn, t + self.end_depth)
        poly = [add(q0, across_u, e_lo), add(q0, across_u, e_hi), add(q1, across_u, e_hi),
                add(q1, across_u, e_lo)]
        mid = (e_lo + e_hi) / 2
        label = add(add(h1, hn, t + self.end_depth / 2), across_u, mid)
        end = Room(f"R{len(k.b.rooms) + 1}", "", poly, label)
        dw = o.door_width_m
        slack = max(0.0, (hw - dw) / 2 - 0.1)
        jit = float(rng.uniform(-slack, slack)) if slack > 0 else 0.0
        hinge = 1 if rng.uniform() < 0.5 else -1
        k.b.doors.append(Door(f"D{len(k.b.doors) + 1}", hall.id, end.id,
                              add(add(h1, hn, t / 2), across_u, jit), dw, across_u, hn, hinge))
        k.b.rooms.append(end)
        rooms = sorted(rooms, key=lambda r: _door_s(k.b, r, hall)) + [end]
        for i, r in enumerate(rooms):
            r.name = f"{letter}{i + 1}"
        return rooms

    def _clear_of_front(self, k: _Builder, hall: Corridor, rooms: list[Room]) -> None:
        """"along": a far-side door facing the front door is either straight across from it
        (within 0.5 m of the walker's line: the door ahead, rules/doors.toml ahead_offset_m)
        or :data:`SUITE_CLEAR_M` or more along the hall, never in between, where which of
        the two it is would hang on a few centimetres."""
        h0, h1 = hall.segment(0)
        u = unit(sub(h1, h0))
        dw = k.o.door_width_m
        for r in rooms:
            dd = next(x for x in k.b.doors if x.room == r.id)
            s = _door_s(k.b, r, hall)
            if abs(s - self.door_in) >= SUITE_CLEAR_M:
                continue
            span = [(p[0] - h0[0]) * u[0] + (p[1] - h0[1]) * u[1] for p in r.polygon]
            lo, hi = min(span) + 0.3 + dw / 2, max(span) - 0.3 - dw / 2
            want = self.door_in + SUITE_CLEAR_M
            if want <= hi:
                new = want + float(k.rng.uniform(0.0, min(1.0, hi - want)))
            else:
                new = min(max(self.door_in, lo), hi)
            dd.centre = add(dd.centre, u, new - s)

    def _front(self, k: _Builder, main: Corridor, hall: Corridor, centre: Vec, d: Vec, n: Vec):
        hinge = 1 if k.rng.uniform() < 0.5 else -1
        k.b.doors.append(Door(f"D{len(k.b.doors) + 1}", main.id, None, centre, self.door, d, n,
                              hinge, into=hall.id))


def _door_s(b: Building, r: Room, c: Corridor) -> float:
    """Offset of room ``r``'s door along corridor ``c`` (straight), metres."""
    dd = next(x for x in b.doors if x.room == r.id)
    p0, p1 = c.segment(0)
    u = unit(sub(p1, p0))
    return (dd.centre[0] - p0[0]) * u[0] + (dd.centre[1] - p0[1]) * u[1]


def suite(o: Opts, rng) -> Building:
    """A main corridor west -> east with 2-4 suites off it on either side, ordinary rooms
    between them; each suite a front door (0.8-1.0 m) into a small hall 1.2-1.8 m wide and
    3-7 m long running away from the corridor ("across") or beside it ("along"), with 2-4
    rooms off the hall (its sides and its end). Ordinary rooms ``101``...; a suite's rooms
    ``A1``, ``A2``... (suites lettered in walking order, rooms in walking order in the hall,
    the end room last). The entrance at the corridor's west end."""
    k = _Builder(o, rng)
    t, rw = o.wall_m, o.room_width_m
    if o.door_width_m > SUITE_HALL_WIDTH_M[0] - 0.2:
        raise PlanError(None, f"a {o.door_width_m} m door does not fit the end wall of a "
                        f"{SUITE_HALL_WIDTH_M[0]} m suite hall", "use door_width_m <= 1.0")
    n_suites = int(rng.integers(2, 5))
    sides = ["left", "right"] + ["left" if rng.uniform() < 0.5 else "right"
                                 for _ in range(n_suites - 2)]
    kinds = ["across", "along"] + ["across" if rng.uniform() < 0.5 else "along"
                                   for _ in range(n_suites - 2)]
    sides = [sides[i] for i in rng.permutation(n_suites)]
    kinds = [kinds[i] for i in rng.permutation(n_suites)]
    suites = [_Suite(o, rng, s, kd) for s, kd in zip(sides, kinds)]
    group = lambda m: m * rw + (m - 1) * t  # noqa: E731  a row of m ordinary rooms
    # each side: a row of 1-2 rooms, then suite, row of 1-2 rooms, suite, ..., a last row
    plan: dict[str, list] = {"left": [], "right": []}
    for side in ("left", "right"):
        s = 0.0
        for su in [x for x in suites if x.side == side]:
            m = int(rng.integers(1, 3))
            plan[side].append(("rooms", s, s + group(m), m))
            s += group(m) + t
            plan[side].append(("suite", s, su))
            s += su.width + t
        plan[side].append(("end", s))
    L = max(e[1] for e in (plan["left"][-1], plan["right"][-1])) + group(1)
    main = k.corridor("main corridor", [(0, 0), (L, 0)])
    k.entrance(main, 0)
    ordinary, suite_rooms = [], []
    for side in ("left", "right"):
        for item in plan[side]:
            if item[0] == "rooms":
                ordinary += k.rooms(main, 0, side, item[1], item[2], item[3])
            elif item[0] == "suite":
                suite_rooms.append((item[1], item[2]))
            else:
                m = max(1, round((L - item[1] + t) / (rw + t)))
                ordinary += k.rooms(main, 0, side, item[1], L, m)
    built = []
    for i, (a, su) in enumerate(sorted(suite_rooms, key=lambda x: x[1].front_s(x[0], t))):
        built += su.build(k, main, a, "ABCD"[i])
    ordinary.sort(key=lambda r: _door_s(k.b, r, main))
    _number(ordinary, 101)
    return _finish(k.b)


LAYOUT_FUNCS = {
    "straight": straight, "L": ell, "T": tee, "cross": cross, "loop": loop,
    "oblique": oblique, "widths": widths, "office": office, "floor": floor,
}
#: layouts for room segmentation (issue 13): rooms behind wide openings and bays along a
#: hall. Kept apart from LAYOUT_FUNCS, whose corridor graphs and routes the perception tests
#: check layout by layout (a ring's corners and a 6 m hall are not what those tests model)
ROOM_LAYOUT_FUNCS = {"openings": openings, "hall": hall,
                     # suites (issue 11): a hall behind a door, which those tests do not model
                     "suite": suite}
