"""Ground truth of a synthetic plan (format ``cogmap-truth/1``, see docs/ground-truth.md).

Computed from the abstract building and its exact corridor graph, never from the image.
Pixel positions are ``(col, row)`` floats (pixel centre at integer coordinates, origin
top-left); lengths in metres; angles and sides via :func:`cognitive_map.turn_angle_deg`
and :func:`cognitive_map.side_of` on pixel coordinates (positive angle = right turn).
"""

from __future__ import annotations

import math

from cognitive_map import side_of, turn_angle_deg
from perception.synth.building import (Building, Placement, corridor_polygons, door_opening,
                                       add, end_kinds, entrance_frame, entrance_opening, norm,
                                       sub)
from perception.synth.routes import (Graph, build_graph, dijkstra, key, path_to, project,
                                     simple_paths)

FORMAT = "cogmap-truth/1"
TURN_DEG = 15.0   # a change of heading at least this large is a turn
# The door ahead (rules/doors.toml ahead_deg, ahead_back_m, ahead_offset_m; docs/angles.md): a target door
# whose normal into its room lies within AHEAD_DEG of the walker's heading arriving at its
# projection is in the wall facing them (a corridor's end wall, a turn's outer wall), told
# "the door ahead"; that heading is the route's from its last node at least AHEAD_BACK_M
# metres before the projection (a door in a corner's outer wall projects onto the next leg
# within half a corridor width of the corner: no walk of its own, and no turn).
# ... and its centre must lie within AHEAD_OFFSET_M of the walker's line (the way the path
# runs AHEAD_BACK_M before the projection, continued): in front of them.
AHEAD_DEG = 45.0
AHEAD_BACK_M = 1.0
AHEAD_OFFSET_M = 0.5
ROUND = 3         # decimals of pixel coordinates and metres in the file


def _r(x: float) -> float:
    return round(float(x), ROUND) + 0.0


def _pt(p) -> list[float]:
    return [_r(p[0]), _r(p[1])]


def _pts(ps) -> list[list[float]]:
    return [_pt(p) for p in ps]


def _walk_order(b: Building, g: Graph, k: tuple, a: tuple, c: tuple) -> tuple[tuple, tuple]:
    """The two neighbours of a two-way node in walking order: along the corridor's point
    order at an inner vertex; from the corridor that ends here into the next at a corner."""
    for cor in b.corridors:
        if k in [key(p) for p in cor.points[1:-1]]:
            sa, sc = project(g.pos[a], cor.points)[0], project(g.pos[c], cor.points)[0]
            return (a, c) if sa <= sc else (c, a)
    for cor in b.corridors:
        if key(cor.points[-1]) == k:
            return (a, c) if cor.id in g.corridors[a] else (c, a)
    return a, c


def _turnings(b: Building, g: Graph, pl: Placement) -> tuple[list, list, dict]:
    """Junctions (three or more ways) and turnings (two ways, heading change >= 15 deg)."""
    junctions, turnings, kind = [], [], {}
    order = {c.id: i for i, c in enumerate(b.corridors)}
    # a door between two corridors (a suite's front door) is no junction or turning: its
    # centre node and the links to it are left out
    nodes = [k for k in g.pos if k not in g.through]
    for k in sorted(nodes, key=lambda k: (min(order[c] for c in g.corridors[k]), k)):
        deg = g.degree(k) - sum(1 for n in g.adj[k] if n in g.through)
        if deg >= 3:
            kind[k] = "junction"
            junctions.append({"id": f"J{len(junctions) + 1}", "px": _pt(pl.px(g.pos[k])),
                              "corridors": sorted(g.corridors[k], key=order.get)})
        elif deg == 2:
            a, c = [n for n in g.adj[k] if n not in g.through]
            ang = turn_angle_deg(pl.px(g.pos[a]), pl.px(g.pos[k]), pl.px(g.pos[c]))
            if abs(ang) < TURN_DEG:
                continue
            a, c = _walk_order(b, g, k, a, c)
            ang = turn_angle_deg(pl.px(g.pos[a]), pl.px(g.pos[k]), pl.px(g.pos[c]))
            kind[k] = "turning"
            turnings.append({"id": f"T{len(turnings) + 1}", "px": _pt(pl.px(g.pos[k])),
                             "angle_deg": _r(ang),
                             "corridors": sorted(g.corridors[k], key=order.get)})
    return junctions, turnings, kind


