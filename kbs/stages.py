"""Developer views of the paper's stages (its Figs. 2-7), one picture a stage.

* :func:`freespace_view` (Fig. 2, "finding border pixels"): walls black, free space white,
  the walkable region tinted, its border pixels blue, doorways green.
* :func:`centrelines_view` (Figs. 3, 5, 6): the medial axis of the walkable space over the
  free space, each centre pixel coloured by its clearance (half-width): dark = narrow.
* :func:`turnings_view`: the simplified centre lines with the nodes found on them:
  junctions, turnings and dead ends red, as the paper marks them, door nodes orange.
* :func:`labelled_view` (Fig. 7, "labelled medial axis with nodes on red"): every space in
  its own colour, the centre-line graph with its edges coloured by corridor, nodes red, doors
  with the side (L/R, walking the edge u -> v) and node ids.

All take plan pixel arrays (``(rows, cols)``, ``(col, row)`` points, origin top-left) and
return a BGR ``uint8`` picture of the plan's size times ``zoom``. :func:`stage_arrays` gets
the arrays for a plan: from perception's own stage functions when the plan file is at hand
(this is a developer tool, so it may import them), else from the stored model alone.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import cv2
import numpy as np

from kbs import render
from cognitive_map import PlanModel

STAGES = ("freespace", "centrelines", "turnings", "labelled")

BORDER_BGR = (220, 90, 0)
DOORWAY_BGR = (0, 200, 0)
WALKABLE_BGR = (200, 235, 200)


@dataclass
class StageArrays:
    """Pixel arrays of the stages, all of the plan's shape (rows, cols).

    ``free``: free space (bool); ``walkable``: the region the graph was built in (bool);
    ``axis``: medial-axis pixels (bool); ``clearance_px``: the distance of each pixel to the
    nearest wall, in pixels (float); ``doorways``: doorway pixels (bool) or None.
    ``origin`` says where they came from (``perception`` or ``model``).
    """

    free: np.ndarray
    walkable: np.ndarray
    axis: np.ndarray
    clearance_px: np.ndarray
    doorways: np.ndarray | None = None
    origin: str = "model"


def border_pixels(region: np.ndarray) -> np.ndarray:
    """The pixels of ``region`` (bool) with a 4-neighbour outside it: the paper's border."""
    region = region.astype(bool)
    inner = cv2.erode(region.astype(np.uint8), np.ones((3, 3), np.uint8),
                      borderType=cv2.BORDER_CONSTANT, borderValue=0).astype(bool)
    return region & ~inner


def freespace_view(image: np.ndarray, arrays: StageArrays, *, zoom: float = 1) -> np.ndarray:
    """Fig. 2: free space white, walls black, walkable region tinted, border pixels blue,
    doorways green."""
    size = render.picture_size(arrays.free.shape, zoom)
    out = np.zeros(size + (3,), np.uint8)
    out[_fit(arrays.free, zoom)] = (255, 255, 255)
    out[_fit(arrays.walkable, zoom)] = WALKABLE_BGR
    if arrays.doorways is not None:
        out[_fit(arrays.doorways, zoom, thin=True)] = DOORWAY_BGR
    out[_fit(border_pixels(arrays.walkable), zoom, thin=True)] = BORDER_BGR
    return out


