"""The route drawn on the plan: one PNG a user can look at instead of reading the steps.

:func:`render_route` draws, over the plan image: the walkable spaces lightly tinted (rooms
and corridors in two pale colours); the medial axis (every edge's centre-line polyline);
the nodes (junctions and turnings red, as in the paper's Fig. 7; doors, rooms, entrances and
dead ends in their own colours); the other candidate routes faintly; the chosen route
boldly in :data:`ROUTE_BGR`; the doors passed on each side numbered ``L1, L2, ..`` /
``R1, R2, ..`` (the count restarts at every turn step, as the text counts them); the step numbers
of the text at the nodes where the steps start; and, in a panel to the right of the plan, a
legend, a scale bar in metres and the steps' text.

Coordinates: plan pixels ``(col, row)``, origin top-left, the centre of pixel ``(c, r)`` at
``(c, r)``. The picture shows the plan ``zoom`` times enlarged (nearest neighbour) in its
top-left corner, so plan pixel ``(c, r)`` is drawn at picture pixel
:func:`to_picture` ``((c, r), zoom)``; the panel lies at columns ``>= zoom * cols``.

OpenCV is imported here; nothing on the ``ask`` path imports this module unless a picture is
asked for (``--png``).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Iterable, Sequence

import cv2
import numpy as np

from kbs.answer import RouteAnswer
from cognitive_map import Edge, PlanModel, Point

# Colours are BGR. The route's colour is used by nothing else in the plan area, so a
# picture can be checked (and read) by it.
ROUTE_BGR = (230, 60, 20)
CANDIDATE_BGR = (210, 130, 190)
AXIS_BGR = (150, 120, 40)
NODE_BGR = {
    "junction": (0, 0, 220),
    "turning": (0, 0, 220),
    "door": (0, 140, 255),
    "room": (40, 150, 0),
    "entrance": (200, 0, 200),
    "dead_end": (120, 120, 120),
}
STEP_BGR = (90, 20, 0)
ROOM_TINT_BGR = (170, 235, 250)
CORRIDOR_TINT_BGR = (250, 225, 180)
TINT_ALPHA = 0.45
CANDIDATE_ALPHA = 0.55
PANEL_WIDTH = 330
_FONT = cv2.FONT_HERSHEY_SIMPLEX
_SHIFT = 4  # fixed-point bits for sub-pixel drawing
_ONE = 1 << _SHIFT


MAX_PICTURE_SIDE = 4000  # px: bigger plans are drawn reduced (a 16000 px plan is 768 MB as BGR)


def zoom_for(shape: Sequence[int]) -> float:
    """The scale :func:`render_route` draws a plan of ``shape`` (rows, cols) at by default:
    an integer enlargement (up to 4) for small plans so their labels stay readable, 1 up to
    :data:`MAX_PICTURE_SIDE`, a reduction (< 1) above it."""
    side = max(int(shape[0]), int(shape[1]), 1)
    if side > MAX_PICTURE_SIDE:
        return MAX_PICTURE_SIDE / side
    return max(1, min(4, 900 // side))


def picture_size(shape: Sequence[int], zoom: float) -> tuple[int, int]:
    """(rows, cols) of the plan area of a picture drawn at ``zoom``."""
    return max(1, round(shape[0] * zoom)), max(1, round(shape[1] * zoom))


def to_picture(p: Point, zoom: float) -> tuple[float, float]:
    """Plan pixel ``(col, row)`` -> picture pixel ``(col, row)`` at enlargement ``zoom``."""
    return ((p[0] + 0.5) * zoom - 0.5, (p[1] + 0.5) * zoom - 0.5)


def render_route(image: np.ndarray, model: PlanModel, answer: RouteAnswer | None = None, *,
                 candidates: bool = True, zoom: float | None = None) -> np.ndarray:
    """The plan with its cognitive map and, if given, ``answer``'s route: a BGR ``uint8``
    array of :func:`picture_size` rows (at least the legend's height) and
    :func:`picture_size` cols ``+ PANEL_WIDTH *`` :func:`panel_scale` columns.

    ``image`` is the plan (grey, BGR or BGRA, the shape ``model.shape``); ``candidates``
    draws the routes the engine considered but did not choose; ``zoom`` defaults to
    :func:`zoom_for` of the plan's shape.
    """
    z = zoom_for(model.shape) if zoom is None else float(zoom)
    if z == int(z):
        z = int(z)
    plan = _base(image, model, z)
    scale = _text_scale(z, model.shape)

    _draw_axis(plan, model, z, scale)
    if answer is not None and candidates:
        _draw_candidates(plan, model, answer, z, scale)
    if answer is not None:
        _draw_polyline(plan, answer.waypoints_px, z, ROUTE_BGR, max(3, round(4 * scale)))
    _draw_nodes(plan, model, z, scale, answer)
    if answer is not None:
        _draw_route_doors(plan, model, answer, z, scale)
        _draw_not_drawn_doors(plan, model, answer, z, scale)
        _draw_steps(plan, model, answer, z, scale)
        _draw_ends(plan, model, answer, z, scale)
    panel = _panel(model, answer, z, plan.shape[0])
    rows = max(plan.shape[0], panel.shape[0])
    out = np.full((rows, plan.shape[1] + panel.shape[1], 3), 255, np.uint8)
    out[: plan.shape[0], : plan.shape[1]] = plan
    out[: panel.shape[0], plan.shape[1]:] = panel
    return out


def write_png(path: str | Path, picture: np.ndarray) -> Path:
    """Write ``picture`` (BGR or grey ``uint8``) as a PNG at ``path``; returns the path."""
    path = Path(path)
    if path.parent and not path.parent.exists():
        path.parent.mkdir(parents=True, exist_ok=True)
    ok, buf = cv2.imencode(".png", picture, [cv2.IMWRITE_PNG_COMPRESSION, 9])
    if not ok:
        raise OSError(f"{path}: OpenCV could not encode the picture as PNG")
    path.write_bytes(buf.tobytes())
    return path


def plan_image(path: str | Sequence[str | None] | None,
               model: PlanModel) -> tuple[np.ndarray, str | None]:
    """The plan image at ``path`` (or the first of several candidate paths that works) as
    perception reads it, when it has the model's shape; a ROS map YAML stands for its
    image. Else a stand-in drawn from the spaces (free white, the rest black). Returns
    ``(image, note)``, the note saying why a stand-in was drawn."""
    paths = [path] if path is None or isinstance(path, str) else list(path)
    paths = [p for p in dict.fromkeys(paths) if p]
    why = f"plan image {' or '.join(paths) or '(none recorded)'} not found"
    for p in paths:
        img = _read_plan(p)
        if img is not None:
            if tuple(img.shape[:2]) == tuple(model.shape[:2]):
                return img, None
            why = f"plan image {p} does not have the plan's size {tuple(model.shape[:2])}"
    stand_in = np.zeros(tuple(model.shape[:2]), np.uint8)
    if model.labels is not None:
        stand_in[np.asarray(model.labels) > 0] = 255
    return stand_in, why + "; drawn from the spaces"


def _read_plan(path: str) -> np.ndarray | None:
    import os

    if not os.path.isfile(path):
        return None
    if path.lower().endswith((".yaml", ".yml")):
        try:  # a ROS map YAML: the picture is its image
            from perception.loading import load_map_yaml
            path = load_map_yaml(path).image
        except Exception:  # noqa: BLE001 - a building or annotation file: no one image
            return None
    try:
        from perception.loading import read_image  # the reader the build used
        return np.asarray(read_image(path))
    except Exception:  # noqa: BLE001 - a picture falls back to OpenCV's own reader
        img = cv2.imread(path, cv2.IMREAD_UNCHANGED)
        return None if img is None else np.asarray(img)


def route_png(path: str | Path, store, plan, answer: RouteAnswer | None, *,
              candidates: bool = True, zoom: float | None = None) -> str | None:
    """Draw ``answer`` on the stored ``plan`` (name or ``PlanInfo``) of ``store`` and write
    it to ``path`` (what ``ask``/``route --png`` do). Returns a note when the plan image was
    missing and a stand-in was drawn, else None."""
    info = store.plan(plan) if isinstance(plan, str) or plan is None else plan
    model = store.load_model(info, labels=True)
    image, note = plan_image([model.source, info.image_path], model)
    write_png(path, render_route(image, model, answer, candidates=candidates, zoom=zoom))
    return note


def place_name(model: PlanModel, key: str) -> str:
    """A readable name for a route end given by node, entrance, door or space id: its own
    name, its room's name, or ``key`` itself."""
    node = model.nodes.get(key)
    if node is not None:
        if node.name:
            return node.name
        space = model.spaces.get(node.space) if node.space else None
        return space.name if space is not None and space.name else key
    if key in model.entrances:
        return model.entrances[key].name or key
    if key in model.spaces:
        return model.spaces[key].name or key
    door = model.doors.get(key)
    if door is not None:
        if door.name:
            return door.name
        rooms = [model.spaces[s].name for s in door.spaces
                 if s in model.spaces and model.spaces[s].kind == "room"]
        return f"door of {rooms[0]}" if rooms else key
    return key


def route_polyline(model: PlanModel, nodes: Sequence[str]) -> list[Point]:
    """The centre-line polyline (plan pixels) of a walk through ``nodes``, following each
    edge's own polyline (the shortest edge where two join the same nodes)."""
    by_pair = _edges_by_pair(model)
    pts: list[Point] = []
    for a, b in zip(nodes, nodes[1:]):
        edge = by_pair.get((a, b))
        if edge is None:
            seg = [model.nodes[a].px, model.nodes[b].px] if a in model.nodes and b in model.nodes else []
        else:
            seg = list(edge.polyline_px) if edge.u == a else list(reversed(edge.polyline_px))
        pts.extend(seg if not pts else seg[1:])
    return pts


def route_doors(model: PlanModel, answer: RouteAnswer) -> list[tuple[str, str]]:
    """The doors the route passes, in walking order, as ``(door id, label)`` where the label
    is ``L<n>``/``R<n>`` (``A`` for the target door when it is the door ahead): the n-th
    door on that side since the last turn step, as the text
    counts them (``doors.last_corridor = "since_last_turning"``). A door the route leaves a
    room by is not counted; the door it enters the target by is. Sides and order come from
    :func:`kbs.doors.passed_doors`, the function the engine's door count uses; the target
    door's label is the answer's own side and ordinal, so the picture never contradicts
    the text."""
    from kbs import doors as doormod

    nodes = [n for n in answer.nodes if n in model.nodes]
    index = {}
    for i, n in enumerate(nodes):
        index.setdefault(n, i)
    restarts = {index[s.node] for s in answer.steps
                if s.node in index and s.direction not in ("start", "arrive", "continue")}
    td = answer.target_door
    out = []
    # along the walked path, as the engine counted them (a building's levels: node by node)
    path = answer.waypoints_px if model.labels is not None and not answer.waypoint_levels \
        and len(nodes) == len(answer.nodes) else None
    for p in doormod.passed_doors(model, nodes, restarts, path=path):
        label = p.label
        if td is not None and p.door == td.door:
            # the door ahead is "A" (no side, no count), a side door L<n>/R<n>
            label = "A" if td.side == "ahead" else f"{td.side[0].upper()}{td.ordinal}"
        out.append((p.door, label))
    return out


# --- drawing ------------------------------------------------------------------------------

def _base(image: np.ndarray, model: PlanModel, z: float) -> np.ndarray:
    img = np.asarray(image)
    if img.ndim == 3 and img.shape[2] == 4:
        img = cv2.cvtColor(img, cv2.COLOR_BGRA2GRAY)
    elif img.ndim == 3:
        img = cv2.cvtColor(img, cv2.COLOR_BGR2GRAY)
    if img.dtype != np.uint8:
        img = cv2.normalize(img, None, 0, 255, cv2.NORM_MINMAX).astype(np.uint8)
    rows, cols = picture_size(model.shape, z)
    # resize first, tint after: the tint then costs the picture's pixels, not the plan's
    if tuple(img.shape[:2]) != (rows, cols):
        img = cv2.resize(img, (cols, rows), interpolation=cv2.INTER_NEAREST if z >= 1
                         else cv2.INTER_AREA)
    # soften the drawing so the map's colours stand out; walls stay dark
    grey = (96 + img.astype(np.float32) * (159 / 255)).astype(np.uint8)
    base = cv2.cvtColor(grey, cv2.COLOR_GRAY2BGR)
    labels = model.labels
    if labels is not None:
        labels = np.asarray(labels)
        lut = np.zeros(int(labels.max()) + 1 if labels.size else 1, np.uint8)
        for sp in model.spaces.values():
            if 0 < sp.label < lut.size:
                lut[sp.label] = 1 if sp.kind == "room" else 2
        cls = lut[np.clip(labels, 0, lut.size - 1)]
        if cls.shape != (rows, cols):
            cls = cv2.resize(cls, (cols, rows), interpolation=cv2.INTER_NEAREST)
        for value, tint in ((1, ROOM_TINT_BGR), (2, CORRIDOR_TINT_BGR)):
            m = cls == value
            base[m] = (base[m] * (1 - TINT_ALPHA) + np.array(tint) * TINT_ALPHA).astype(np.uint8)
    return np.ascontiguousarray(base)


def _text_scale(z: float, shape: Sequence[int]) -> float:
    # symbols grow with the enlargement and, for big pictures, with their size
    side = max(shape[0], shape[1]) * z
    return max(1.0, side / 900) if z <= 1 else max(1.0, z / 1.5)


def _fixed(pts: Iterable[Point], z: int) -> np.ndarray:
    return np.array([[round(c * _ONE), round(r * _ONE)] for c, r in
                     (to_picture(p, z) for p in pts)], np.int32)


def _draw_polyline(img, pts, z, colour, thickness):
    pts = list(pts)
    if len(pts) >= 2:
        cv2.polylines(img, [_fixed(pts, z)], False, colour, int(thickness), cv2.LINE_AA, _SHIFT)


def _draw_axis(img, model, z, scale):
    t = max(1, round(scale))
    polys = [_fixed(e.polyline_px, z) for e in model.edges.values() if len(e.polyline_px) >= 2]
    if polys:
        # crisp, not anti-aliased: a one-pixel centre line is exactly where it is drawn
        cv2.polylines(img, polys, False, AXIS_BGR, t, cv2.LINE_8, _SHIFT)


def _draw_candidates(img, model, answer, z, scale):
    others = [c for c in answer.candidates if not c.chosen and len(c.nodes) >= 2]
    if not others:
        return
    layer = img.copy()
    for c in others:
        _draw_polyline(layer, route_polyline(model, c.nodes), z, CANDIDATE_BGR,
                       max(2, round(3 * scale)))
    cv2.addWeighted(layer, CANDIDATE_ALPHA, img, 1 - CANDIDATE_ALPHA, 0, dst=img)


def _draw_nodes(img, model, z, scale, answer):
    r = max(3, round(3.5 * scale))
    for node in model.nodes.values():
        colour = NODE_BGR.get(node.kind)
        if colour is None:
            continue
        c, rr = to_picture(node.px, z)
        centre = (round(c * _ONE), round(rr * _ONE))
        if node.kind == "junction":
            h = r * _ONE
            cv2.rectangle(img, (centre[0] - h, centre[1] - h), (centre[0] + h, centre[1] + h),
                          colour, -1, cv2.LINE_AA, _SHIFT)
        elif node.kind == "door":
            _diamond(img, (c, rr), r + 1, colour)
        else:
            cv2.circle(img, centre, r * _ONE, colour, -1, cv2.LINE_AA, _SHIFT)
    # door openings themselves, a short tick across each
    for door in model.doors.values():
        c, rr = to_picture(door.centre_px, z)
        cv2.circle(img, (round(c * _ONE), round(rr * _ONE)), max(2, r - 1) * _ONE,
                   NODE_BGR["door"], max(1, round(scale)), cv2.LINE_AA, _SHIFT)
    # names, small, at their label points: every room's on the map alone; on a route
    # picture only the start's and the target's (a blueprint prints the others itself)
    fs = 0.35 * scale
    named = [(s.name, s.label_px, s.node) for s in model.spaces.values()
             if s.kind == "room" and s.name]
    named += [(e.name, e.px, e.node) for e in model.entrances.values() if e.name]
    if not model.entrances:
        named += [(n.name, n.px, n.id) for n in model.nodes.values()
                  if n.kind == "entrance" and n.name]
    ends = set(answer.nodes[:1] + answer.nodes[-1:]) if answer is not None else None
    for name, p, nid in named:
        if ends is not None and nid not in ends:
            continue
        c, rr = to_picture(p, z)
        if ends is None:
            _text(img, name, (c + r + 2, rr - r - 2), fs, (60, 60, 60), 1)
        else:
            _label_box(img, name, (c, rr + 14 * scale), 0.45 * scale, (40, 40, 40))


def _draw_route_doors(img, model, answer, z, scale):
    fs = 0.42 * scale
    by_pair = _edges_by_pair(model)
    nodes = answer.nodes
    entered = {a for a, b in zip(nodes, nodes[1:])
               if (e := by_pair.get((a, b))) is not None and e.kind == "doorway"}
    for door_id, label in route_doors(model, answer):
        door = model.doors[door_id]
        node = model.nodes.get(door.node) if door.node else None
        c, r = to_picture(door.centre_px, z)
        if node is not None:
            nc, nr = to_picture(node.px, z)
            dx, dy = c - nc, r - nr
            n = math.hypot(dx, dy) or 1.0
            dx, dy = dx / n, dy / n
            if door.node in entered:
                dx, dy = -dy, dx  # the route goes through this door: label beside it
                c, r = c + dx * 16 * scale, r + dy * 16 * scale
            else:  # beyond the door, away from the route
                c, r = c + dx * 10 * scale, r + dy * 10 * scale
        _label_box(img, label, (c, r), fs, (0, 90, 200))


#: The mark of a door the route goes through that the plan's source declares where its
#: drawing shows wall (tagged ``not drawn``): a red label, a colour no other label uses.
NOT_DRAWN_BGR = (0, 0, 200)
NOT_DRAWN_LABEL = "not drawn"


def not_drawn_doors(model: PlanModel, answer: RouteAnswer) -> list[str]:
    """Ids of the doors ``answer`` goes through (or starts or ends at) on ``model`` that are
    tagged ``not drawn`` (:func:`kbs.explain.doors_through`, what the text's notes use)."""
    from kbs.building import split
    from kbs.explain import NOT_DRAWN_TAG, doors_through

    td = answer.target_door.door if answer.target_door is not None else None
    td = split(td)[1] if td else None      # a building route's door is "L1/D4"
    space_of = {k: n.space for k, n in model.nodes.items()}
    return [d.id for d in doors_through(answer.nodes, space_of, model.doors.values(), td)
            if NOT_DRAWN_TAG in d.tags]


def _draw_not_drawn_doors(img, model, answer, z, scale):
    """A red ``not drawn`` label on the side of the door opposite its node (its L/R label
    is beside or beyond it), and a red cross over the opening."""
    fs = 0.42 * scale
    for door_id in not_drawn_doors(model, answer):
        door = model.doors[door_id]
        c, r = to_picture(door.centre_px, z)
        node = model.nodes.get(door.node) if door.node else None
        dx, dy = (0.0, -1.0)
        if node is not None:
            nc, nr = to_picture(node.px, z)
            n = math.hypot(c - nc, r - nr)
            if n > 0:
                dx, dy = (c - nc) / n, (r - nr) / n
        half = max(4.0, 0.5 * door.width_m / model.scale.m_per_px * z)
        t = max(1, round(2 * scale))
        for sx in (-1, 1):
            a = (c - half * 0.7, r - sx * half * 0.7)
            b = (c + half * 0.7, r + sx * half * 0.7)
            cv2.line(img, tuple(round(v * _ONE) for v in a), tuple(round(v * _ONE) for v in b),
                     NOT_DRAWN_BGR, t, cv2.LINE_AA, _SHIFT)
        _label_box(img, NOT_DRAWN_LABEL, (c - dy * 22 * scale, r + dx * 22 * scale), fs,
                   NOT_DRAWN_BGR)


def step_places(model, answer) -> list:
    """Where each step's number is drawn (plan pixels ``(col, row)``, None: not drawn): at its
    node, but a step at a room the route passes through (its node a room between the
    route's ends) at the walked point the steps' distances put it, the sum of the steps
    before it along ``waypoints_px`` (the walked path of a one-plan answer): where the walk
    turns in the room, not at the room's label point (docs/angles.md, "Where a turn inside a
    room is told")."""
    ends = set(answer.nodes[:1]) | set(answer.nodes[-1:])
    wp = np.asarray(answer.waypoints_px, dtype=float).reshape(-1, 2)
    walked = model.labels is not None and not answer.waypoint_levels and len(wp) >= 2
    cum = np.r_[0.0, np.cumsum(np.hypot(*np.diff(wp, axis=0).T))] * model.scale.m_per_px \
        if walked else None
    out, at_m = [], 0.0
    for step in answer.steps:
        node = model.nodes.get(step.node) if step.node else None
        p = None if node is None else tuple(map(float, node.px))
        if node is not None and walked and node.kind == "room" and step.node not in ends:
            p = (float(np.interp(at_m, cum, wp[:, 0])), float(np.interp(at_m, cum, wp[:, 1])))
        out.append(p)
        at_m += float(step.distance_m or 0.0)
    return out


def _draw_steps(img, model, answer, z, scale):
    fs = 0.45 * scale
    placed: list[tuple[float, float]] = []
    gap = 20 * scale  # about a disc's width
    for i, at in enumerate(step_places(model, answer), 1):
        if at is None:
            continue
        c, r = to_picture(at, z)
        # beside the node (which stays visible), on the diagonal farthest from the discs
        # already drawn, so the numbers of short steps do not cover each other
        spots = [(c + dx * 10 * scale, r + dy * 10 * scale)
                 for dx, dy in ((-1, -1), (1, -1), (-1, 1), (1, 1), (-2, 0), (2, 0))]
        best = max(spots, key=lambda p: min((math.dist(p, q) for q in placed), default=1e9))
        if placed and min(math.dist(best, q) for q in placed) < gap:
            best = max(spots, key=lambda p: min(math.dist(p, q) for q in placed))
        placed.append(best)
        _disc_label(img, str(i), best, fs)


def _draw_ends(img, model, answer, z, scale):
    """Rings around the start (magenta) and the target (red); their names are in the panel."""
    for name, p, colour in (
        (answer.origin, answer.waypoints_px[0] if answer.waypoints_px else None, (200, 0, 200)),
        (answer.target, answer.waypoints_px[-1] if answer.waypoints_px else None, (0, 0, 200)),
    ):
        if p is None:
            continue
        c, r = to_picture(p, z)
        cv2.circle(img, (round(c * _ONE), round(r * _ONE)), round(7 * scale) * _ONE, colour,
                   max(2, round(2 * scale)), cv2.LINE_AA, _SHIFT)


def _diamond(img, centre, r, colour):
    c, rr = centre
    pts = np.array([[c, rr - r], [c + r, rr], [c, rr + r], [c - r, rr]]) * _ONE
    cv2.fillPoly(img, [pts.round().astype(np.int32)], colour, cv2.LINE_AA, _SHIFT)


def _text(img, text, org, fs, colour, thickness=1):
    (w, h), _ = cv2.getTextSize(text, _FONT, fs, thickness)
    # keep it inside the picture
    org = (int(round(min(max(org[0], 2), img.shape[1] - w - 2))),
           int(round(min(max(org[1], h + 2), img.shape[0] - 4))))
    # a white halo: the same strokes shifted a pixel each way (a thicker stroke would widen
    # every glyph's advance, and the halo would run ahead of the text as a ghost letter)
    for dx, dy in ((-1, -1), (0, -1), (1, -1), (-1, 0), (1, 0), (-1, 1), (0, 1), (1, 1)):
        cv2.putText(img, text, (org[0] + dx, org[1] + dy), _FONT, fs, (255, 255, 255),
                    thickness, cv2.LINE_AA)
    cv2.putText(img, text, org, _FONT, fs, colour, thickness, cv2.LINE_AA)


def _label_box(img, text, centre, fs, colour):
    (w, h), base = cv2.getTextSize(text, _FONT, fs, 1)
    x0, y0 = int(round(centre[0] - w / 2)) - 2, int(round(centre[1] - h / 2)) - 2
    x0 = min(max(x0, 0), img.shape[1] - w - 5)
    y0 = min(max(y0, 0), img.shape[0] - h - base - 3)
    cv2.rectangle(img, (x0, y0), (x0 + w + 4, y0 + h + base + 2), (255, 255, 255), -1)
    cv2.rectangle(img, (x0, y0), (x0 + w + 4, y0 + h + base + 2), colour, 1)
    cv2.putText(img, text, (x0 + 2, y0 + h + 2), _FONT, fs, colour, 1, cv2.LINE_AA)


def _disc_label(img, text, centre, fs):
    (w, h), _ = cv2.getTextSize(text, _FONT, fs, 1)
    rad = max(w, h) // 2 + 4
    c = (int(round(centre[0])), int(round(centre[1])))
    cv2.circle(img, c, rad, STEP_BGR, -1, cv2.LINE_AA)
    cv2.circle(img, c, rad, (255, 255, 255), 1, cv2.LINE_AA)
    cv2.putText(img, text, (c[0] - w // 2, c[1] + h // 2), _FONT, fs, (255, 255, 255), 1,
                cv2.LINE_AA)


# --- the panel: legend, scale bar, steps ----------------------------------------------------

def panel_scale(plan_rows: int) -> int:
    """How many times the panel is enlarged beside a plan area ``plan_rows`` high: 1 up to
    1500 rows, so the legend stays legible next to a big plan; the panel is
    ``PANEL_WIDTH * panel_scale`` wide."""
    return max(1, int(plan_rows) // 1000) if plan_rows > 1500 else 1


def _panel(model: PlanModel, answer: RouteAnswer | None, z: float, plan_rows: int) -> np.ndarray:
    k = panel_scale(plan_rows)
    # one pixel of the small panel is k picture pixels: its scale bar is drawn at z / k
    panel = _panel_at(model, answer, z / k, -(-plan_rows // k))
    if k > 1:  # drawn small and enlarged: the scale bar was drawn for the enlargement
        panel = cv2.resize(panel, None, fx=k, fy=k, interpolation=cv2.INTER_LINEAR)
    return panel


def _panel_at(model: PlanModel, answer: RouteAnswer | None, z: float,
              plan_rows: int) -> np.ndarray:
    w = PANEL_WIDTH
    lines: list[tuple] = []  # (kind, payload)
    title = model.name
    lines.append(("title", title))
    if answer is not None:
        lines.append(("text", f"{place_name(model, answer.origin)} -> "
                              f"{place_name(model, answer.target)}"))
        lines.append(("text", f"{answer.length_m:.1f} m, {answer.turns} turning"
                              f"{'' if answer.turns == 1 else 's'}"))
    lines.append(("gap", None))
    if answer is not None:
        lines.append(("line", (ROUTE_BGR, 4, "chosen route")))
        if any(not c.chosen for c in answer.candidates):
            lines.append(("line", (_faint(CANDIDATE_BGR), 3, "other candidates")))
    lines.append(("line", (AXIS_BGR, 1, "medial axis (centre lines)")))
    lines.append(("swatch", (_tint(CORRIDOR_TINT_BGR), "corridor (walkable)")))
    lines.append(("swatch", (_tint(ROOM_TINT_BGR), "room (walkable)")))
    kinds_present = {n.kind for n in model.nodes.values()}
    for kind, text in (("junction", "junction"), ("turning", "turning"),
                       ("door", "door (on the centre line)"), ("room", "room centre"),
                       ("entrance", "entrance / start place"), ("dead_end", "dead end")):
        if kind in kinds_present:
            lines.append(("node", (kind, text)))
    if answer is not None:
        lines.append(("step", "step number (see below)"))
        ahead = answer.target_door is not None and answer.target_door.side == "ahead"
        lines.append(("door_label", "L1/R1: doors passed, per side"
                      + ("; A ahead" if ahead else "")))
        if not_drawn_doors(model, answer):
            lines.append(("not_drawn", "declared door, the drawing has wall"))
    lines.append(("gap", None))
    lines.append(("scale", None))
    if answer is not None:
        lines.append(("gap", None))
        for i, s in enumerate(answer.steps, 1):
            for j, part in enumerate(_wrap(f"{i}. {s.text}", w - 24, 0.4)):
                lines.append(("text", ("   " if j else "") + part))

    height = 20 + sum(24 if k in ("title",) else 10 if k == "gap" else 20 for k, _ in lines)
    panel = np.full((max(height + 10, plan_rows), w, 3), 255, np.uint8)
    cv2.line(panel, (0, 0), (0, panel.shape[0] - 1), (200, 200, 200), 1)
    y = 22
    x = 14
    for kind, payload in lines:
        if kind == "title":
            cv2.putText(panel, payload[:30], (x, y), _FONT, 0.6, (0, 0, 0), 1, cv2.LINE_AA)
            y += 24
            continue
        if kind == "gap":
            y += 10
            continue
        if kind == "text":
            cv2.putText(panel, payload, (x, y), _FONT, 0.4, (30, 30, 30), 1, cv2.LINE_AA)
        elif kind == "line":
            colour, t, text = payload
            cv2.line(panel, (x, y - 5), (x + 30, y - 5), colour, t, cv2.LINE_AA)
            cv2.putText(panel, text, (x + 40, y), _FONT, 0.4, (30, 30, 30), 1, cv2.LINE_AA)
        elif kind == "swatch":
            colour, text = payload
            cv2.rectangle(panel, (x, y - 12), (x + 30, y + 1), colour, -1)
            cv2.rectangle(panel, (x, y - 12), (x + 30, y + 1), (160, 160, 160), 1)
            cv2.putText(panel, text, (x + 40, y), _FONT, 0.4, (30, 30, 30), 1, cv2.LINE_AA)
        elif kind == "node":
            nk, text = payload
            col = NODE_BGR[nk]
            cx, cy = x + 15, y - 5
            if nk == "junction":
                cv2.rectangle(panel, (cx - 4, cy - 4), (cx + 4, cy + 4), col, -1)
            elif nk == "door":
                _diamond(panel, (cx, cy), 5, col)
            else:
                cv2.circle(panel, (cx, cy), 4, col, -1, cv2.LINE_AA)
            cv2.putText(panel, text, (x + 40, y), _FONT, 0.4, (30, 30, 30), 1, cv2.LINE_AA)
        elif kind == "step":
            _disc_label(panel, "1", (x + 15, y - 5), 0.4)
            cv2.putText(panel, payload, (x + 40, y), _FONT, 0.4, (30, 30, 30), 1, cv2.LINE_AA)
        elif kind == "door_label":
            _label_box(panel, "L1", (x + 15, y - 5), 0.4, (0, 90, 200))
            cv2.putText(panel, payload, (x + 40, y), _FONT, 0.4, (30, 30, 30), 1, cv2.LINE_AA)
        elif kind == "not_drawn":
            _label_box(panel, NOT_DRAWN_LABEL, (x + 33, y - 5), 0.4, NOT_DRAWN_BGR)
            cv2.putText(panel, payload, (x + 75, y), _FONT, 0.4, (30, 30, 30), 1, cv2.LINE_AA)
        elif kind == "scale":
            _scale_bar(panel, (x, y), model.scale.m_per_px / z, w - 2 * x)
        y += 20
    return panel


def _scale_bar(panel, org, m_per_picture_px, max_px):
    """A bar of a round number of metres, about half the panel wide."""
    target_m = 0.5 * max_px * m_per_picture_px
    length_m = _round_length(target_m)
    px = int(round(length_m / m_per_picture_px))
    x, y = org
    cv2.rectangle(panel, (x, y - 8), (x + px, y - 2), (0, 0, 0), -1)
    half = px // 2
    cv2.rectangle(panel, (x + 1, y - 7), (x + half, y - 3), (255, 255, 255), -1)
    label = f"{length_m:g} m"
    cv2.putText(panel, label, (x + px + 8, y), _FONT, 0.4, (0, 0, 0), 1, cv2.LINE_AA)


def _round_length(m: float) -> float:
    """The largest 1, 2 or 5 times a power of ten not above ``m`` (at least a tiny one)."""
    if m <= 0:
        return 1.0
    e = math.floor(math.log10(m))
    for f in (5, 2, 1):
        if f * 10 ** e <= m:
            return float(f * 10 ** e)
    return float(10 ** e)


def _wrap(text: str, width_px: int, fs: float) -> list[str]:
    words, out, cur = text.split(), [], ""
    for word in words:
        trial = f"{cur} {word}".strip()
        if cv2.getTextSize(trial, _FONT, fs, 1)[0][0] > width_px and cur:
            out.append(cur)
            cur = word
        else:
            cur = trial
    if cur:
        out.append(cur)
    return out


def _faint(colour):
    return tuple(int(round(c * CANDIDATE_ALPHA + 255 * (1 - CANDIDATE_ALPHA))) for c in colour)


def _tint(colour):
    grey = 96 + 159  # the softened white of the plan
    return tuple(int(grey * (1 - TINT_ALPHA) + c * TINT_ALPHA) for c in colour)


# --- graph helpers -----------------------------------------------------------------------

def _edges_by_pair(model: PlanModel) -> dict[tuple[str, str], Edge]:
    best: dict[tuple[str, str], Edge] = {}
    for e in model.edges.values():
        for key in ((e.u, e.v), (e.v, e.u)):
            if key not in best or e.length_m < best[key].length_m:
                best[key] = e
    return best


def level_part(answer: RouteAnswer, level: str) -> RouteAnswer:
    """The stretch of a route between levels (``answer.waypoint_levels`` set) that lies on
    ``level``, in that level's own ids, for drawing on its plan; its steps keep their
    numbers (the steps of other levels are not drawn here)."""
    from dataclasses import replace

    from kbs.building import split

    def own(key):
        lv, k = split(key)
        return k if lv == level else None

    keep = [i for i, lv in enumerate(answer.waypoint_levels) if lv == level]
    nodes = tuple(k for k in (own(n) for n in answer.nodes) if k)
    steps = tuple(replace(s, node=own(s.node) or s.node) if s.node else s for s in answer.steps)
    last = split(answer.target)[0] == level
    # the target door in the level's own ids too, so its label (L<n>/R<n>/A) is the text's
    td = answer.target_door
    td = replace(td, door=own(td.door) or td.door) if last and td is not None else None
    return replace(answer, nodes=nodes, origin=nodes[0] if nodes else answer.origin,
                   target=nodes[-1] if nodes else answer.target,
                   waypoints_px=tuple(answer.waypoints_px[i] for i in keep),
                   waypoints_m=tuple(answer.waypoints_m[i] for i in keep), steps=steps,
                   target_door=td, candidates=(),
                   waypoint_levels=())


def building_route_png(path: str | Path, store, answer: RouteAnswer, *,
                       zoom: float | None = None) -> str | None:
    """Draw a route between levels of a building: each level's stretch on that level's
    plan, the pictures one below the other in walking order, the step numbers those of the
    text. Returns a note when a plan image was missing (a stand-in was drawn)."""
    info = store.plan(answer.plan)
    by_level = {p.level: p for p in store.levels(info.building)}
    pictures, notes = [], []
    for level in dict.fromkeys(answer.waypoint_levels):
        lv_info = by_level[level]
        model = store.load_model(lv_info, labels=True)
        image, note = plan_image([model.source, lv_info.image_path], model)
        if note:
            notes.append(note)
        pictures.append(render_route(image, model, level_part(answer, level), candidates=False,
                                     zoom=zoom))
    width = max(p.shape[1] for p in pictures)
    out = np.full((sum(p.shape[0] for p in pictures), width, 3), 255, np.uint8)
    row = 0
    for p in pictures:
        out[row:row + p.shape[0], :p.shape[1]] = p
        row += p.shape[0]
    write_png(path, out)
    return "; ".join(notes) or None
