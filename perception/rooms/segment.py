"""Segmentation assembly: :func:`segment_spaces`, the public entry of stage 3 (the free
space's box, a reduced copy for fine plans, speck clean-up, doors given or detected,
isolated fragments, corridor or room). docs/rooms.md, "Method"."""

from __future__ import annotations

import math
from typing import Sequence

import cv2
import numpy as np

from perception.rooms.continuation import close_continuations, close_given, reopen_continuations
from perception.rooms.doorways import _detect
from perception.rooms.fill import _edt, _fill_from_neighbours, _fill_in_boxes
from perception.rooms.given_doors import _cut_given_doors
from perception.rooms.kinds import _classify
from perception.rooms.spaces import Doorway, Point, Segmentation


def segment_spaces(
    free: np.ndarray,
    m_per_px: float,
    *,
    room_seeds_px: Sequence | None = None,
    doors: Sequence[dict] | None = None,
    door_width_m: tuple[float, float] = (0.6, 2.0),
    door_contrast: float = 1.25,
    door_rise_m: float = 0.1,
    min_space_m2: float = 2.0,
    gap_min_m: float = 0.25,
    speck_m: float = 0.15,
    open_frac: float = 0.8,
    corridor_elongation: float = 5.0,
    work_m_per_px: float = 0.05,
    clearance_px: np.ndarray | None = None,
    opening_m: float = 3.0,
    opening_contrast: float = 1.5,
    wall_lines: bool = True,
    continue_walls: bool = True,
) -> Segmentation:
    """Split free space into rooms and corridors joined by doorways.

    ``free``: bool (rows, cols), True = free. ``m_per_px``: metres per pixel.
    ``room_seeds_px``: optional label points ``(col, row)`` or ``(name, (col, row))`` of known
    rooms; no two end in one space (detection only), named ones give :attr:`names`.
    ``doors``: optional ``[{"centre_px": (col, row), "width_m": w}, ...]``; when given they
    are the only cuts (no detection). ``door_width_m``: (min, max) clear width of a door.
    ``door_contrast``, ``door_rise_m``: a doorway's neighbours on both sides must have a
    clearance at least ``door_contrast`` times and ``door_rise_m`` metres above the
    doorway's half width. ``min_space_m2``: smaller fragments are merged into a neighbour.
    ``corridor_elongation``: area / width**2 from which a space is a corridor.
    ``work_m_per_px``: plans finer than this are analysed for doorways at about this
    resolution (labels are always at full resolution for given doors). ``clearance_px``:
    the exact Euclidean distance transform (float32 px, ``cv2.DIST_MASK_PRECISE``) of a mask
    ``free`` is made of whole 8-connected components of (so it is ``free``'s own on
    ``free``), when the caller has it; else it is computed. ``opening_m``: the widest
    opening (saddle or wall-line gap) that still makes a room of its own;
    ``opening_contrast``: both sides of a saddle wider than a door must be this times
    wider; ``wall_lines``: close gaps of straight wall lines (docs/rooms.md, step 5b);
    ``continue_walls`` (with ``wall_lines``): close door-wide gaps of walls that go on
    beyond them first, given doors included (step 0, :mod:`perception.rooms.continuation`).
    """
    free = np.ascontiguousarray(np.asarray(free, dtype=bool))
    if free.ndim != 2:
        raise ValueError(f"free must be a 2-D mask, got shape {free.shape}")
    if not m_per_px > 0:
        raise ValueError(f"m_per_px must be positive, got {m_per_px}")
    seeds, seed_names = _parse_seeds(room_seeds_px)
    # work on the bounding box of the free space (maps often have wide empty margins)
    bc, br, bw, bh = cv2.boundingRect(free.view(np.uint8))
    if bw == 0 or bh == 0:
        return Segmentation(labels=np.zeros(free.shape, np.int32), kinds={}, doorways=[])
    r0, r1 = max(0, br - 2), min(free.shape[0], br + bh + 2)
    c0, c1 = max(0, bc - 2), min(free.shape[1], bc + bw + 2)
    if (r1 - r0) * (c1 - c0) < 0.8 * free.size:
        def shift(p, dc, dr):
            return (p[0] + dc, p[1] + dr)
        sub = segment_spaces(
            free[r0:r1, c0:c1], m_per_px,
            room_seeds_px=[(n, shift(p, -c0, -r0)) if n is not None else shift(p, -c0, -r0)
                           for n, p in zip(seed_names, seeds)] or None,
            doors=None if doors is None else [dict(d, centre_px=shift(d["centre_px"], -c0, -r0))
                                              for d in doors],
            door_width_m=door_width_m, door_contrast=door_contrast, door_rise_m=door_rise_m,
            min_space_m2=min_space_m2, gap_min_m=gap_min_m, speck_m=speck_m,
            open_frac=open_frac, corridor_elongation=corridor_elongation,
            work_m_per_px=work_m_per_px,
            clearance_px=None if clearance_px is None else clearance_px[r0:r1, c0:c1],
            opening_m=opening_m, opening_contrast=opening_contrast, wall_lines=wall_lines,
            continue_walls=continue_walls)
        labels = np.zeros(free.shape, np.int32)
        labels[r0:r1, c0:c1] = sub.labels
        doorways = [Doorway(shift(d.centre_px, c0, r0), d.width_px,
                            (shift(d.ends_px[0], c0, r0), shift(d.ends_px[1], c0, r0)), d.spaces,
                            d.wall_line)
                    for d in sub.doorways]
        clutter = None
        if sub.clutter is not None:
            clutter = np.zeros(free.shape, bool)
            clutter[r0:r1, c0:c1] = sub.clutter
        return Segmentation(labels=labels, kinds=sub.kinds, doorways=doorways, names=sub.names,
                            clutter=clutter)
    factor = int(round(work_m_per_px / m_per_px)) if m_per_px < work_m_per_px / 1.5 else 1
    if factor > 1:
        return _segment_coarse(free, m_per_px, factor, seeds, seed_names, doors,
                               dict(door_width_m=door_width_m, door_contrast=door_contrast,
                                    door_rise_m=door_rise_m, min_space_m2=min_space_m2,
                                    gap_min_m=gap_min_m, speck_m=speck_m, open_frac=open_frac,
                                    corridor_elongation=corridor_elongation,
                                    work_m_per_px=work_m_per_px, opening_m=opening_m,
                                    opening_contrast=opening_contrast,
                                    wall_lines=wall_lines, continue_walls=continue_walls))

    # specks of wall (scan noise, dust) would make every nearby pixel a narrow passage
    space, space_dist = _prepared(free, speck_m / m_per_px, clearance_px)
    # both paths return raw labels, a look-up to the spaces and the spaces' areas, so the
    # whole image is relabelled once
    clutter = None
    if doors is not None:
        # a given door in a wall that goes on beyond it is the gap in the wall's line
        # (docs/rooms.md, step 0), not the narrowest chord through its centre
        closed, cont, at = (close_given(space, m_per_px, doors, door_width_m)
                            if wall_lines and continue_walls else (space, [], {}))
        rest = [d for i, d in enumerate(doors) if i not in at]
        raw, lut, area, doorways = _cut_given_doors(closed, m_per_px, rest)
        if cont:
            extra = reopen_continuations(raw, lut, area, [], cont, space, closed, m_per_px,
                                         0.0, 0.0, given=True)
            cut = iter(doorways)
            doorways = [extra[at[i]] if i in at else next(cut) for i in range(len(doors))]
    else:
        # walls that go on beyond a door are made whole first (docs/rooms.md, step 0)
        closed, cont = (close_continuations(space, m_per_px, door_width_m)
                        if wall_lines and continue_walls else (space, []))
        raw, lut, area, doorways, clutter = _detect(
            closed, _edt(closed) if cont else space_dist, m_per_px, seeds, door_width_m,
            door_contrast, door_rise_m, min_space_m2, work_m_per_px, gap_min_m, open_frac,
            opening=(opening_m, opening_contrast) if opening_m > door_width_m[1] else None,
            wall_lines=wall_lines, elongation=corridor_elongation,
        )
        if cont:
            doorways = reopen_continuations(raw, lut, area, doorways, cont, space, closed,
                                            m_per_px, min_space_m2, door_width_m[0])
    labels, area, doorways = _drop_isolated(raw, lut, area, doorways, min_space_m2 / m_per_px**2,
                                            space, 1.0 / m_per_px)
    kinds = _classify(labels, space_dist, m_per_px, doorways, corridor_elongation, area,
                      clutter=clutter)
    if space is not free:
        labels[~free] = 0
    names: dict[int, str] = {}
    for name, (c, r) in zip(seed_names, seeds):
        if name is None:
            continue
        ri, ci = int(round(r)), int(round(c))
        if 0 <= ri < labels.shape[0] and 0 <= ci < labels.shape[1]:
            lab = int(labels[ri, ci])
            if lab and lab not in names:
                names[lab] = name
    if clutter is not None:
        clutter &= ~free
    return Segmentation(labels=labels, kinds=kinds, doorways=doorways, names=names,
                        clutter=clutter)