def centrelines_view(image: np.ndarray, arrays: StageArrays, *, zoom: float = 1) -> np.ndarray:
    """Figs. 3-6: the medial axis over the free space, coloured by clearance (turbo colour
    map from 0 to the widest half-width: blue narrow, red wide)."""
    out = _plan_grey(image, arrays.free.shape, light=True, zoom=zoom)
    walk = _fit(arrays.walkable, zoom)
    out[walk] = (out[walk] * 0.6 + np.array(WALKABLE_BGR) * 0.4).astype(np.uint8)
    axis = arrays.axis.astype(bool)
    if axis.any():
        rows, cols = np.nonzero(axis)
        c = arrays.clearance_px[rows, cols]
        top = max(float(c.max()), 1.0)
        lut = cv2.applyColorMap(np.arange(256, dtype=np.uint8).reshape(-1, 1), cv2.COLORMAP_TURBO)
        # one pixel wide is hard to see: each centre pixel is drawn as a 3 x 3 dot (in
        # picture pixels), keeping the colour of the widest clearance under it
        code = _scatter_max(arrays.free.shape, rows, cols,
                            np.clip(c / top * 254, 0, 254).astype(np.uint8) + 1, zoom)
        code = cv2.dilate(code, np.ones((3, 3), np.uint8))
        m = code > 0
        out[m] = lut[code[m] - 1, 0]
        _caption(out, f"clearance 0 .. {top:.0f} px (blue .. red)")
    return out


def turnings_view(image: np.ndarray, arrays: StageArrays, model: PlanModel, *,
                  zoom: float = 1) -> np.ndarray:
    """The raw medial axis (grey) under the simplified centre-line edges (teal) and the
    nodes: junctions (squares), turnings and dead ends red, doors orange."""
    out = _plan_grey(image, arrays.free.shape, light=True, zoom=zoom)
    rows, cols = np.nonzero(arrays.axis)
    out[_scatter_max(arrays.free.shape, rows, cols, np.ones(rows.size, np.uint8), zoom) > 0] = \
        (150, 150, 150)
    for e in model.edges.values():
        render._draw_polyline(out, e.polyline_px, zoom, render.AXIS_BGR, 1)
    k = render._text_scale(zoom, arrays.free.shape)
    r = int(max(2, round(zoom + 1), round(2.5 * k)))
    for n in model.nodes.values():
        colour = {"junction": (0, 0, 230), "turning": (0, 0, 230), "dead_end": (0, 0, 150),
                  "door": render.NODE_BGR["door"]}.get(n.kind)
        if colour is None:
            continue
        c, rr = (int(round(v)) for v in render.to_picture(n.px, zoom))
        if n.kind == "junction":
            cv2.rectangle(out, (c - r, rr - r), (c + r, rr + r), colour, -1)
        elif n.kind == "dead_end":
            cv2.circle(out, (c, rr), r, colour, 1, cv2.LINE_AA)
        else:
            cv2.circle(out, (c, rr), r, colour, -1, cv2.LINE_AA)
    counts = {k: sum(n.kind == k for n in model.nodes.values())
              for k in ("junction", "turning", "dead_end", "door")}
    _caption(out, ", ".join(f"{v} {k.replace('_', ' ')}s" for k, v in counts.items()))
    return out


def labelled_view(image: np.ndarray, model: PlanModel, *, zoom: float = 1) -> np.ndarray:
    """Fig. 7: spaces in distinct pale colours, edges coloured by corridor, nodes red with
    their ids, doors with their side (L/R seen walking their edge from u to v)."""
    shape = tuple(model.shape[:2])
    out = _plan_grey(image, shape, light=True, zoom=zoom)
    if model.labels is not None:
        labels = _fit(np.asarray(model.labels), zoom)
        pal = _palette(int(labels.max()) + 1)
        m = labels > 0
        out[m] = (out[m] * 0.45 + pal[labels[m]] * 0.55).astype(np.uint8)
    corridors = sorted({e.corridor or "" for e in model.edges.values()})
    cpal = _palette(len(corridors) + 1, pale=False)
    for e in model.edges.values():
        colour = tuple(int(v) for v in cpal[corridors.index(e.corridor or "") + 1])
        if e.kind != "corridor":
            colour = (90, 90, 90)
        render._draw_polyline(out, e.polyline_px, zoom, colour,
                              int(max(1, round(zoom), round(render._text_scale(zoom, shape)))))
    k = render._text_scale(zoom, shape)  # symbols and text grow with the picture
    fs = 0.35 * k
    rad = int(max(2, round(2.5 * k)))
    room_of = {s.node: s.name for s in model.spaces.values() if s.node}
    for nid, n in model.nodes.items():
        if n.kind == "waypoint":
            continue
        c, rr = (int(round(v)) for v in render.to_picture(n.px, zoom))
        cv2.circle(out, (c, rr), rad, (0, 0, 230), -1, cv2.LINE_AA)
        if n.kind == "room":  # a room node is known by its room's name
            render._text(out, room_of.get(nid) or n.name or nid, (c + 4 * k, rr + 12 * k), fs,
                         (40, 40, 40), max(1, round(k / 2)))
        elif n.kind != "door":
            render._text(out, nid, (c + 4 * k, rr - 4 * k), fs, (0, 0, 150), max(1, round(k / 2)))
    for d in model.doors.values():
        c, rr = (int(round(v)) for v in render.to_picture(d.centre_px, zoom))
        cv2.circle(out, (c, rr), rad, render.NODE_BGR["door"], max(1, round(k)), cv2.LINE_AA)
        if d.side:
            render._text(out, d.side[0].upper(), (c + 3 * k, rr + 10 * k), fs, (0, 90, 200))
    _caption(out, f"{len(model.nodes)} nodes, {len(model.edges)} edges, "
                  f"{len(model.doors)} doors, {len(model.spaces)} spaces")
    return out