class _Router:
    """Describes paths through the corridor graph the way the answers need them."""

    def __init__(self, b: Building, g: Graph, pl: Placement, kind: dict):
        self.b, self.g, self.pl, self.kind = b, g, pl, kind
        self.doors = {d.id: d for d in b.doors}
        self.mpp = pl.m_per_px
        self._px: dict = {}
        self._door_px = {d.id: pl.px(d.centre) for d in b.doors}
        self.width = {c.id: c.width for c in b.corridors}
        self.start_door = None  # set while describing routes that start in a room

    def px_of(self, k: tuple):
        p = self._px.get(k)
        if p is None:
            p = self._px[k] = self.pl.px(self.g.pos[k])
        return p

    def _ahead_from(self, nodes: list) -> int:
        """Index of the last path node at least :data:`AHEAD_BACK_M` (metres, straight
        line) before the path's last node (the target door's projection): the walker's
        heading arriving there is from it."""
        end = self.g.pos[nodes[-1]]
        j = len(nodes) - 2
        while j > 0 and norm(sub(self.g.pos[nodes[j]], end)) < AHEAD_BACK_M:
            j -= 1
        return j

    def _ahead(self, nodes: list, door) -> bool:
        """Is ``door`` (the path's target, projected on its last node) the door ahead: its
        normal into its room within :data:`AHEAD_DEG` of the heading from
        :meth:`_ahead_from`'s node to the projection (drawn geometry, pixel frame)?"""
        j = self._ahead_from(nodes)
        q0, q1 = self._door_px[door.id], self.pl.px(add(door.centre, door.normal))
        n = (q1[0] - q0[0], q1[1] - q0[1])

        def faces(a, b):
            h = (b[0] - a[0], b[1] - a[1])
            hn, nn = math.hypot(*h), math.hypot(*n)
            if hn < 1e-9 or nn < 1e-9:
                return hn < 1e-9
            return (h[0] * n[0] + h[1] * n[1]) / (hn * nn) >= math.cos(math.radians(AHEAD_DEG)) - 1e-12

        # ... and the leg's own way, from its last turn before that node (or the start) to
        # it, as kbs.doors.door_ahead asks
        px = [self.px_of(k) for k in nodes]
        def back(d):  # the path's point d metres (along it) before the projection
            left = d
            for i in range(len(nodes) - 1, 0, -1):
                seg = norm(sub(self.g.pos[nodes[i]], self.g.pos[nodes[i - 1]]))
                if seg >= left and seg > 0:
                    t = left / seg
                    return (px[i][0] + (px[i - 1][0] - px[i][0]) * t,
                            px[i][1] + (px[i - 1][1] - px[i][1]) * t)
                left -= seg
            return px[0]

        # the walker's line: the way the path runs AHEAD_BACK_M before the projection
        p, p0 = back(AHEAD_BACK_M), back(2 * AHEAD_BACK_M)
        u = (p[0] - p0[0], p[1] - p0[1])
        un = math.hypot(*u)
        if un > 1e-9 and abs(u[0] * (q0[1] - p[1]) - u[1] * (q0[0] - p[0])) / un * self.mpp \
                > AHEAD_OFFSET_M + 1e-9:
            return False
        turns = [i for i in range(1, j + 1) if abs(turn_angle_deg(px[i - 1], px[i], px[i + 1])) >= TURN_DEG]
        leg0 = max(turns, default=0)
        return (faces(px[j], px[-1]) and px[j] != px[-1]
                and faces(px[leg0], px[j] if j > leg0 else px[-1]))

    def describe(self, nodes: list, corridor_m: float, door, room, prefix_m: float = 0.0,
                 prefix_px: list | None = None) -> dict:
        """A path of graph ``nodes`` ending at ``door``'s projection, then through the door
        to ``room``'s label point; ``prefix_*`` is what comes before the first node (from a
        room: its label point and door)."""
        g, pl = self.g, self.pl
        px = [self.px_of(k) for k in nodes]
        door_px = self._door_px[door.id]
        label_px = pl.px(room.label)
        angles = [0.0] * len(nodes)
        for i in range(1, len(nodes) - 1):
            angles[i] = turn_angle_deg(px[i - 1], px[i], px[i + 1])
        turn_idx = [i for i in range(1, len(nodes) - 1) if abs(angles[i]) >= TURN_DEG]
        leg_nodes = [i for i in range(1, len(nodes) - 1)
                     if abs(angles[i]) >= TURN_DEG or self.kind.get(nodes[i]) == "junction"]
        leg0 = leg_nodes[-1] if leg_nodes else 0
        leg0_turn = turn_idx[-1] if turn_idx else 0
        leg0_corr = len(nodes) - 1  # where the walker entered the target door's corridor
        while leg0_corr > 0 and door.corridor in g.corridors[nodes[leg0_corr - 1]]:
            leg0_corr -= 1
        # doors passed through (a suite's front door: its centre node on the path): the
        # target's doors are counted again on the stretch after the last of them, and the
        # last leg starts there (docs/ground-truth.md, doors_through)
        through = [i for i in range(1, len(nodes) - 1) if nodes[i] in g.through]
        if through:
            leg0, leg0_turn, leg0_corr = (max(x, through[-1]) for x in (leg0, leg0_turn, leg0_corr))

        def heading(i):  # walking direction at node i of the path
            if i > 0:
                return px[i - 1], px[i]
            return px[0], px[1]

        if len(nodes) >= 2:
            side = side_of(*heading(len(nodes) - 1), door_px)
        else:  # start on the door's own projection: judge by the corridor direction
            cor = self.b.corridor(door.corridor)
            side = side_of(pl.px(cor.points[0]), pl.px(cor.points[1]), door_px)
        ahead = len(nodes) >= 2 and self._ahead(nodes, door)
        if ahead:
            # the walker walks straight on to it: the bends of the stub of a leg after the
            # heading's node are not walked
            back = self._ahead_from(nodes)
            turn_idx = [i for i in turn_idx if i <= back]

        # path indices of the other doors on the target's side, counted from a leg's start
        lo = min(leg0, leg0_turn, leg0_corr)
        def seen_from(i):  # a door at a corner is beside the walker once they have turned
            if 0 < i < len(nodes) - 1 and abs(angles[i]) >= TURN_DEG:
                return px[i], px[i + 1]
            return heading(i)

        def before_target(i: int, did: str) -> bool:
            # a door projected onto the target's own node (the end of the walk) is passed
            # only if it lies before the target door along the way the walker comes: one in
            # the wall ahead of a corridor's end, beyond the target, is not passed
            if i != len(nodes) - 1 or len(nodes) < 2:
                return True
            a, b = heading(i)
            h = (b[0] - a[0], b[1] - a[1])
            q, t = self._door_px[did], door_px
            return (q[0] - t[0]) * h[0] + (q[1] - t[1]) * h[1] < 0

        same_side_ids = [(i, did) for i in range(max(lo, 1) if len(nodes) > 1 else 0, len(nodes))
                         for did in g.doors.get(nodes[i], ()) if did != door.id
                         and side_of(*seen_from(i), self._door_px[did]) == side
                         and before_target(i, did)]

        def behind(i: int, did: str) -> bool:
            # a door projected onto the corner node itself belongs to the leg whose wall it
            # is in: one in the end wall of the leg before (its normal along the new way)
            # is behind the walker once they have turned
            if i + 1 >= len(nodes) or abs(angles[i]) < TURN_DEG:
                return False
            d = self.doors[did]
            q0, q1 = self._door_px[did], pl.px(add(d.centre, d.normal))
            n = (q1[0] - q0[0], q1[1] - q0[1])

            def along(a, c):
                h = (c[0] - a[0], c[1] - a[1])
                return abs(n[0] * h[0] + n[1] * h[1]) / (math.hypot(*h) * math.hypot(*n) or 1.0)

            return along(px[i], px[i + 1]) > along(px[i - 1], px[i])

        def ordinal(first: int) -> int:
            first = max(first, 1) if len(nodes) > 1 else 0
            mine = [i for i, did in same_side_ids if i > first or
                    (i == first and not behind(i, did))]
            return 1 + len(mine)

        passed = [did for i in range(1, len(nodes) - 1) for did in g.doors.get(nodes[i], [])]
        way = [px[0]] + [px[i] for i in range(1, len(nodes) - 1)
                         if abs(angles[i]) >= 1.0 or nodes[i] in g.through]
        way += [px[-1]] if len(nodes) > 1 else []
        prefix = list(prefix_px or [])
        leg_m = 0.0
        for i in range(leg0, len(nodes) - 1):
            leg_m += g.adj[nodes[i]][nodes[i + 1]]
        last = norm(sub(g.pos[nodes[-1]], door.centre)) + norm(sub(door.centre, room.label))
        widths = [door.width] + [self.width[c] for a, b in zip(nodes, nodes[1:])
                                 for c in (g.corridors[a] & g.corridors[b])]
        if self.start_door is not None:
            widths.append(self.start_door.width)
        widths += [self.doors[g.through[nodes[i]]].width for i in through]
        if ahead:
            side = "ahead"
            ordinal = lambda first: 1  # noqa: E731  the door ahead is the only one
        return {
            "length_m": _r(prefix_m + corridor_m + last),
            "corridor_length_m": _r(corridor_m),
            "turns": len(turn_idx),
            "turn_angles_deg": [_r(angles[i]) for i in turn_idx],
            "doors_passed": passed,
            **({"doors_through": [g.through[nodes[i]] for i in through]} if through else {}),
            "target_door": door.id,
            "side": side,
            "ordinal": ordinal(leg0),
            "ordinal_from_turn": ordinal(leg0_turn),
            "ordinal_on_corridor": ordinal(leg0_corr),
            "leg_length_m": _r(leg_m),
            "min_width_m": _r(min(widths)),
            "waypoints_px": _pts(prefix + way + [door_px, label_px]),
        }