def _segment_coarse(free, m_per_px, f, seeds, seed_names, doors, kw) -> Segmentation:
    """Segment a plan finer than ``work_m_per_px`` on a copy reduced ``f`` times (a block is
    free when most of it is), then bring labels and doorways back to full resolution.

    Doorways, rooms and corridors are metre-sized, so ~5 cm blocks lose nothing that
    matters, and the full-resolution work is one reduction, one enlargement and a mask.
    """
    rows, cols = free.shape
    rc, cc = -(-rows // f), -(-cols // f)
    padded = np.zeros((rc * f, cc * f), np.uint8)
    padded[:rows, :cols] = free
    coarse = cv2.resize(padded * np.uint8(255), (cc, rc), interpolation=cv2.INTER_AREA) >= 128
    del padded

    def down(p):
        return ((p[0] - (f - 1) / 2) / f, (p[1] - (f - 1) / 2) / f)

    def up(p):
        return (p[0] * f + (f - 1) / 2, p[1] * f + (f - 1) / 2)

    cdoors = None if doors is None else [dict(d, centre_px=down(d["centre_px"])) for d in doors]
    cseeds = [(n, down(p)) if n is not None else down(p) for n, p in zip(seed_names, seeds)]
    seg = segment_spaces(coarse, m_per_px * f, room_seeds_px=cseeds or None, doors=cdoors, **kw)
    lab_c = seg.labels
    # free pixels of a block that was wall take a neighbouring block's space
    grown = cv2.dilate(lab_c.astype(np.float32), np.ones((3, 3), np.uint8)).astype(np.int32)
    lab_c = np.where(lab_c > 0, lab_c, grown)
    labels = np.repeat(np.repeat(lab_c, f, axis=0), f, axis=1)[:rows, :cols]
    labels[~free] = 0
    doorways = [Doorway(up(d.centre_px), d.width_px * f, (up(d.ends_px[0]), up(d.ends_px[1])),
                        d.spaces, d.wall_line) for d in seg.doorways]
    clutter = None
    if seg.clutter is not None:
        clutter = np.repeat(np.repeat(seg.clutter, f, axis=0), f, axis=1)[:rows, :cols] & ~free
    return Segmentation(labels=np.ascontiguousarray(labels), kinds=seg.kinds,
                        doorways=doorways, names=seg.names, clutter=clutter)


def _prepared(free: np.ndarray, speck_px: float,
              clearance_px: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """``(space, distance)``: ``free`` without wall specks (:func:`_without_specks`) and its
    :func:`_edt`; with no speck to fill, the caller's ``clearance_px`` (segment_spaces) on
    ``free``, 0 elsewhere."""
    space = _without_specks(free, speck_px)
    if space is free and clearance_px is not None and clearance_px.shape == free.shape:
        return space, np.multiply(clearance_px, free, dtype=np.float32)
    return space, _edt(space)


def _without_specks(free: np.ndarray, speck_px: float) -> np.ndarray:
    """``free`` with wall blobs smaller than ``speck_px`` on both sides made free."""
    if speck_px < 1.0:
        return free
    n, lab, stats, _ = cv2.connectedComponentsWithStats((~free).view(np.uint8), connectivity=8)
    x, y, w, h = (stats[:, i] for i in range(4))
    rows, cols = free.shape
    small = (w <= speck_px) & (h <= speck_px)
    # a blob cut by the image border may be part of a larger wall
    small &= (x > 0) & (y > 0) & (x + w < cols) & (y + h < rows)
    small[0] = False  # label 0 is the free space itself
    if not small.any():
        return free
    return free | small[lab]


def _drop_isolated(raw: np.ndarray, lut: np.ndarray, area: np.ndarray, doorways: list,
                   min_area_px: float, free: np.ndarray, attach_px: float):
    """Free specks smaller than ``min_area_px`` that no doorway joins to a space are no space
    of their own: they join the nearest space within ``attach_px`` (free pixels boxed in by
    furniture or scan noise belong to the room around them), else they stay 0. The rest is
    renumbered 1..n, and the doorways' spaces with it.

    The spaces are ``lut[raw]`` with areas ``area`` (px, per space); returns the labels
    (int32, one look-up of ``raw``), the new areas and the doorways."""
    n = lut.size and int(lut.max())
    area = np.asarray(area, np.int64)[:n + 1]
    joined = np.zeros(n + 1, bool)
    for d in doorways:
        joined[list(d.spaces)] = True
    keep = (area >= min_area_px) | joined
    keep[0] = False
    lut2 = np.zeros(n + 1, np.int32)
    lut2[keep] = np.arange(1, int(keep.sum()) + 1, dtype=np.int32)
    doorways = [Doorway(d.centre_px, d.width_px, d.ends_px,
                        (int(lut2[d.spaces[0]]), int(lut2[d.spaces[1]])), d.wall_line)
                for d in doorways]
    comp = lut2[lut]
    labels = comp.take(raw)
    new_area = np.zeros(int(keep.sum()) + 1, np.int64)
    new_area[lut2[keep]] = area[keep]
    dropped = ~keep
    dropped[0] = False
    if dropped.any():
        done = False
        if int(dropped.sum()) <= 64:
            # every other free pixel is labelled: the holes are the dropped specks' pixels
            # (found by one look-up), filled in windows around them
            # (a dropped speck's pixel is unlabelled now but was not in raw: two compares
            # find the few candidates faster than a second look-up of the whole image)
            at = np.flatnonzero((labels == 0) & (raw != 0))
            at = at[dropped[lut[raw.ravel()[at]]]]
            rr, cc = np.divmod(at, raw.shape[1])
            which = lut[raw[rr, cc]]
            # each speck's box, by speck label (grouped by one sort, not a pass per speck)
            order = np.argsort(which, kind="stable")
            wo, ro, co = which[order], rr[order], cc[order]
            starts = np.flatnonzero(np.r_[True, wo[1:] != wo[:-1]]) if wo.size else wo
            boxes = list(zip(np.minimum.reduceat(ro, starts).tolist(),
                             (np.maximum.reduceat(ro, starts) + 1).tolist(),
                             np.minimum.reduceat(co, starts).tolist(),
                             (np.maximum.reduceat(co, starts) + 1).tolist())) if wo.size else []
            hole = np.zeros(labels.shape, bool)
            hole[rr, cc] = free[rr, cc]
            done = _fill_in_boxes(labels, hole, boxes, new_area, margin=int(math.ceil(attach_px)) + 2,
                                  max_dist_px=attach_px, total=int(np.count_nonzero(hole[rr, cc])))
        if not done:
            labels = _fill_from_neighbours(labels, free, max_dist_px=attach_px, area=new_area)
    return labels, new_area, doorways


def _parse_seeds(room_seeds_px) -> tuple[list[Point], list[str | None]]:
    pts: list[Point] = []
    names: list[str | None] = []
    for s in room_seeds_px or ():
        if len(s) == 2 and isinstance(s[0], str):
            names.append(s[0])
            pts.append((float(s[1][0]), float(s[1][1])))
        else:
            names.append(None)
            pts.append((float(s[0]), float(s[1])))
    return pts, names