def stage_picture(stage: str, image: np.ndarray, model: PlanModel,
                  arrays: StageArrays | None = None, *, zoom: float | None = None) -> np.ndarray:
    """The picture of ``stage`` (one of :data:`STAGES`) for a plan; ``arrays`` default to
    :func:`stage_arrays_for` (computed only for the stages that show them)."""
    if stage not in STAGES:
        from kbs.errors import UserError
        raise UserError(f"unknown stage {stage!r}; choose one of {', '.join(STAGES)}")
    z = render.zoom_for(model.shape) if zoom is None else zoom
    if stage == "labelled":
        return labelled_view(image, model, zoom=z)
    arrays = arrays or stage_arrays_for(image, model)
    views: dict[str, Callable] = {
        "freespace": lambda: freespace_view(image, arrays, zoom=z),
        "centrelines": lambda: centrelines_view(image, arrays, zoom=z),
        "turnings": lambda: turnings_view(image, arrays, model, zoom=z),
    }
    return views[stage]()


def stage_arrays(image: np.ndarray, model: PlanModel) -> StageArrays:
    """Stage arrays recovered from a stored model and its plan image alone: free space
    from the image (Otsu), the walkable region from the space labels, the medial axis from
    the centre-line edges, clearance from the distance transform of the free space."""
    grey = _grey(image, model.shape)
    _, free = cv2.threshold(grey, 0, 255, cv2.THRESH_BINARY + cv2.THRESH_OTSU)
    free = free > 0
    walkable = (np.asarray(model.labels) > 0) if model.labels is not None else free
    free |= walkable
    axis = np.zeros(free.shape, np.uint8)
    for e in model.edges.values():
        if e.kind == "corridor" and len(e.polyline_px) >= 2:
            pts = np.round(np.array(e.polyline_px)).astype(np.int32)
            cv2.polylines(axis, [pts], False, 1, 1)
    clearance = cv2.distanceTransform(free.astype(np.uint8), cv2.DIST_L2, 5)
    return StageArrays(free, walkable, axis.astype(bool) & free, clearance, None, "model")


# --- helpers ------------------------------------------------------------------------------

def _grey(image: np.ndarray, shape) -> np.ndarray:
    img = np.asarray(image)
    if img.ndim == 3:
        img = cv2.cvtColor(img, cv2.COLOR_BGRA2GRAY if img.shape[2] == 4 else cv2.COLOR_BGR2GRAY)
    if img.dtype != np.uint8:
        img = cv2.normalize(img, None, 0, 255, cv2.NORM_MINMAX).astype(np.uint8)
    if tuple(img.shape[:2]) != tuple(shape[:2]):
        img = cv2.resize(img, (shape[1], shape[0]), interpolation=cv2.INTER_AREA)
    return img