def build_truth(b: Building, pl: Placement, meta: dict) -> dict:
    """The truth dict; ``meta`` carries layout, style, seed, options, image name."""
    g = build_graph(b)
    mpp = pl.m_per_px
    kinds = end_kinds(b)
    junctions, turnings, kind = _turnings(b, g, pl)
    doors_of_room: dict[str, list[str]] = {}
    for d in b.doors:
        if d.room is not None:
            doors_of_room.setdefault(d.room, []).append(d.id)
    truth = {
        "format": FORMAT,
        "layout": meta["layout"], "style": meta["style"], "seed": meta["seed"],
        "options": meta["options"], "image": meta["image"],
        "shape": [pl.shape[0], pl.shape[1]],
        "m_per_px": mpp,
        "origin_m": list(meta["origin_m"]),
        "rotation_deg": _r(pl.angle_deg),
        "wall_m": b.wall,
        "rooms": [{"id": r.id, "name": r.name, "aliases": list(r.aliases),
                   "polygon_px": _pts(pl.pxs(r.polygon)), "label_px": _pt(pl.px(r.label)),
                   "area_m2": _r(r.area()),
                   "doors": doors_of_room.get(r.id, [])} for r in b.rooms],
        "corridors": [],
        "doors": [],
        "junctions": junctions,
        "turnings": turnings,
        "entrances": [],
        "routes": [],
    }
    for c in b.corridors:
        truth["corridors"].append({
            "id": c.id, "name": c.name, "centerline_px": _pts(pl.pxs(c.points)),
            "width_m": c.width, "length_m": _r(c.length()),
            "ends": kinds[c.id],
            "space_polygon_px": _pts(pl.pxs(corridor_polygons(b, c, kinds[c.id]))),
        })
    for d in b.doors:
        c = b.corridor(d.corridor)
        _, foot, seg = project(d.centre, c.points)
        side = side_of(pl.px(c.points[seg]), pl.px(c.points[seg + 1]), pl.px(d.centre))
        truth["doors"].append({
            "id": d.id, "centre_px": _pt(pl.px(d.centre)), "width_m": d.width,
            "spaces": [d.corridor, d.room], "corridor": d.corridor, "room": d.room,
            "offset_m": _r(g.door_offset[d.id]), "side": side,
            "projection_px": _pt(pl.px(foot)),
            "opening_px": _pts(pl.pxs(door_opening(d, b.wall, 0.0))),
            "tags": list(d.tags),
        })
        if d.into is not None:  # a door into another corridor (a suite's small hall)
            truth["doors"][-1]["spaces"] = [d.corridor, d.into]
            truth["doors"][-1]["into"] = d.into
    for e in b.entrances:
        p, _, _ = entrance_frame(b, e)
        truth["entrances"].append({
            "id": e.id, "name": e.name, "px": _pt(pl.px(p)), "corridor": e.corridor,
            "width_m": e.width, "opening_px": _pts(pl.pxs(entrance_opening(b, e, 0.0))),
        })

    router = _Router(b, g, pl, kind)
    doors_of = {}
    for d in b.doors:
        if d.room is not None:
            doors_of.setdefault(d.room, []).append(d)
    alternatives = meta["layout"] == "loop"

    def best(dist, r):
        cands = [(dist.get(g.door_node[d.id], math.inf) + norm(sub(g.pos[g.door_node[d.id]],
                  d.centre)) + norm(sub(d.centre, r.label)), d.id, d) for d in doors_of[r.id]]
        cands = [c for c in cands if math.isfinite(c[0])]
        return min(cands)[2] if cands else None

    def route_set(src, prefix_px, prefix_m, r, dist, prev):
        d = best(dist, r)
        if d is None:
            return None
        dst = g.door_node[d.id]
        nodes = path_to(prev, dst)
        main = router.describe(nodes, dist[dst], d, r, prefix_m, prefix_px)
        if alternatives:
            alts = []
            for p in simple_paths(g, src, dst, k=3):
                L = sum(g.adj[a][c] for a, c in zip(p, p[1:]))
                alts.append(router.describe(p, L, d, r, prefix_m, prefix_px))
            fewest = min(range(len(alts)), key=lambda i: (alts[i]["turns"], alts[i]["length_m"]))
            for i, a in enumerate(alts):
                a["shortest"] = i == 0
                a["fewest_turns"] = i == fewest
            main["alternatives"] = alts
        return main

    for e in b.entrances:
        p, _, _ = entrance_frame(b, e)
        src = key(p)
        dist, prev = dijkstra(g, src)
        for r in b.rooms:
            rt = route_set(src, [], 0.0, r, dist, prev)
            if rt is not None:
                truth["routes"].append({"from": e.name, "from_kind": "entrance", "to": r.name,
                                        "to_room": r.id, **rt})
    by_name = {r.name: r for r in b.rooms}
    room_routes = []
    for a_name, b_name in b.room_pairs:
        ra, rb = by_name[a_name], by_name[b_name]
        da = doors_of[ra.id][0]
        src = g.door_node[da.id]
        dist, prev = dijkstra(g, src)
        pre_px = [pl.px(ra.label), pl.px(da.centre)]
        pre_m = norm(sub(ra.label, da.centre)) + norm(sub(da.centre, g.pos[src]))
        router.start_door = da
        rt = route_set(src, pre_px, pre_m, rb, dist, prev)
        router.start_door = None
        room_routes.append({"from": a_name, "from_kind": "room", "to": b_name,
                            "to_room": rb.id, **rt})
    if room_routes:
        truth["room_routes"] = room_routes
    return truth
