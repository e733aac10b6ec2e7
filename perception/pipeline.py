"""Perception end to end: from a plan file to a :class:`cognitive_map.PlanModel`.

    from perception.pipeline import perceive
    model = perceive("plan.png", "plan.yaml")                   # blueprint + annotations
    model = perceive("map.yaml")                                # ROS map_server map
    model = perceive("hotel.building.yaml", level="L2")         # Open-RMF level

Stages (each a function below; ``docs/perception.md``):

1. :func:`free_space`   raster -> bool free mask (blueprint stroke test / Nav2 thresholds)
2. :func:`main_region`  -> clearance, the robot-centre region of the main component
3. :func:`spaces`       -> rooms and corridors label image and doorways (perception.rooms)
4. :func:`centre_lines` -> the corridors' medial axis as nodes and pixel branches
5. :func:`graph`        -> nodes, edges, turnings, junctions, doors, rooms, entrances

Pixels ``(col, row)`` origin top-left; metres ``(x, y)`` y up, ROS map_server origin.
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Mapping
from dataclasses import replace
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from perception.errors import PlanError
from perception.loading import (DEFAULT_MAX_PIXELS, Annotations, MapSpec, check_inside,
                                load_annotations,
                                load_building, load_map_yaml, parse_annotations, read_image,
                                to_gray)
from cognitive_map import NAME_PRECEDENCE, Entrance, NameSource, PlanModel, Scale, Space

__all__ = ["perceive", "perceive_array", "free_space", "main_region", "spaces", "centre_lines",
           "graph", "unnamed_name", "place_rooms", "DEFAULT_ROBOT_RADIUS_M"]

DEFAULT_ROBOT_RADIUS_M = 0.25
#: Nav2's usual thresholds, used for an occupancy-style raster given without a map YAML.
DEFAULT_MAP = dict(negate=False, occupied_thresh=0.65, free_thresh=0.196, mode="trinary")


# ------------------------------------------------------------------------------------------
# stage 1

# wall specks made free by free_space, by segment_spaces (its defaults), and the grid
# segment_spaces works on
_SPECK_MAX_M, _SPECK_M, _SEG_WORK_M = 0.2, 0.15, 0.05


def free_space(image: np.ndarray, m_per_px: float, *, style: str | None = None,
               map_spec: MapSpec | None = None, source: str = "plan",
               wall_min_m: float = 0.1, speck_max_m: float = _SPECK_MAX_M,
               factor: int = 1, stroke_m_per_px: float = 0.025,
               widest_door_m: float = 2.0, info: dict | None = None) -> tuple[np.ndarray, np.ndarray, str]:
    """``(free, passable, style)``: bool masks and the style used.

    ``free`` is the free space inside the plan; ``passable`` is everything that is not a
    wall (for a drawing it also holds the paper outside the building, which is not
    free but is no obstacle either: clearances are measured to walls only).

    ``image``: decoded raster (uint8/uint16, grey or colour), ``m_per_px`` its scale. With
    ``map_spec`` (or ``style="occupancy"``, then Nav2's default thresholds) free = Nav2
    free cells; else a drawing (``perception.drawing``: its kind detected unless ``style``
    is ``blueprint`` (filled plan) or ``lines`` (line drawing)): walls by stroke width
    (``wall_min_m``) or, for a line drawing, every long line; free is the building's
    interior (``perception.interior``, openings up to ``widest_door_m`` closed). Isolated
    specks of non-free smaller than ``speck_max_m`` on both sides (scan noise, dots) are
    made free. With ``factor`` > 1 the masks are returned block-reduced by that factor
    (rows // factor, cols // factor; a block is free only if all its pixels are), after
    the stroke test, which runs at the full resolution or, for a plan finer than
    ``stroke_m_per_px``, on an area-averaged grid about that fine. ``info`` (a dict) is
    filled with ``kind`` (:class:`perception.drawing.ImageKind`) and, for a drawing,
    ``interior`` (:class:`perception.interior.Interior`, in the returned grid). Raises
    PlanError naming ``source`` for blank or black images.
    """
    from perception.drawing import ImageKind, detect_kind, drawing_gray
    from perception.freespace import block_all, free_cells, unknown_cells

    if image.size == 0 or image.ndim < 2 or min(image.shape[:2]) < 3 * factor:
        raise PlanError(source, "image is too small ("
                        + (f"{image.shape[1]} x {image.shape[0]} px" if image.ndim >= 2 else "empty")
                        + ")",
                        "give a real floor plan")
    if style not in (None, "blueprint", "occupancy", "lines"):
        raise PlanError(source, f"unknown style {style!r}", "use blueprint, lines or occupancy")
    info = {} if info is None else info
    mw = m_per_px * factor
    if map_spec is None:
        gray = drawing_gray(image)
        lo, hi = int(gray.min()), int(gray.max())
        if hi - lo < 16:
            if hi < 128:
                raise PlanError(source, "image is all black (no free space)",
                                "check the file, or 'negate' in its map YAML")
            raise PlanError(source, "image is blank (all white, no walls)",
                            "give a plan with walls drawn dark on light paper")
        del gray
        if style is None:
            kind = detect_kind(image, m_per_px)
        else:
            kind = ImageKind({"occupancy": "occupancy map", "blueprint": "filled plan",
                              "lines": "line drawing"}[style], forced=True)
        if kind.kind == "occupancy map":
            style = "occupancy"
            info["kind"] = kind
            spec = MapSpec(source, "", m_per_px, (0.0, 0.0, 0.0), **DEFAULT_MAP)
            free = block_all(free_cells(to_gray(image), spec), factor)
            info["unknown"] = block_all(unknown_cells(to_gray(image), spec), factor)
            passable = None
        else:
            from perception.freespace import drawing_free

            free, passable, kind, interior = drawing_free(
                image, m_per_px, kind, source=source, wall_min_m=wall_min_m, factor=factor,
                stroke_m_per_px=stroke_m_per_px, widest_door_m=widest_door_m,
                lines=None if style is None else style == "lines")
            style = "blueprint"
            info["kind"], info["interior"] = kind, interior
    else:
        style = "occupancy"
        info["kind"] = ImageKind("occupancy map", reason="map YAML given")
        free = block_all(free_cells(image, map_spec), factor)
        info["unknown"] = block_all(unknown_cells(image, map_spec), factor)
        passable = None
    free[0, :] = free[-1, :] = False
    free[:, 0] = free[:, -1] = False
    if not free.any():
        raise PlanError(source, f"no free space found in the image, read as {info['kind'].line()}",
                        "check 'negate' and the thresholds of the map YAML" if map_spec is not None
                        else "try --style lines, blueprint or occupancy, or check the drawing's contrast")
    free = _fill_specks(free, mw, speck_max_m)
    if passable is None:
        passable = free
    else:
        passable = _fill_specks(passable, mw, speck_max_m) | free
    return free, passable, style


def _fill_specks(free: np.ndarray, m_per_px: float, max_m: float) -> np.ndarray:
    """``free`` with the components of not-free (8-connected) that touch no image border
    and are under ``max_m`` across on both sides made free."""
    lim = max_m / m_per_px
    if lim < 1.5:
        return free
    # a speck is enclosed by free pixels, so it lies inside their bounding box: work on
    # that box and a one-pixel ring around it (all not free, like everything outside the
    # box, which reaches the image border, so what touches the ring is no speck either)
    c0, r0, bw, bh = cv2.boundingRect(free.view(np.uint8))
    if bw == 0 or bh == 0:
        return free
    h, w = free.shape
    r0, c0, r1, c1 = max(r0 - 1, 0), max(c0 - 1, 0), min(r0 + bh + 1, h), min(c0 + bw + 1, w)
    box = free[r0:r1, c0:c1]
    n, lab, st, _ = cv2.connectedComponentsWithStats((~box).view(np.uint8), connectivity=8)
    hb, wb = box.shape
    x, y, ww, hh = (st[:, i] for i in range(4))
    small = (ww < lim) & (hh < lim) & (x > 0) & (y > 0) & (x + ww < wb) & (y + hh < hb)
    small[0] = False
    ids = np.flatnonzero(small)
    if ids.size == 0:
        return free
    out = free.copy()
    if ids.size > 64:
        out[r0:r1, c0:c1] |= small[lab]
        return out
    # a few specks (the usual case): each filled inside its own box, no full look-up
    for i in ids.tolist():
        xi, yi, wi, hi = (int(v) for v in st[i, :4])
        out[r0 + yi:r0 + yi + hi, c0 + xi:c0 + xi + wi] |= lab[yi:yi + hi, xi:xi + wi] == i
    return out


# ------------------------------------------------------------------------------------------
# stage 2

def main_region(free: np.ndarray, m_per_px: float, robot_radius_m: float,
                entrances_px=(), passable: np.ndarray | None = None, several: bool = False):
    """:class:`perception.region.Region` of the free mask: clearance (px, to the nearest
    non-``passable`` pixel), the walkable robot-centre region (clearance >
    ``robot_radius_m``) of the component holding the first entrance (else the largest),
    and the free space connected to it; ``several``: one such component per free component
    (the buildings of a sheet)."""
    from perception.region import clearance, walkable_region

    cl = clearance(passable) if passable is not None else None
    return walkable_region(free, m_per_px, robot_radius_m, entrances_px=entrances_px, clearance_px=cl,
                           several=several)


# ------------------------------------------------------------------------------------------
# stage 3

def spaces(free: np.ndarray, m_per_px: float, ann: Annotations, *, snap: bool = True,
           swings: list | None = None, report: dict | None = None, **kw):
    """Rooms, corridors and doorways of the free space (bool, rows x cols) by
    :func:`perception.rooms.segment_spaces`: the annotated doors cut the space where
    given, else doorways are detected; annotated room label points keep rooms apart and
    name them. Doors from a source that lists only some (an Open-RMF level) do not cut:
    doorways are detected and named after them. ``swings``: doors marked by their swing
    arcs (:class:`perception.door_arcs.Swing`), which cut the space at their openings and
    are the doorways of their doors, unless the doors are annotated
    (:func:`perception.door_arcs.apply_swings`; ``report["swing_doorways"]``: ``(doorway
    index, label of the space it opens into)`` of each). Pixel ``(col, row)``, widths in
    metres."""
    seg = _spaces(free, m_per_px, ann, snap=snap, **kw)
    if swings and not (ann.doors and ann.doors_complete):
        from perception.door_arcs import apply_swings

        seg, applied = apply_swings(seg, free, swings, m_per_px)
        if report is not None:
            report["swing_doorways"] = applied
        seg = _rooms_swung_into(seg, free, m_per_px, applied,
                                kw.get("corridor_elongation", 5.0))
    return seg


def _rooms_swung_into(seg, free: np.ndarray, m_per_px: float, applied, elongation: float):
    """A door swings into the room it serves (the paper's door masks: the room a door
    opens into): a space some swing opens into that is a corridor only by the doors
    clause (moderately long, area / width² under ``elongation``, with three doors or more:
    a flat's living room with its entrance, bedroom and bath doors) is a room. A space
    long for its width stays a corridor whatever opens into it."""
    from perception.rooms.kinds import elongation as elongation_of

    into = {int(k) for _, k in applied if k and seg.kinds.get(int(k)) == "corridor"}
    turn = {k for k in into if elongation_of(seg.labels, free, k, m_per_px) < elongation}
    if not turn:
        return seg
    return replace(seg, kinds={k: ("room" if k in turn else v) for k, v in seg.kinds.items()})


def _spaces(free: np.ndarray, m_per_px: float, ann: Annotations, *, snap: bool = True, **kw):
    from perception.rooms import segment_spaces

    # an unnamed room's seed is its bare point (perception.rooms.segment._parse_seeds reads (name, point) or point)
    seeds = [(r.name, r.label_px) if r.name else r.label_px for r in ann.rooms] or None
    doors = None
    if ann.doors and ann.doors_complete:
        doors = [{"centre_px": d.centre_px, "width_m": d.width_m or 0.9} for d in ann.doors]
    seg = segment_spaces(free, m_per_px, room_seeds_px=seeds, doors=doors, **kw)
    if doors is not None or not seg.doorways or not snap:
        return seg
    # detected doorways can sit beside their opening (a door leaf, scan noise) or twice
    # for one door: snap them to the wall gap and merge duplicates. The spaces stay as
    # detected: cutting again at the gaps alone would undo the cuts that are no doorway
    # (gaps too narrow for a door), and a sliver between two cuts of one door is smaller
    # than min_space_m2, so already joined to a side
    from perception.rooms import Doorway
    from perception.wall_gaps import snap_doorways

    gaps = snap_doorways(free, m_per_px, seg.doorways,
                         door_width_m=kw.get("door_width_m", (0.6, 2.0)),
                         space_area_m2=_SpaceAreas(seg.labels, m_per_px))
    return replace(seg, doorways=[Doorway(g.centre_px, g.width_px, g.ends_px,
                                          seg.doorways[g.source].spaces) for g in gaps])


class _SpaceAreas(Mapping):
    """label -> area (m²) of a label image, counted on first use: the doorway snapping
    asks only when two close doorways join different spaces, most plans never."""

    def __init__(self, labels: np.ndarray, m_per_px: float):
        self._labels, self._m2 = labels, m_per_px * m_per_px
        self._area = None

    def _areas(self) -> np.ndarray:
        if self._area is None:
            self._area = np.bincount(self._labels.ravel()) * self._m2
        return self._area

    def __getitem__(self, k) -> float:
        a = self._areas()
        if not (isinstance(k, (int, np.integer)) and 0 <= k < a.size):
            raise KeyError(k)
        return float(a[k])

    def __iter__(self):
        return iter(range(self._areas().size))

    def __len__(self) -> int:
        return int(self._areas().size)


# ------------------------------------------------------------------------------------------
# stage 4

def centre_lines(corridor: np.ndarray, m_per_px: float, *, walkable: np.ndarray | None = None,
                 work_m_per_px: float = 0.1, spur_factor: float = 1.5):
    """Medial axis of the corridors' free space ``corridor`` (bool, rows x cols), kept
    where the robot's centre may go (``walkable``, default all of ``corridor``), as ``(node_px (n, 2), node_degree
    (n,), branches [(polyline px (k, 2), u, v)])`` in full-resolution pixels. Thinning
    the free space (not the robot-centre region) keeps the centre line midway between the
    walls; cutting it to ``walkable`` drops passages narrower than the robot. Plans finer
    than ``work_m_per_px`` are thinned on a block-reduced mask (a block counts only if all
    its pixels do), which keeps the centre line inside and the cost bounded."""
    from perception.freespace import block_all
    from perception.medial_axis import medial_graph

    f = max(1, int(math.floor(work_m_per_px / m_per_px + 1e-6)))
    small = block_all(corridor, f)
    keep = block_all(walkable, f) if walkable is not None else None
    # the thinning order needs no exact distances: the 5x5 chamfer is exact enough and
    # twice as fast
    dc = cv2.distanceTransform(small.view(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_5)
    g = medial_graph(small, dc, dc, keep=keep, spur_factor=spur_factor)
    off = (f - 1) / 2.0
    node_px = g.node_px * f + off
    branches = [(g.polyline(i) * f + off, u, v) for i, (u, v, _) in enumerate(g.branches)]
    return node_px, g.node_degree, branches


# ------------------------------------------------------------------------------------------
# stage 5

def graph(*, name: str, source: str, scale: Scale, robot_radius_m: float, region, seg,
          ann: Annotations, centre, corridor_labels: set[int], read_names=None,
          name_sources: dict[str, str] | None = None,
          unnamed_places: frozenset = frozenset()) -> PlanModel:
    """Assemble the :class:`PlanModel`: spaces (S<label>), room nodes, doors on corridor
    edges, entrances, turnings, junctions and corridor runs (see
    :func:`perception.topology.build_topology`).

    ``read_names``: ``(space names, doorway names)`` read off the plan
    (:func:`perception.text.names_of_spaces`); ``name_sources``: where the annotations'
    ``rooms``, ``entrances`` and ``doors`` came from (``annotation`` or ``yaml``). A space is called
    by its own name (annotation before YAML, :data:`cognitive_map.NAME_PRECEDENCE`),
    else the name printed in it, else a named place in it or at its door. Entrances named
    in ``unnamed_places`` (found by perception, not named by anyone) name no room."""
    from perception.topology import DoorIn, RoomIn, build_topology

    s = scale.m_per_px
    labels = seg.labels.astype(np.int32, copy=False)
    labs = sorted(int(k) for k in seg.kinds)
    space_ids = {k: f"S{k}" for k in labs}
    clear = region.clearance_px
    objs = _find_objects(labels)
    # every space's pixels inside its bounding box, once: its area, pole and outline
    masks = {k: labels[sl] == k for k, sl in enumerate(objs, 1) if sl is not None}
    area = np.zeros(max(len(objs) + 1, (max(labs) + 1) if labs else 1), np.int64)
    for k, m in masks.items():
        area[k] = np.count_nonzero(m)
    pole_of = _poles(labels, clear, len(area), objs, masks)
    ann_room = {}
    for r in ann.rooms:
        ri, ci = int(round(r.label_px[1])), int(round(r.label_px[0]))
        if 0 <= ri < labels.shape[0] and 0 <= ci < labels.shape[1] and labels[ri, ci]:
            ann_room.setdefault(int(labels[ri, ci]), r)
    # names: the room's own (annotation > YAML), then the names printed in it, then a named
    # place inside it or at its door (docs/plan-formats.md, "Names"); else a fallback that
    # cannot be mistaken for a printed number (unnamed_name). Each with its source.
    src = {"rooms": "annotation", "entrances": "annotation", "doors": "annotation",
           **(name_sources or {})}
    named: dict[int, list[NameSource]] = {k: [] for k in labs}
    for k in labs:
        nm = (seg.names.get(k) if getattr(seg, "names", None) else None) \
            or (ann_room[k].name if k in ann_room and ann_room[k].name else None)
        if nm:
            named[k].append(NameSource(nm, src["rooms"]))
    place_of = place_rooms(labels, {k: ("corridor" if k in corridor_labels else "room") for k in labs},
                           [(e.name, e.px) for e in ann.entrances
                            if not e.link and e.name not in unnamed_places], seg.doorways, s)
    rank = {x: i for i, x in enumerate(NAME_PRECEDENCE)}
    for k in labs:
        named[k].sort(key=lambda x: rank.get(x.source, len(rank)))
    room_text, door_text = read_names if read_names is not None else ({}, {})
    for k, reads in room_text.items():
        if k in named and k not in corridor_labels:  # a corridor is not called by its text
            # of several names printed in one space, numbers first, then the one printed
            # nearest its pole (where a label is centred): a hall the YAML's floor joins to
            # a neighbour's corner (hotel L1: the Lobby and the top of a washroom) is called
            # by its own name, not by the one printed higher up
            pole = pole_of.get(k)
            if pole is not None:
                reads = sorted(reads, key=lambda r: (r.kind != "number",
                                                     math.hypot(r.px[0] - pole[0], r.px[1] - pole[1])))
            named[k] += [NameSource(r.text, "ocr", round(float(r.confidence), 3)) for r in reads]
    # a named place (an Open-RMF vertex "L2_room15" in front of the door) stands for the
    # room it is in or at; what the room itself says, given or printed, names it first
    for k, nm in place_of.items():
        named[k].append(NameSource(nm, src["entrances"]))
    # the annotated (or Open-RMF) door each doorway is, if any: within 1 m
    note_of = {}
    for i, dw in enumerate(seg.doorways):
        if ann.doors:
            dist = [math.hypot(d.centre_px[0] - dw.centre_px[0], d.centre_px[1] - dw.centre_px[1])
                    for d in ann.doors]
            j = int(np.argmin(dist))
            if dist[j] * s < 1.0:
                note_of[i] = ann.doors[j]
    # a room still without a name takes its named door's ("L1_left_consult_rm_1_inner" ->
    # "left consult rm 1"), when its named doors say one name
    from_doors: dict[int, set[str]] = {}
    for i, dw in enumerate(seg.doorways):
        nm = name_from_door(note_of[i].name) if i in note_of and note_of[i].name else None
        for k in dw.spaces:
            if nm and k not in corridor_labels:
                from_doors.setdefault(int(k), set()).add(nm)
    for k, names_from in from_doors.items():
        if k in named and not named[k] and len(names_from) == 1:
            named[k].append(NameSource(next(iter(names_from)), src["doors"]))
    rooms_in, halls_in, spaces_out = [], [], {}
    n_unnamed = {"room": 0, "corridor": 0}
    for k in labs:
        kind = "corridor" if k in corridor_labels else "room"
        note = ann_room.get(k)
        names_k = _distinct(named[k])
        # the letter is the space's place among all spaces of its kind, named or not: a
        # room the OCR reads on one build and misses on the next renames no other room
        n_unnamed[kind] += 1
        if not names_k:
            names_k = [NameSource(unnamed_name(kind, n_unnamed[kind]), "generated")]
        nm = names_k[0].name
        lp = note.label_px if note is not None else pole_of[k]
        spaces_out[k] = dict(kind=kind, name=nm, label_px=lp, aliases=note.aliases if note else (),
                             names=tuple(names_k),
                             polygon=_polygon(labels, k, objs[k - 1] if k - 1 < len(objs) else None,
                                              masks.get(k)))
        if kind == "room":
            rooms_in.append(RoomIn(k, space_ids[k], nm, lp))
        else:
            halls_in.append(RoomIn(k, space_ids[k], nm, lp))
    # doorways -> DoorIn, named after the nearest annotated door
    doors_in = []
    door_src: dict[str, NameSource] = {}
    for i_dw, dw in enumerate(seg.doorways):
        note = note_of.get(i_dw)
        width = (note.width_m if note is not None and note.width_m else dw.width_px * s)
        door_name = note.name if note else None
        if door_name:
            door_src[door_name] = NameSource(door_name, src["doors"])
        elif door_text.get(i_dw):
            r = door_text[i_dw][0]
            door_name = r.text
            door_src[door_name] = NameSource(r.text, "ocr", round(float(r.confidence), 3))
        doors_in.append(DoorIn(tuple(map(float, dw.centre_px)), float(width),
                               (int(dw.spaces[0]), int(dw.spaces[1])),
                               door_name, note.tags if note else frozenset()))
    ents = [(f"EN{i + 1}", e.name, e.px) for i, e in enumerate(ann.entrances)]
    node_px, node_deg, branches = centre
    top = build_topology(branches, node_px, node_deg, scale=scale, clearance_px=clear,
                         free=region.free_main, labels=labels, space_ids=space_ids,
                         corridor_labels=corridor_labels, doors=doors_in, rooms=rooms_in,
                         entrances=ents, robot_radius_m=robot_radius_m, boxes=objs,
                         halls=halls_in)
    sp: dict[str, Space] = {}
    for k, d in spaces_out.items():
        sp[space_ids[k]] = Space(space_ids[k], d["kind"], d["name"], k, d["label_px"],
                                 float(area[k]) * s * s, d["polygon"], tuple(d["aliases"]),
                                 top.room_nodes.get(k), d["names"])
    doors = {k: replace(d, names=(door_src[d.name],)) if d.name in door_src else d
             for k, d in top.doors.items()}
    entrances = {eid: Entrance(eid, nm, px, top.entrance_nodes.get(eid), e.tags, e.link,
                               (NameSource(nm, src["entrances"]),) if nm else ())
                 for (eid, nm, px), e in zip(ents, ann.entrances)}
    return PlanModel(name=name, source=source, shape=tuple(labels.shape), scale=scale,
                     robot_radius_m=robot_radius_m, nodes=top.nodes, edges=top.edges,
                     doors=doors, spaces=sp, corridors=top.corridors, turnings=top.turnings,
                     junctions=top.junctions, entrances=entrances, labels=labels)


#: Words of a door's name that say which door it is, not what is behind it.
_DOOR_WORDS = {"door", "doors", "inner", "outer", "in", "out", "entry", "exit", "main",
               "left", "right", "front", "back", "side", "double", "single", "sliding", "hinged",
               "north", "south", "east", "west"}


def name_from_door(door: str) -> str | None:
    """The room a named door opens into, from the door's name: a level prefix (``L1_``) and
    trailing words about the door itself (``inner``, ``door``, ``2``) dropped, underscores as
    spaces: ``L1_left_consult_rm_1_inner`` -> ``left consult rm 1``; ``L2_door5`` -> None
    (nothing left but the door), ``G_east_door`` -> None. Leading words stay (``left`` in
    ``left consult rm``)."""
    words = [w for w in re.split(r"[_\s]+", door.strip()) if w]
    # a level code first: L1, G, GF, B2, F3 (upper case, at most 3 characters), level2
    if len(words) > 1 and (re.fullmatch(r"[A-Z]{1,2}\d{0,2}|[A-Z]\d{1,2}", words[0])
                           or re.fullmatch(r"[Ll]evel\d*", words[0])):
        words = words[1:]
    while words and (words[-1].lower() in _DOOR_WORDS or re.fullmatch(r"d?\d+", words[-1].lower())
                     and len(words) >= 2 and words[-2].lower() in _DOOR_WORDS):
        words = words[:-1]
    if words and words[-1].lower() in _DOOR_WORDS:
        words = words[:-1]
    text = " ".join(words)
    if not words or re.fullmatch(r"(?:door\s*)?d?\d*", text.lower()) or \
            all(w.lower() in _DOOR_WORDS or w.isdigit() for w in words) or \
            re.fullmatch(r"door\d+", text.lower()):
        return None
    return text


def _distinct(names: list[NameSource]) -> list[NameSource]:
    """The first of each name as a person would ask for it (case, "#", spaces aside)."""
    out, seen = [], set()
    for n in names:
        key = " ".join("".join(ch for ch in n.name.casefold() if ch.isalnum() or ch == " ").split())
        key = key or n.name.strip().casefold()  # a name of no letter or digit ("_%_") as is
        if key and key not in seen:
            seen.add(key)
            out.append(n)
    return out


def unnamed_name(kind: str, i: int) -> str:
    """Fallback name of the ``i``-th (from 1, in perception order, counting named ones too)
    room or corridor, when nobody named it: ``unnamed room A``, ``unnamed room B``, ... ``unnamed room Z``,
    ``unnamed room AA``, ...; ``corridor A``, ... Letters, not numbers: a person asking for
    "room 12" of a plan whose printed labels say "#L2-12" must never be given some other
    room numbered 12 by the order perception happened to find it in."""
    letters = ""
    while i > 0:
        i, r = divmod(i - 1, 26)
        letters = chr(ord("A") + r) + letters
    return f"unnamed room {letters}" if kind == "room" else f"corridor {letters}"


def place_rooms(labels: np.ndarray, kinds: dict[int, str], places, doorways, m_per_px: float,
                *, door_reach_m: float = 1.5, clearly: float = 0.6) -> dict[int, str]:
    """Rooms named by named places (``[(name, (col, row))]``, e.g. Open-RMF named vertices
    or annotated entrances): ``{label: name}``.

    A place inside a room names that room. A place in a corridor names the room behind a
    door whose centre is within ``door_reach_m`` of it, when that door is the only one so
    near or clearly the nearest (the next is at least 1 / ``clearly`` times as far): a
    named vertex in front of a door stands for the room behind it. A room claimed by two
    places keeps the first. ``doorways``: objects with ``centre_px`` and ``spaces``
    (labels)."""
    out: dict[int, str] = {}
    rows, cols = labels.shape
    reach = door_reach_m / m_per_px
    for name, (c, r) in places:
        if not name:
            continue
        ci, ri = int(round(c)), int(round(r))
        lab = int(labels[ri, ci]) if 0 <= ri < rows and 0 <= ci < cols else 0
        room = None
        if lab and kinds.get(lab) == "room":
            room = lab
        elif lab:
            near = sorted(((math.hypot(d.centre_px[0] - c, d.centre_px[1] - r), d) for d in doorways
                           if lab in d.spaces), key=lambda t: t[0])  # (doorways do not order)
            near = [(dist, d) for dist, d in near if dist <= 2 * reach]
            if near and near[0][0] <= reach and (len(near) == 1 or near[0][0] <= clearly * near[1][0]
                                                 or near[1][0] > reach):
                side = [x for x in near[0][1].spaces if x != lab and kinds.get(x) == "room"]
                room = side[0] if len(side) == 1 else None
        if room is not None and room not in out:
            out[room] = name
    return out


def _find_objects(labels: np.ndarray) -> list:
    """``scipy.ndimage.find_objects(labels)``, searched only inside the bounding box of the
    labelled pixels (the free space often fills half of a scan's image)."""
    from scipy import ndimage as ndi

    c0, r0, w, h = cv2.boundingRect((labels != 0).view(np.uint8))
    if w == 0 or h == 0:  # nothing labelled (a plan of noise): no objects
        return []
    if w * h >= 0.8 * labels.size:
        return ndi.find_objects(labels)
    return [None if sl is None else (slice(sl[0].start + r0, sl[0].stop + r0),
                                     slice(sl[1].start + c0, sl[1].stop + c0))
            for sl in ndi.find_objects(labels[r0:r0 + h, c0:c0 + w])]


def _poles(labels: np.ndarray, clear: np.ndarray, n: int, boxes=None,
           masks=None) -> dict[int, tuple[float, float]]:
    """Pole of inaccessibility of every label: its pixel ``(col, row)`` farthest from a
    wall (first in raster order on ties). ``boxes``: ``scipy.ndimage.find_objects(labels)``
    and ``masks``: ``{label: labels[box] == label}``, if already computed (then each label
    is looked at inside its box only)."""
    # on every other row and column: a pole one pixel off costs nothing, a quarter of the
    # pixels does (a space too small to show on that grid falls back to the full one)
    st = 2 if min(labels.shape) >= 200 else 1
    if boxes is not None and masks is not None and len(boxes) == n - 1:
        return _poles_in_boxes(clear, st, boxes, masks)
    full = labels
    if st == 2:
        labels, clear = labels[::2, ::2], clear[::2, ::2]
    lab = np.ascontiguousarray(labels).ravel()
    fg = np.flatnonzero(lab)
    if fg.size == 0:
        return {}
    lf, cf = lab[fg], np.ascontiguousarray(clear).ravel()[fg]
    mx = np.full(n, -1.0, np.float32)
    np.maximum.at(mx, lf, cf)
    top = fg[cf >= mx[lf]]
    ks, first = np.unique(lab[top], return_index=True)
    rows, cols = np.divmod(top[first], labels.shape[1])
    out = {int(k): (float(c * st), float(r * st)) for k, r, c in zip(ks, rows, cols)}
    if st == 2 and len(out) < n - 1:
        for k in set(range(1, n)) - set(out):
            rr, cc = np.nonzero(full == k)
            if rr.size:
                out[k] = (float(cc[0]), float(rr[0]))
    return out


def _poles_in_boxes(clear: np.ndarray, st: int, boxes, masks) -> dict[int, tuple[float, float]]:
    """:func:`_poles` label by label inside each bounding box, on the grid of every
    ``st``-th row and column of the image (the first pixel in raster order of a box is the
    first of its label in the image's raster order, so ties go the same way)."""
    out: dict[int, tuple[float, float]] = {}
    missing = []
    for k, sl in enumerate(boxes, 1):
        if sl is None:
            continue
        ro, co = (-sl[0].start) % st, (-sl[1].start) % st  # the grid's first row, col in the box
        m = masks[k][ro::st, co::st]
        if not m.any():
            missing.append(k)
            continue
        v = clear[sl][ro::st, co::st]
        top = m & (v >= v[m].max())
        r, c = divmod(int(np.argmax(top)), top.shape[1])
        out[k] = (float(sl[1].start + co + c * st), float(sl[0].start + ro + r * st))
    if not out:  # nothing on the grid at all (as the image-wide version answers)
        return {}
    for k in missing:  # too small to show on the grid: its first pixel
        rr, cc = np.nonzero(masks[k])
        if rr.size:
            out[k] = (float(cc[0] + boxes[k - 1][1].start), float(rr[0] + boxes[k - 1][0].start))
    return out


def _polygon(labels: np.ndarray, k: int, sl, mask: np.ndarray | None = None) -> tuple:
    """Outline of label ``k`` (its largest outer contour, simplified to 1 px) in pixels
    ``(col, row)``; ``sl`` its bounding box, ``mask`` ``labels[sl] == k`` if computed."""
    if sl is None:
        return ()
    r0, c0 = sl[0].start, sl[1].start
    m = (labels[sl] == k if mask is None else mask).view(np.uint8)
    cs, _ = cv2.findContours(m, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
    if not cs:
        return ()
    c = max(cs, key=cv2.contourArea)
    c = cv2.approxPolyDP(c, 1.0, True)
    return tuple((float(x + c0), float(y + r0)) for x, y in c[:, 0].tolist())


# ------------------------------------------------------------------------------------------
# entry points

def perceive_array(image: np.ndarray, m_per_px: float | None, annotations: Any = None, *,
                   robot_radius_m: float | None = None, style: str | None = None,
                   map_spec: MapSpec | None = None, origin_m: tuple[float, float] = (0.0, 0.0),
                   name: str = "plan", source: str = "<array>", work_m_per_px: float = 0.05,
                   skeleton_m_per_px: float = 0.1, wall_min_m: float = 0.1,
                   names: Any = None, name_sources: dict[str, str] | None = None,
                   text_image: np.ndarray | None = None, widest_door_m: float = 2.0,
                   report: dict | None = None, **seg_kw) -> PlanModel:
    """Perceive a decoded raster. ``m_per_px`` (or the annotations' scale) is required;
    ``annotations``: dict (annotation YAML content), :class:`Annotations` or None;
    ``robot_radius_m``: default the annotations' or 0.25 m; ``style``: ``blueprint``,
    ``occupancy`` or None (annotations' or detected); ``map_spec``: Nav2 thresholds.

    Plans finer than ``work_m_per_px`` are analysed (after the blueprint stroke test) on
    the free space block-reduced to about that resolution, and the model is mapped back
    to the image's pixels; the medial axis is thinned at about ``skeleton_m_per_px``.

    ``names``: read the text printed on a blueprint (:mod:`perception.text`) with these
    name rules (a :class:`perception.text.NameRules` or the plain data of
    ``rules/names.toml``); None (default) reads none. The text is erased from the drawing
    before the free space is computed, and the names it gives are stored with source
    ``ocr``. No OCR engine installed: nothing is read (``perception.text.engine()``).
    ``name_sources``: see :func:`graph`. ``text_image``: the picture the text is read from
    when it is not ``image`` (an Open-RMF level: its drawing, in the same pixels as the
    raster drawn from its geometry, which has no text to erase).
    ``widest_door_m``: openings of a drawing's outer wall up to this wide are entrances,
    wider ones let the outside in (``perception.interior``). ``report`` (a dict) is filled
    with what perception decided: ``kind`` (:class:`perception.drawing.ImageKind`),
    ``interior`` (drawings: buildings, entrances, footprint), ``work_m_per_px``,
    ``free_main_m2``."""
    from perception.heap import keep_heap

    keep_heap()  # image buffers stay in the heap between stages (perception/heap.py)
    ann = annotations if isinstance(annotations, Annotations) else parse_annotations(annotations, None)
    if m_per_px is None:
        m_per_px = ann.m_per_px
    if not m_per_px or m_per_px <= 0:
        raise PlanError(source, "no scale (metres per pixel) is known",
                        "give a map YAML with 'resolution', or annotations with scale.m_per_px or a measurement")
    r_m = robot_radius_m if robot_radius_m is not None else (
        ann.robot_radius_m if ann.robot_radius_m is not None else DEFAULT_ROBOT_RADIUS_M)
    full_shape = tuple(image.shape[:2])
    check_inside(ann, full_shape, source)  # an annotated point off the image is a user error
    f = max(1, int(math.floor(work_m_per_px / m_per_px + 1e-6)))
    report = {} if report is None else report
    texts, name_rules = [], None
    if names is not None and map_spec is None and text_image is not None:
        _, texts, name_rules, _ = _read_and_erase_text(text_image, names, None)
    elif names is not None and map_spec is None:
        image, texts, name_rules, style = _read_and_erase_text(image, names, style or ann.style)
    free, passable, style = free_space(image, m_per_px, style=style or ann.style, map_spec=map_spec,
                                       source=source, wall_min_m=wall_min_m, factor=f,
                                       widest_door_m=widest_door_m, info=report)
    mw = m_per_px * f
    unknown = report.pop("unknown", None)  # (occupancy maps: Nav2's unknown cells)
    report["work_m_per_px"] = mw
    ann_w = _scale_annotations(ann, f) if f > 1 else ann
    interior = report.get("interior")
    several = interior is not None and (len(interior.buildings_m2) > 1 or interior.enclosed > 0)
    # the main region: by the entrances a person named (a detected opening may lead into a
    # nook of the outer wall; it does not choose the building's main component)
    region = main_region(free, mw, r_m, [e.px for e in ann_w.entrances], passable, several=several)
    if interior is not None and interior.entrances_px and not ann_w.entrances:
        # the openings of the outer wall are the start places when nobody named any: those
        # on the region (within a robot radius and a metre of it, as named entrances)
        from perception.loading import EntranceNote

        reach = int(round(r_m / mw + 1.0 / mw)) + 1
        wk = region.walkable
        on = []
        for c, r in interior.entrances_px:
            ci, ri = int(round(c)), int(round(r))
            if wk[max(0, ri - reach):ri + reach + 1, max(0, ci - reach):ci + reach + 1].any():
                on.append((float(c), float(r)))
        ann_w = replace(ann_w, entrances=[
            EntranceNote("entrance" if len(on) == 1 else f"entrance {i}", p)
            for i, p in enumerate(on, 1)])
        report["detected_entrances"] = [e.name for e in ann_w.entrances]
    report["free_main_m2"] = float(np.count_nonzero(region.free_main)) * mw * mw if region.walkable.any() else 0.0
    if not region.walkable.any():
        raise PlanError(source, f"no free space is wide enough for a robot of radius {r_m} m",
                        "check the scale, or use a smaller robot radius")
    if "speck_m" not in seg_kw and _SPECK_M < _SPECK_MAX_M and _SPECK_MAX_M / mw >= 1.5 \
            and mw >= _SEG_WORK_M / 1.5:
        # free_space made every wall speck under _SPECK_MAX_M free, and a free component
        # apart from free_main adds its wall around it: segment_spaces (at this grid, not a
        # coarser one) would find no speck of its own to fill
        seg_kw = dict(seg_kw, speck_m=0.0)
    if passable is free and "clearance_px" not in seg_kw:
        # the clearance of the free space is free_main's own there (whole components)
        seg_kw = dict(seg_kw, clearance_px=region.clearance_px)
    seg = spaces(region.free_main, mw, ann_w, swings=interior.swings if interior is not None else None,
                 report=report, **seg_kw)
    corridor_labels = {int(k) for k, v in seg.kinds.items() if v == "corridor"}
    # a space holding an annotated room label is a room, whatever its shape
    h, w = seg.labels.shape
    for r in ann_w.rooms:
        ci, ri = int(round(r.label_px[0])), int(round(r.label_px[1]))
        if 0 <= ri < h and 0 <= ci < w:
            corridor_labels.discard(int(seg.labels[ri, ci]))
    if corridor_labels:
        lut = np.zeros(int(seg.labels.max()) + 1, bool)
        lut[list(corridor_labels)] = True
        corr = lut.view(np.uint8).take(seg.labels).view(bool)  # (labels are 0 off free_main)
        centre = centre_lines(corr, mw, walkable=region.walkable & corr,
                              work_m_per_px=skeleton_m_per_px)
    else:
        centre = (np.zeros((0, 2)), np.zeros(0, int), [])
    # free specks apart from free_main (scan noise in a wall) belong to the space beside
    # them, so the label image labels every free pixel near a space (issue 13)
    from perception.rooms import attach_stray_free
    # and a map's grey shapes thicker than a wall inside a room (furniture) belong to it
    furniture = None
    if unknown is not None:
        from perception.wall_lines import furniture_pieces
        furniture = furniture_pieces(unknown & ~free, mw)
    seg = replace(seg, labels=attach_stray_free(seg.labels, free, mw, clutter=seg.clutter,
                                                furniture=furniture))
    # what a label now covers that is no free space (clutter, furniture) is no way through
    obstacles = (seg.labels > 0) & ~free
    origin = (float(origin_m[0]), float(origin_m[1]))
    # the work grid's map frame: its lower-left corner is the full image's lower-left
    # corner raised by the rows cropped off the bottom
    crop = full_shape[0] - free.shape[0] * f
    scale_w = Scale(float(mw), int(free.shape[0]), (origin[0], origin[1] + crop * m_per_px))
    read = None
    if texts:
        from perception.text import names_of_spaces

        off = (f - 1) / 2.0
        read = names_of_spaces(texts, seg.labels, name_rules, doorways=seg.doorways,
                               to_labels=lambda p: ((p[0] - off) / f, (p[1] - off) / f))
    model = graph(name=name, source=source, scale=scale_w, robot_radius_m=r_m, region=region,
                  seg=seg, ann=ann_w, centre=centre, corridor_labels=corridor_labels,
                  read_names=read, name_sources=name_sources,
                  unnamed_places=frozenset(report.get("detected_entrances", ())))
    if "swing_doorways" in report:
        report["door_swings"] = _swing_doors(model, seg, report.pop("swing_doorways"), f)
    model = replace(model, obstacles=obstacles if obstacles.any() else None)
    if f > 1:
        model = _to_full(model, f, full_shape, Scale(float(m_per_px), int(full_shape[0]), origin), ann)
    return model


def _swing_doors(model: PlanModel, seg, applied, f: int) -> list[dict]:
    """The doors marked by swing arcs: ``{"door": id, "centre_px" (the image's pixels),
    "width_m", "into": id of the space it opens into}`` (docs/plan-formats.md)."""
    at = {tuple(d.centre_px): d for d in model.doors.values()}
    off = (f - 1) / 2.0
    out = []
    for i, into in applied:
        d = at.get(tuple(seg.doorways[i].centre_px))
        if d is None:
            continue
        out.append({"door": d.id, "centre_px": (d.centre_px[0] * f + off, d.centre_px[1] * f + off),
                    "width_m": d.width_m, "into": f"S{into}" if f"S{into}" in model.spaces else None})
    return out


def _read_and_erase_text(image: np.ndarray, names: Any, style: str | None):
    """``(image without its text, text boxes, NameRules, style)`` for a blueprint; an
    occupancy grid (no printed text) or a machine without OCR comes back as it was."""
    from perception.freespace import detect_style
    from perception.text import NameRules, OcrUnavailable, engine, erase_text, read_text

    rules = names if isinstance(names, NameRules) else NameRules.from_data(names)
    gray = to_gray(image)
    if gray.dtype != np.uint8:
        return image, [], rules, style
    # a drawing is read for text; the style given stays the caller's (free_space detects
    # the kind of drawing itself: perception/drawing.py)
    if (style or detect_style(gray)) not in ("blueprint", "lines") or engine() is None:
        return image, [], rules, style
    try:
        boxes = read_text(gray)
    except OcrUnavailable:
        return image, [], rules, style
    erased = erase_text(gray, boxes, min_confidence=rules.min_confidence)
    if image.ndim == 3 and image.dtype == np.uint8:
        # a colour drawing keeps its colours (perception.drawing.colour_layers: a CAD
        # drawing's layers) and its transparency: the glyphs become paper there
        gone = erased != gray
        out = image.copy()
        if out.shape[2] == 4 and float(np.mean(out[:, :, 3] < 128)) > 0.5:
            out[gone, 3] = 0
        else:
            out[gone] = erased[gone][:, None] if out.shape[2] == 3 else np.concatenate(
                [np.repeat(erased[gone][:, None], 3, axis=1), out[gone][:, 3:]], axis=1)
        return out, boxes, rules, style
    return erased, boxes, rules, style


def _scale_annotations(ann: Annotations, f: int) -> Annotations:
    """Annotations in the pixels of the image block-reduced by ``f``."""

    off = (f - 1) / 2.0

    def q(p):
        return ((p[0] - off) / f, (p[1] - off) / f)

    return replace(
        ann, m_per_px=ann.m_per_px * f if ann.m_per_px else None,
        rooms=[replace(r, label_px=q(r.label_px), polygon_px=tuple(q(x) for x in r.polygon_px)) for r in ann.rooms],
        doors=[replace(d, centre_px=q(d.centre_px)) for d in ann.doors],
        entrances=[replace(e, px=q(e.px)) for e in ann.entrances])


def _to_full(m: PlanModel, f: int, shape: tuple[int, int], scale: Scale, ann: Annotations) -> PlanModel:
    """A model built on the block-reduced grid, in the full image's pixels and map frame."""

    off = (f - 1) / 2.0

    def q(p):
        return (p[0] * f + off, p[1] * f + off)

    nodes = {k: replace(n, px=q(n.px), m=scale.to_m(q(n.px))) for k, n in m.nodes.items()}
    edges = {k: replace(e, polyline_px=tuple(q(p) for p in e.polyline_px)) for k, e in m.edges.items()}
    doors = {k: replace(d, centre_px=q(d.centre_px), centre_m=scale.to_m(q(d.centre_px)))
             for k, d in m.doors.items()}
    spaces = {k: replace(s, label_px=q(s.label_px), polygon_px=tuple(q(p) for p in s.polygon_px))
              for k, s in m.spaces.items()}
    given = {e.name: e.px for e in ann.entrances}
    entrances = {k: replace(e, px=given.get(e.name, q(e.px))) for k, e in m.entrances.items()}
    def full(a, dtype):
        out = np.zeros(shape, dtype)
        up = np.repeat(np.repeat(np.asarray(a, dtype), f, axis=0), f, axis=1)
        out[:up.shape[0], :up.shape[1]] = up
        return out

    lab = full(m.labels, np.int32)
    obstacles = None if m.obstacles is None else full(m.obstacles, bool)
    return replace(m, shape=shape, scale=scale, nodes=nodes, edges=edges, doors=doors,
                   spaces=spaces, entrances=entrances, labels=lab, obstacles=obstacles)


def _merge(base: Annotations, extra: Annotations) -> Annotations:
    """``extra`` (given by the caller) over ``base`` (from a building YAML)."""
    out = Annotations(source=extra.source or base.source,
                      m_per_px=extra.m_per_px or base.m_per_px,
                      rooms=extra.rooms or base.rooms, doors=extra.doors or base.doors,
                      entrances=extra.entrances or base.entrances,
                      robot_radius_m=extra.robot_radius_m if extra.robot_radius_m is not None else base.robot_radius_m,
                      style=extra.style or base.style, image=extra.image or base.image,
                      doors_complete=extra.doors_complete if extra.doors else base.doors_complete)
    return out


def perceive(path: str | os.PathLike, annotations: Any = None, *,
             robot_radius_m: float | None = None, map_yaml: str | os.PathLike | None = None,
             max_pixels: int = DEFAULT_MAX_PIXELS, name: str | None = None,
             level: str | None = None, style: str | None = None, **kw) -> PlanModel:
    """Perceive a plan file.

    ``path``: a raster (PNG, JPG, TIFF, PGM, BMP), a ROS map_server YAML, or an Open-RMF
    ``*.building.yaml`` (``level`` picks the level, default the first with a drawing).
    ``annotations``: an annotation YAML path, a building YAML path (scale, doors and
    places of the level whose drawing is ``path``), a dict, or None. ``map_yaml``: the
    map_server YAML of a raster map. ``max_pixels``: image size limit. Scale from the map
    YAML's resolution, else the annotations' scale or measurement; none -> PlanError.
    """
    p = Path(path)
    if not p.exists():
        raise PlanError(p, "file not found", "check the path")
    spec: MapSpec | None = None
    ann = Annotations()
    sources: dict[str, str] = {}  # where the rooms' and named places' names come from
    if p.suffix.lower() in (".yaml", ".yml"):
        if p.name.endswith(".building.yaml") or _has_levels(p):
            from perception.rmf import read_building

            building = read_building(p)
            return perceive_level(building, level or next(iter(building.levels)),
                                  annotations, robot_radius_m=robot_radius_m, name=name, **kw)
        else:
            spec = load_map_yaml(p)
            p_img = Path(spec.image)
    else:
        p_img = p
    if map_yaml is not None:
        spec = load_map_yaml(map_yaml)
    if annotations is not None:
        if isinstance(annotations, Annotations):
            extra = annotations
        elif isinstance(annotations, dict):
            extra = parse_annotations(annotations, "annotations")
        else:
            extra = load_annotations(annotations, image=str(p_img), level=level)
        ann = _merge(ann, extra)
        # an Open-RMF building given as the drawing's annotations is still a YAML source
        given = "yaml" if isinstance(annotations, (str, os.PathLike)) and (
            str(annotations).endswith(".building.yaml") or _has_levels(Path(annotations))) \
            else "annotation"
        sources.update({k: given for k in ("rooms", "entrances", "doors") if getattr(extra, k)})
    if spec is not None and not Path(spec.image).exists() and p_img == Path(spec.image):
        raise PlanError(spec.source, f"its image {spec.image} does not exist", "fix 'image:'")
    if not p_img.exists():
        raise PlanError(p_img, "file not found", "check the path")
    img = read_image(p_img, max_pixels=max_pixels)
    m_per_px = spec.resolution if spec is not None else ann.m_per_px
    if not m_per_px:
        raise PlanError(p_img, "no scale (metres per pixel) is known",
                        "give a map YAML with 'resolution', or an annotation file with "
                        "'scale: {m_per_px: ...}' or a 'measurement'")
    origin = spec.origin[:2] if spec is not None else (0.0, 0.0)
    kw.setdefault("name_sources", sources)
    return perceive_array(img, m_per_px, ann, robot_radius_m=robot_radius_m, style=style,
                          map_spec=spec, origin_m=origin, name=name or p_img.stem,
                          source=str(p_img), **kw)


def perceive_level(building, level: str, annotations: Any = None, *,
                   robot_radius_m: float | None = None, name: str | None = None,
                   **kw) -> PlanModel:
    """Perceive one level of an Open-RMF building (:func:`perception.rmf.read_building`)
    from the YAML's geometry (:func:`perception.rmf.level_plan`); ``annotations`` (a path,
    dict or :class:`Annotations`) add to the YAML's. The model's pixels are those of the
    level's drawing, its ``source`` the building YAML (what the level was perceived from);
    ``level`` and ``elevation_m`` are set. With ``names`` (name rules), the text printed on
    the level's drawing names the spaces the YAML's geometry makes."""
    from perception.rmf import add_lift_cabins, level_plan

    img, ann, style = level_plan(building, level)
    sources = {"rooms": "yaml", "entrances": "yaml", "doors": "yaml"}
    if annotations is not None:
        extra = (annotations if isinstance(annotations, Annotations) else
                 parse_annotations(annotations, "annotations") if isinstance(annotations, dict)
                 else load_annotations(annotations, level=level))
        ann = _merge(ann, extra)
        sources.update({k: "annotation" for k in ("rooms", "entrances", "doors")
                        if getattr(extra, k)})
    kw.setdefault("name_sources", sources)
    lv = building.levels[level]
    if kw.get("names") is not None and lv.drawing is not None and style == "occupancy":
        kw.setdefault("text_image", read_image(lv.drawing))
    model = perceive_array(img, lv.m_per_px, ann, robot_radius_m=robot_radius_m,
                           style=style or None, name=name or f"{building.name}_{level}",
                           source=building.source,
                           origin_m=building.origin_m(level), **kw)
    model = add_lift_cabins(model, building, level)
    return replace(model, level=level, elevation_m=lv.elevation_m)


def _has_levels(p: Path) -> bool:
    try:
        with open(p, "r", encoding="utf-8", errors="replace") as f:
            head = f.read(20000)
    except OSError:
        return False
    return "\nlevels:" in head or head.startswith("levels:")