def _plan_grey(image, shape, light=False, zoom: float = 1) -> np.ndarray:
    """The plan in grey as a BGR picture of :func:`render.picture_size` ``(shape, zoom)``."""
    g = _grey(image, shape)
    rows, cols = render.picture_size(shape, zoom)
    if g.shape != (rows, cols):
        g = cv2.resize(g, (cols, rows), interpolation=cv2.INTER_NEAREST if zoom > 1
                       else cv2.INTER_AREA)
    if light:
        g = (128 + g.astype(np.float32) * (127 / 255)).astype(np.uint8)
    return cv2.cvtColor(g, cv2.COLOR_GRAY2BGR)


def _fit(a: np.ndarray, zoom: float, *, thin: bool = False) -> np.ndarray:
    """A plan-sized mask or label array at picture size: nearest neighbour, except that a
    reduced ``thin`` mask (borders, doorways) keeps a pixel wherever any of its plan pixels
    is set, so one-pixel lines do not vanish."""
    rows, cols = render.picture_size(a.shape[:2], zoom)
    if a.shape[:2] == (rows, cols):
        return a
    if thin and zoom < 1:
        return cv2.resize(a.astype(np.uint8) * 255, (cols, rows),
                          interpolation=cv2.INTER_AREA) > 0
    # nearest by index (works for any dtype, int32 labels included)
    ri = np.clip(np.round((np.arange(rows) + 0.5) / zoom - 0.5).astype(np.int64), 0, a.shape[0] - 1)
    ci = np.clip(np.round((np.arange(cols) + 0.5) / zoom - 0.5).astype(np.int64), 0, a.shape[1] - 1)
    return a[ri[:, None], ci[None, :]]


def _scatter_max(plan_shape, rows, cols, values, zoom: float) -> np.ndarray:
    """A uint8 picture (:func:`render.picture_size` of ``plan_shape`` at ``zoom``) holding
    ``values`` at plan pixels ``(rows, cols)``, the largest where several meet."""
    if zoom >= 1:
        plan = np.zeros(tuple(plan_shape[:2]), np.uint8)
        np.maximum.at(plan, (rows, cols), values)
        return _fit(plan, zoom)
    size = render.picture_size(plan_shape, zoom)
    out = np.zeros(size, np.uint8)
    pr = np.clip(np.round((rows + 0.5) * zoom - 0.5).astype(np.int64), 0, size[0] - 1)
    pc = np.clip(np.round((cols + 0.5) * zoom - 0.5).astype(np.int64), 0, size[1] - 1)
    np.maximum.at(out, (pr, pc), values)
    return out


def _palette(n: int, pale: bool = True) -> np.ndarray:
    """``n`` well-separated BGR colours (golden-angle hues); entry 0 black."""
    hues = (np.arange(n) * 137.508) % 180
    hsv = np.stack([hues, np.full(n, 90 if pale else 230), np.full(n, 255 if pale else 200)],
                   axis=1).astype(np.uint8).reshape(-1, 1, 3)
    pal = cv2.cvtColor(hsv, cv2.COLOR_HSV2BGR).reshape(-1, 3).astype(np.float32)
    pal[0] = 0
    return pal


def _caption(img: np.ndarray, text: str) -> None:
    k = max(1, round(max(img.shape[:2]) / 1500))
    fs = 0.45 * k
    (w, h), base = cv2.getTextSize(text, cv2.FONT_HERSHEY_SIMPLEX, fs, k)
    y = img.shape[0] - 6 * k
    cv2.rectangle(img, (2, y - h - 4 * k), (10 * k + w, y + base), (255, 255, 255), -1)
    cv2.putText(img, text, (6 * k, y), cv2.FONT_HERSHEY_SIMPLEX, fs, (0, 0, 0), k, cv2.LINE_AA)


def stage_arrays_for(image: np.ndarray, model: PlanModel) -> StageArrays:
    """The stage arrays of a plan: recomputed by perception's stage functions
    (:mod:`perception.pipeline`) from the plan image, with the stored scale, robot radius,
    entrances and space labels (what the build saw), else :func:`stage_arrays` from the
    stored model alone."""
    try:
        return _perception_arrays(image, model)
    except Exception:  # noqa: BLE001 - a developer view falls back to what the model holds
        return stage_arrays(image, model)


def _map_spec_for(source: str):
    """The ROS map YAML next to an occupancy image ``source`` whose ``image`` it is."""
    import os

    from perception.loading import load_map_yaml

    folder = os.path.dirname(os.path.abspath(source))
    for name in sorted(os.listdir(folder)):
        if name.lower().endswith((".yaml", ".yml")):
            try:
                spec = load_map_yaml(os.path.join(folder, name))
            except Exception:  # noqa: BLE001 - annotations, buildings: not a map YAML
                continue
            if os.path.abspath(spec.image) == os.path.abspath(source):
                return spec
    return None


def _perception_arrays(image: np.ndarray, model: PlanModel) -> StageArrays:
    from perception import pipeline

    m = model.scale.m_per_px
    style = None
    if model.source and model.source.endswith(".building.yaml") and model.level:
        # an Open-RMF level was perceived from the YAML's geometry, not from its drawing
        from perception.rmf import level_plan, read_building

        image, _, style = level_plan(read_building(model.source), model.level)
    spec = _map_spec_for(model.source) if model.source and style is None else None
    out = pipeline.free_space(np.asarray(image), m, map_spec=spec, style=style,
                              source=model.source or "plan")
    # (free, style) or (free, passable, style): clearances are measured to walls only
    free, passable = out[0], (out[1] if len(out) == 3 else None)
    if free.shape != tuple(model.shape[:2]):
        raise ValueError("plan image and model differ in size")
    entrances = [e.px for e in model.entrances.values()]
    try:
        region = pipeline.main_region(free, m, model.robot_radius_m, entrances,
                                      passable=passable)
    except TypeError:
        region = pipeline.main_region(free, m, model.robot_radius_m, entrances)
    corr = region.free_main
    if model.labels is not None:
        labels = np.asarray(model.labels)
        # the view shows what the build saw: a recomputation that misses most of the stored
        # walkable region (the build read a colour drawing with its text erased first, say)
        # gives way to the stored model's arrays
        stored = labels > 0
        if np.count_nonzero(region.walkable & stored) < 0.5 * np.count_nonzero(stored):
            raise ValueError("the recomputed walkable region is not the stored one")
        corr_labels = [sp.label for sp in model.spaces.values() if sp.kind == "corridor"]
        if corr_labels:
            corr = corr & np.isin(labels, corr_labels)
    # as the build calls it: the corridors' free space thinned, kept where the robot fits
    # (older perception thinned the robot-centre region itself)
    import inspect

    if len([p for p in inspect.signature(pipeline.centre_lines).parameters.values()
            if p.default is inspect.Parameter.empty]) >= 3:
        _, _, branches = pipeline.centre_lines(corr, region.walkable & corr, m)
    else:
        _, _, branches = pipeline.centre_lines(region.walkable & corr, m)
    axis = np.zeros(free.shape, np.uint8)
    for poly, _u, _v in branches:
        pts = np.round(np.asarray(poly, float)).astype(np.int32).reshape(-1, 1, 2)
        cv2.polylines(axis, [pts], False, 1, 1)
    doorways = np.zeros(free.shape, np.uint8)
    for d in model.doors.values():
        r = max(1, int(round(d.width_m / m / 2)))
        cv2.circle(doorways, (int(round(d.centre_px[0])), int(round(d.centre_px[1]))), r, 1, -1)
    return StageArrays(free, region.walkable, axis.astype(bool), region.clearance_px,
                       doorways.astype(bool) & free, "perception")
