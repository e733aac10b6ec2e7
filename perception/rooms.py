"""Doorways and rooms: split the free space of a plan into spaces joined by doorways.

Stage 3 of perception. :func:`segment_spaces` takes a boolean free-space mask and its scale
and returns a :class:`Segmentation`: a label image (0 = not free, 1..n = space), the kind of
every space (``"room"`` or ``"corridor"``) and the doorways between spaces.

Coordinates: pixel ``(col, row)``, origin top-left, the centre of pixel ``(c, r)`` at
``(c, r)``. Lengths are metres in every parameter (``*_m``, ``*_m2``) and pixels in every
result field named ``*_px``; ``m_per_px`` converts.

Method (``docs/rooms.md``):

* **Doors given** (annotations): each door is cut across its narrowest chord through its
  centre (the shortest free run through the centre over all orientations) and the free
  space is labelled into components.
* **Doors detected**: a doorway is a saddle of the Euclidean distance transform (EDT): a
  local minimum of clearance along the centre line between two wider spaces. The watershed
  of the EDT gives one basin per clearance maximum; neighbouring basins are merged from the
  widest connection down (a persistence hierarchy) unless the connection is a doorway (its
  width within ``door_width_m`` and both sides wider by ``door_contrast`` / ``door_rise_m``)
  or a gap too narrow to be a door between two such spaces. Fragments smaller than
  ``min_space_m2`` are then merged into the neighbour they are most widely open to.
  Openings wider than a door (up to ``opening_m``) cut where the narrowing is clear
  (``opening_contrast``), and gaps in straight wall lines (:mod:`perception.wall_lines`)
  cut rooms shallower than their opening (bays); a corridor is not split by them. With
  ``room_seeds_px`` two seeds never end in one space: their basins are kept apart at the
  narrowest place between them.
* **Corridor or room**: a space is a corridor when it is long for its width
  (``area / width**2 >= corridor_elongation``, width = 4 x mean clearance, which is exact
  for a strip), or moderately long with three or more doorways.

Only numpy, scipy and OpenCV; loops run over candidate doorways and regions, never pixels.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Sequence

import cv2
import numpy as np

Point = tuple[float, float]

__all__ = ["Doorway", "Segmentation", "segment_spaces"]


@dataclass(frozen=True)
class Doorway:
    """A doorway between two spaces.

    ``centre_px`` is the middle of the opening ``(col, row)``; ``ends_px`` the two jamb
    points (the first wall pixel on each side along the narrowest chord); ``width_px`` the
    clear width of the opening in pixels (free run between the jambs); ``spaces`` the labels
    of the two spaces it joins (equal only for a given door that does not separate).
    """

    centre_px: Point
    width_px: float
    ends_px: tuple[Point, Point]
    spaces: tuple[int, int]

    def __post_init__(self):
        # plain Python numbers, so a doorway serialises (JSON, SQL) as it is
        f = object.__setattr__
        f(self, "centre_px", (float(self.centre_px[0]), float(self.centre_px[1])))
        f(self, "width_px", float(self.width_px))
        f(self, "ends_px", tuple((float(p[0]), float(p[1])) for p in self.ends_px))
        f(self, "spaces", (int(self.spaces[0]), int(self.spaces[1])))


@dataclass
class Segmentation:
    """The spaces of a plan.

    ``labels`` int32 (rows, cols): 0 where not free, k in 1..n for space k (every free pixel
    is labelled). ``kinds`` maps each label to ``"room"`` or ``"corridor"``. ``doorways``
    lists the doorways found (or given). ``names`` maps labels to the names of the room
    seeds that fell in them (empty without named seeds).
    """

    labels: np.ndarray
    kinds: dict[int, str]
    doorways: list[Doorway]
    names: dict[int, str] = field(default_factory=dict)
    #: bool (rows, cols) or None: obstacle pixels that are no structure (furniture, specks
    #: standing apart from every wall; perception.wall_lines.clutter_mask), when known
    clutter: np.ndarray | None = None

    @property
    def n_spaces(self) -> int:
        """Number of spaces (labels 1..n)."""
        return len(self.kinds)


# ---------------------------------------------------------------------------------------
# public API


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
    wider; ``wall_lines``: close gaps of straight wall lines (docs/rooms.md, step 5b).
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
            opening_m=opening_m, opening_contrast=opening_contrast, wall_lines=wall_lines)
        labels = np.zeros(free.shape, np.int32)
        labels[r0:r1, c0:c1] = sub.labels
        doorways = [Doorway(shift(d.centre_px, c0, r0), d.width_px,
                            (shift(d.ends_px[0], c0, r0), shift(d.ends_px[1], c0, r0)), d.spaces)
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
                                    wall_lines=wall_lines))

    # specks of wall (scan noise, dust) would make every nearby pixel a narrow passage
    space, space_dist = _prepared(free, speck_m / m_per_px, clearance_px)
    # both paths return raw labels, a look-up to the spaces and the spaces' areas, so the
    # whole image is relabelled once
    clutter = None
    if doors is not None:
        raw, lut, area, doorways = _cut_given_doors(space, m_per_px, doors)
    else:
        raw, lut, area, doorways, clutter = _detect(
            space, space_dist, m_per_px, seeds, door_width_m, door_contrast, door_rise_m,
            min_space_m2, work_m_per_px, gap_min_m, open_frac,
            opening=(opening_m, opening_contrast) if opening_m > door_width_m[1] else None,
            wall_lines=wall_lines, elongation=corridor_elongation,
        )
    labels, area, doorways = _drop_isolated(raw, lut, area, doorways, min_space_m2 / m_per_px**2,
                                            space, 1.0 / m_per_px)
    kinds = _classify(labels, space_dist, m_per_px, doorways, corridor_elongation, area)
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


def attach_stray_free(labels: np.ndarray, free: np.ndarray, m_per_px: float,
                      reach_m: float = 1.0, clutter_m: float = 4.0,
                      clutter: np.ndarray | None = None,
                      furniture: list | None = None) -> np.ndarray:
    """``labels`` (int32, rows x cols; 0 = no space) with two kinds of pixels no space held
    given to the space beside them, in place:

    * free pixels apart from the segmented free space (scan noise in a wall, a pixel boxed
      in by furniture): the label of the nearest labelled pixel within ``reach_m`` (farther
      ones stay 0);
    * clutter: obstacle components under ``clutter_m`` across standing apart from every
      wall (furniture, small unknown patches, scan specks standing in a room; the ROSE²
      idea: what is not structure is part of the room it stands in, as the ground truth
      draws rooms): the label of the nearest labelled pixel within ``clutter_m / 2``.
      Walls, and furniture standing against a wall, belong to the wall's component and
      stay 0. ``clutter``: that mask (:attr:`Segmentation.clutter`), when known; else it is
      found here, among the obstacles around ``labels``' spaces.
    * ``furniture`` (:func:`perception.wall_lines.furniture_pieces`, or None): an
      occupancy map's grey shapes thicker than a wall, standing against a wall or not:
      each piece whole the label most labelled pixels around it carry (a piece with none
      around it: the nearest labelled pixel within ``clutter_m / 2``, as clutter).

    ``free`` bool (rows, cols). The pixels are found in 64 px tiles, so only windows around
    them are transformed."""
    if clutter is None:
        from perception.wall_lines import clutter_mask, structure

        clutter = clutter_mask(labels > 0, structure(labels > 0, m_per_px, clutter_m))
    # (clutter is not free, so no space holds it yet)
    if furniture:
        clutter = clutter | _give_furniture(labels, furniture)
    _fill_holes_near(labels, clutter, clutter_m / 2 / m_per_px)
    at = np.flatnonzero(free.ravel() & (labels.ravel() == 0))
    if at.size:
        # most specks touch a space within a few pixels: the largest label in a window
        # of 4 px (0.2 m at 5 cm) around each settles them; the rest look for their
        # nearest space
        rows, cols = labels.shape
        k = min(4, max(1, int(reach_m / m_per_px)))
        rr, cc = np.divmod(at, cols)
        d = np.arange(-k, k + 1)
        wr = np.clip(rr[:, None, None] + d[None, :, None], 0, rows - 1)
        wc = np.clip(cc[:, None, None] + d[None, None, :], 0, cols - 1)
        got = labels[wr, wc].reshape(at.size, -1).max(axis=1)
        np.put(labels, at, got)  # (in place, whatever the strides)
        rest = at[got == 0]
        if rest.size:
            hole = np.zeros(labels.shape, bool)
            hole.ravel()[rest] = True
            _fill_holes_near(labels, hole, reach_m / m_per_px)
    return labels


def _give_furniture(labels: np.ndarray, pieces) -> np.ndarray:
    """Each piece of furniture (``(row0, col0, mask)``,
    :func:`perception.wall_lines.furniture_pieces`) takes, whole where no space holds it
    yet, the label most of the labelled pixels around it carry (in place): the room it
    stands in is the one it faces, even against a wall thinner than the piece is deep,
    where the room behind the wall is nearer to its far pixels. Returns the pixels of the
    pieces with no labelled pixel around them (bool (rows, cols), for the nearest-space
    fill)."""
    rest = np.zeros(labels.shape, bool)
    one = np.ones((3, 3), np.uint8)
    for r0, c0, piece in pieces:
        r1, c1 = r0 + piece.shape[0], c0 + piece.shape[1]
        lab = labels[r0:r1, c0:c1]
        around = lab[cv2.dilate(piece.view(np.uint8), one).view(bool) & ~piece]
        around = around[around > 0]
        hole = piece & (lab == 0)
        if around.size:
            lab[hole] = np.bincount(around).argmax()
        else:
            rest[r0:r1, c0:c1] |= hole
    return rest


def _fill_holes_near(labels: np.ndarray, hole: np.ndarray, reach_px: float) -> None:
    """Pixels of ``hole`` take the label of the nearest labelled pixel within ``reach_px``
    (in place), found in windows around 64 px tiles of holes."""
    at = np.flatnonzero(hole)
    if at.size == 0:
        return
    rows, cols = labels.shape
    rr, cc = np.divmod(at, cols)
    tile = 64
    key = (rr // tile) * (cols // tile + 1) + cc // tile
    order = np.argsort(key, kind="stable")
    key, rr, cc = key[order], rr[order], cc[order]
    starts = np.flatnonzero(np.r_[True, key[1:] != key[:-1]])
    boxes = list(zip(np.minimum.reduceat(rr, starts).tolist(),
                     (np.maximum.reduceat(rr, starts) + 1).tolist(),
                     np.minimum.reduceat(cc, starts).tolist(),
                     (np.maximum.reduceat(cc, starts) + 1).tolist()))
    if not _fill_in_boxes(labels, hole, boxes, None, margin=int(math.ceil(reach_px)) + 2,
                          max_dist_px=reach_px, total=int(at.size)):
        _fill_from_neighbours(labels, hole | (labels > 0), max_dist_px=reach_px)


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
                        d.spaces) for d in seg.doorways]
    clutter = None
    if seg.clutter is not None:
        clutter = np.repeat(np.repeat(seg.clutter, f, axis=0), f, axis=1)[:rows, :cols] & ~free
    return Segmentation(labels=np.ascontiguousarray(labels), kinds=seg.kinds,
                        doorways=doorways, names=seg.names, clutter=clutter)


# ---------------------------------------------------------------------------------------
# helpers shared by both paths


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
                        (int(lut2[d.spaces[0]]), int(lut2[d.spaces[1]]))) for d in doorways]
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


def _edt(free: np.ndarray) -> np.ndarray:
    """Exact Euclidean distance (px) from each free pixel centre to the nearest wall pixel."""
    return cv2.distanceTransform(free.view(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_PRECISE)


def _fill_from_neighbours(labels: np.ndarray, free: np.ndarray,
                          max_dist_px: float = np.inf, area: np.ndarray | None = None,
                          boxes=None) -> np.ndarray:
    """Give free pixels still labelled 0 the label of the nearest labelled pixel within
    ``max_dist_px`` (in place); ``area`` (pixels per label), when given, is updated.
    ``boxes``: optional ``(r0, r1, c0, c1)`` windows known to hold every unlabelled pixel
    (the cut lines), so only small windows around them are transformed.

    Only cut lines and closed slits are unlabelled, so the nearest labelled pixel is next
    to them on their own side of the wall.
    """
    hole = free & (labels == 0)
    if boxes is not None:
        if np.isfinite(max_dist_px):
            # the reach bounds every path that counts: windows that wide are exact
            if _fill_in_boxes(labels, hole, boxes, area, margin=int(math.ceil(max_dist_px)) + 2,
                              max_dist_px=max_dist_px):
                return labels
        elif _fill_in_boxes(labels, hole, boxes, area):
            return labels
    rows, cols = labels.shape
    if np.isfinite(max_dist_px):
        hr = np.flatnonzero(hole.any(axis=1))
        if hr.size == 0:
            return labels
        r0, r1 = int(hr[0]), int(hr[-1]) + 1
        hc = np.flatnonzero(hole[r0:r1].any(axis=0))
        c0, c1 = int(hc[0]), int(hc[-1]) + 1
        # a distance within the reach comes from a path within it: a window around the
        # holes gives the same nearest pixel (the transform treats the border as far)
        e = int(math.ceil(max_dist_px)) + 2
        r0, r1, c0, c1 = max(0, r0 - e), min(rows, r1 + e), max(0, c0 - e), min(cols, c1 + e)
    else:
        if not hole.any():
            return labels
        r0, r1, c0, c1 = 0, rows, 0, cols
    win = labels[r0:r1, c0:c1]
    hole = hole[r0:r1, c0:c1]
    known = win > 0
    if not known.any():
        return labels
    # nearest known pixel: labels of the zero pixels of ~known, numbered in raster order
    dist, idx = cv2.distanceTransformWithLabels((~known).view(np.uint8), cv2.DIST_L2, 3,
                                                labelType=cv2.DIST_LABEL_PIXEL)
    if np.isfinite(max_dist_px):
        hole &= dist <= max_dist_px
    lut = np.concatenate([[0], win[known]])
    got = lut[idx[hole]]
    win[hole] = got
    if area is not None and got.size:
        area += np.bincount(got, minlength=area.size)[:area.size]
        area[0] -= got.size
    return labels


def _fill_through_holes(labels: np.ndarray, free: np.ndarray, area: np.ndarray) -> np.ndarray:
    """Give the free pixels still labelled 0 (cut lines, slits opened away) the label of a
    labelled pixel they touch through such pixels, in place; ``area`` (pixels per label) is
    updated. Rounds of contact: a pixel takes the label of a neighbour labelled in an
    earlier round, 4-neighbours first (up, left, right, down), then the diagonals, so a cut
    line's pixel joins the space above or left of it and a slit the space it opens into.
    Free pixels no labelled pixel reaches that way (specks apart from every space) take
    the nearest label (:func:`_fill_from_neighbours`)."""
    rows, cols = labels.shape
    flat = labels.ravel()
    todo = np.flatnonzero(free.ravel() & (flat == 0))
    if todo.size == 0:
        return labels
    r, c = np.divmod(todo, cols)
    # a pixel on the image's edge has no neighbour there: it waits for the fallback
    inner = (r > 0) & (r < rows - 1) & (c > 0) & (c < cols - 1)
    late = todo[~inner]
    todo = todo[inner]
    offs = np.array([-cols, -1, 1, cols, -cols - 1, -cols + 1, cols - 1, cols + 1], np.int64)
    while todo.size:
        nb = flat[todo[:, None] + offs]                      # (n, 8) labels of the neighbours
        has = nb > 0
        got = has.any(axis=1)
        if not got.any():
            break
        first = np.argmax(has, axis=1)
        at, lab = todo[got], nb[got, first[got]]
        flat[at] = lab                                       # all at once: one round
        area += np.bincount(lab, minlength=area.size)[:area.size]
        area[0] -= lab.size
        todo = todo[~got]
    if todo.size or late.size:
        labels = _fill_from_neighbours(labels, free, area=area)
    return labels


def _fill_in_boxes(labels: np.ndarray, hole: np.ndarray, boxes, area, margin: int = 8,
                   max_dist_px: float | None = None, total: int | None = None) -> bool:
    """:func:`_fill_from_neighbours` for holes inside ``boxes``, each window widened by
    ``margin``: a hole pixel whose nearest labelled pixel lies within the margin gets the
    same one as from the whole image (a shorter path stays inside the window). With
    ``max_dist_px`` (< margin) pixels farther than that stay 0, as they would. Returns
    False, changing nothing, when some hole pixel is not settled that way. ``total``: the
    number of hole pixels, when known."""
    rows, cols = labels.shape
    total = int(np.count_nonzero(hole)) if total is None else total
    if total == 0:
        return True
    flat_l = labels.ravel()
    got_idx, got_lab, seen = [], [], []
    for r0, r1, c0, c1 in boxes:
        r0, r1 = max(0, int(r0) - margin), min(rows, int(r1) + margin)
        c0, c1 = max(0, int(c0) - margin), min(cols, int(c1) + margin)
        if r0 >= r1 or c0 >= c1:
            continue
        win = labels[r0:r1, c0:c1]
        h = hole[r0:r1, c0:c1]
        if not h.any():
            continue
        known = win > 0
        if not known.any():
            if max_dist_px is None:
                return False
            continue
        dist, idx = cv2.distanceTransformWithLabels((~known).view(np.uint8), cv2.DIST_L2, 3,
                                                    labelType=cv2.DIST_LABEL_PIXEL)
        ok = h & (dist <= (margin if max_dist_px is None else max_dist_px))
        rr, cc = np.nonzero(h)
        seen.append((rr + r0) * cols + (cc + c0))
        rr, cc = np.nonzero(ok)
        got_idx.append((rr + r0) * cols + (cc + c0))
        got_lab.append(np.concatenate([[0], win[known]])[idx[ok]])
    # every hole pixel must lie in some window; without a reach, every one must be settled
    if not seen or np.unique(np.concatenate(seen)).size != total:
        return False
    if not got_idx:
        return True
    at = np.concatenate(got_idx)
    lab = np.concatenate(got_lab)
    at, first = np.unique(at, return_index=True)
    if max_dist_px is None and at.size != total:
        return False
    lab = lab[first].astype(np.int32)
    flat_l[at] = lab
    if area is not None:
        area += np.bincount(lab, minlength=area.size)[:area.size]
        area[0] -= lab.size
    return True


class _Rays:
    """Ray look-ups over one free mask, padded with wall so no sample needs a bounds test
    (outside the image is wall, as for a run that leaves it)."""

    def __init__(self, free: np.ndarray, reach_px: float):
        self.rows, self.cols = free.shape
        self.pad = p = int(math.ceil(reach_px)) + 2
        wall = np.ones((self.rows + 2 * p, self.cols + 2 * p), bool)
        np.logical_not(free, out=wall[p:p + self.rows, p:p + self.cols])
        self.wall = wall.ravel()
        self.width = self.cols + 2 * self.pad

    def runs(self, pts: np.ndarray, reach_px: float, n_angles: int):
        """Free runs through every point of ``pts`` (float (n, 2) ``(col, row)``) in
        ``n_angles`` orientations: ``(fwd, back, angles)``, ``fwd``/``back`` (n, n_angles)
        the distance (px, sample step 1) to the first wall sample each way, inf when none
        within ``reach_px``; ``back`` is inf for a point whose own pixel is not free."""
        step = 1.0
        t = np.arange(step, reach_px + step, step)
        ang = np.arange(n_angles) * (np.pi / n_angles)
        dc, dr = np.cos(ang)[None, :, None], np.sin(ang)[None, :, None]
        c0, r0 = pts[:, 0][:, None, None], pts[:, 1][:, None, None]
        ci, ri = np.rint(pts[:, 0]).astype(np.int64), np.rint(pts[:, 1]).astype(np.int64)
        ok = (ri >= 0) & (ri < self.rows) & (ci >= 0) & (ci < self.cols)
        ok[ok] = ~self.wall[(ri[ok] + self.pad) * self.width + ci[ok] + self.pad]
        # every sample stays inside the padding when the points are inside the image and
        # the rays no longer than it; else samples are clipped to it (still wall)
        spare = self.pad - (t[-1] if t.size else 0.0) - 1.0
        inside = bool(pts.size) and bool(
            pts[:, 0].min() >= -spare and pts[:, 0].max() <= self.cols - 1 + spare
            and pts[:, 1].min() >= -spare and pts[:, 1].max() <= self.rows - 1 + spare)
        base = float(self.pad * self.width + self.pad)
        out = []
        for sign in (1.0, -1.0):
            # rounded in place: one (points, angles, samples) array each, not two
            fc = np.add(c0, sign * dc * t)
            np.rint(fc, out=fc)
            fr = np.add(r0, sign * dr * t)
            np.rint(fr, out=fr)
            if not inside:
                np.clip(fc, -self.pad, self.cols + self.pad - 1, out=fc)
                np.clip(fr, -self.pad, self.rows + self.pad - 1, out=fr)
            # whole numbers in float64 are exact here: one conversion to an index
            fr *= self.width
            fr += fc
            fr += base
            wall = self.wall.take(fr.astype(np.intp))
            first = wall.argmax(axis=2)
            hit = np.take_along_axis(wall, first[..., None], axis=2)[..., 0]
            out.append(np.where(hit, t[first], np.inf))
        fwd, back = out
        back[~ok] = np.inf
        return fwd, back, ang


def _best_chord(pts: np.ndarray, fwd: np.ndarray, back: np.ndarray, ang: np.ndarray,
                min_run_px: float = 0.0) -> tuple[Point, Point, float] | None:
    """The shortest of the runs of :meth:`_Rays.runs` (earlier point, then earlier angle, on
    ties) as ``(a, b, free length px)``, None when every run is infinite."""
    run = fwd + back
    if min_run_px > 0:
        run = np.where(run - 1.0 >= min_run_px, run, np.inf)
    flat = int(np.argmin(run))  # row-major: earlier centre wins ties
    i, k = divmod(flat, ang.size)
    if not np.isfinite(run[i, k]):
        return None
    cx, cy = pts[i]
    return _chord(cx, cy, ang[k], fwd[i, k], back[i, k], float(run[i, k]))


def _chord(cx, cy, angle: float, fwd, back, run: float) -> tuple[Point, Point, float]:
    """``(a, b, free length px)`` of the run through ``(cx, cy)`` at ``angle``: ``fwd`` ahead,
    ``back`` behind (px), ``run`` their sum."""
    ca, sa = math.cos(angle), math.sin(angle)
    return (cx + ca * fwd, cy + sa * fwd), (cx - ca * back, cy - sa * back), max(run - 1.0, 0.0)


def _narrowest_chord(free: np.ndarray, centres, reach_px: float, n_angles: int = 72,
                     min_run_px: float = 0.0, rays: _Rays | None = None) -> tuple[Point, Point, float] | None:
    """Shortest free run through any of ``centres`` (one point or a list) over all orientations.

    Returns the two wall points ``(col, row)`` where the run ends and its free length (px),
    or None when every run is longer than ``2 * reach_px`` (or shorter than ``min_run_px``)
    or no centre is free. Ties go to the earlier centre. All centres, angles and ray
    samples are looked up at once (``rays``: a :class:`_Rays` of ``free`` to reuse).
    """
    pts = np.atleast_2d(np.asarray(centres, np.float64))
    if rays is None:
        rays = _Rays(free, reach_px)
    fwd, back, ang = rays.runs(pts, reach_px, n_angles)
    return _best_chord(pts, fwd, back, ang, min_run_px)


def _side_labels(labels: np.ndarray, a: Point, b: Point, depth_px: float) -> tuple[int, int]:
    """The most common nonzero label on each side of chord a-b, within ``depth_px``."""
    return _sides_of(labels, [(a, b, 0.0)], depth_px)[0]


def _sides_of(labels: np.ndarray, chords, depth_px: float) -> list[tuple[int, int]]:
    """:func:`_side_labels` of every chord ``(a, b, width)``, all samples looked up at once
    (the most common label, the smallest on ties, 0 when none)."""
    if not chords:
        return []
    rows, cols = labels.shape
    a = np.array([c[0] for c in chords], np.float64)
    b = np.array([c[1] for c in chords], np.float64)
    mc, mr = (a[:, 0] + b[:, 0]) / 2, (a[:, 1] + b[:, 1]) / 2
    vc, vr = b[:, 0] - a[:, 0], b[:, 1] - a[:, 1]
    n = np.array([math.hypot(x, y) or 1.0 for x, y in zip(vc.tolist(), vr.tolist())])
    nc, nr = -vr / n, vc / n  # unit normal
    along = np.linspace(-0.3, 0.3, 7)[None, :, None]
    depth = np.arange(1.5, max(depth_px, 2.0) + 0.5, 1.0)
    out = []
    m = len(chords)
    for sign in (1.0, -1.0):
        sd = (sign * depth)[None, None, :]
        cc = mc[:, None, None] + along * vc[:, None, None] + sd * nc[:, None, None]
        rr = mr[:, None, None] + along * vr[:, None, None] + sd * nr[:, None, None]
        cc, rr = np.rint(cc).astype(np.int64).reshape(m, -1), np.rint(rr).astype(np.int64).reshape(m, -1)
        ok = (cc >= 0) & (cc < cols) & (rr >= 0) & (rr < rows)
        v = np.where(ok, labels[np.clip(rr, 0, rows - 1), np.clip(cc, 0, cols - 1)], 0)
        # mode of each row's nonzero labels: count (row, label) pairs, most first
        row = np.broadcast_to(np.arange(m)[:, None], v.shape)[v > 0]
        lab = v[v > 0].astype(np.int64)
        best = np.zeros(m, np.int64)
        if lab.size:
            key, cnt = np.unique(row * (int(lab.max()) + 1) + lab, return_counts=True)
            kr, kl = np.divmod(key, int(lab.max()) + 1)
            o = np.lexsort((kl, -cnt, kr))
            first = o[np.r_[True, kr[o][1:] != kr[o][:-1]]]
            best[kr[first]] = kl[first]
        out.append(best)
    return [(int(x), int(y)) for x, y in zip(out[0].tolist(), out[1].tolist())]


# ---------------------------------------------------------------------------------------
# doors given


def _cut_given_doors(free: np.ndarray, m_per_px: float, doors: Sequence[dict],
                     search_m: float = 0.3):
    """Cut each given door across the narrowest chord near its centre.

    The chord is the narrowest through the centre, if its width is 0.5-1.5 x the door's.
    Otherwise the annotated centre is off the opening (a click on the wall, or in front of
    the door): chords through points within ``search_m`` of it are tried, nearest first, and
    the one whose width is closest to the door's wins.
    """
    rows, cols = free.shape
    cut = free.copy()
    chords = []
    step = max(1.0, 0.1 / m_per_px)
    k = int(search_m / m_per_px / step)
    g = np.arange(-k, k + 1) * step
    gc, gr = np.meshgrid(g, g)
    near = np.hypot(gc, gr) <= search_m / m_per_px + 1e-9
    offs = np.stack([gc[near], gr[near]], 1)
    offs = offs[np.argsort(np.hypot(offs[:, 0], offs[:, 1]), kind="stable")]
    widths = [float(d.get("width_m") or 1.0) / m_per_px for d in doors]
    reaches = np.array([max(1.5 * w, 6.0) for w in widths])
    rays = _Rays(free, float(reaches.max()) if reaches.size else 6.0)
    # the chord through every centre at once, rays as long as the longest; a wall beyond a
    # door's own reach (sample t >= reach + 1) counts as none
    centres = np.array([[float(v) for v in d["centre_px"]] for d in doors], np.float64).reshape(-1, 2)
    if len(doors):
        f_all, b_all, ang_all = rays.runs(centres, float(reaches.max()), 72)
        lim = (reaches + 1.0)[:, None]
        f_all = np.where(f_all < lim, f_all, np.inf)
        b_all = np.where(b_all < lim, b_all, np.inf)
    for i, (d, w_px) in enumerate(zip(doors, widths)):
        c, r = (float(v) for v in d["centre_px"])
        reach = float(reaches[i])
        ch = _best_chord(centres[i:i + 1], f_all[i:i + 1], b_all[i:i + 1], ang_all)
        if ch is None or not 0.5 * w_px <= ch[2] <= 1.5 * w_px:
            # off the opening: the chord nearby whose width is closest to the door's (all
            # nearby points' rays at once, then judged nearest first)
            pts = np.array([c, r]) + offs[1:]
            fwd, back, ang = rays.runs(pts, reach, 72)
            best = None
            for i in range(pts.shape[0]):
                alt = _best_chord(pts[i:i + 1], fwd[i:i + 1], back[i:i + 1], ang, 0.5 * w_px)
                if alt is not None and (best is None or abs(alt[2] - w_px) < abs(best[2] - w_px) - 0.5):
                    best = alt
            ch = best if best is not None else ch
        chords.append(ch)
        if ch is None:
            continue
        a, b, _ = ch
        cv2.line(cut.view(np.uint8), _ipt(a), _ipt(b), 0, 1, cv2.LINE_8)
    # 4-connectivity: an 8-connected cut line blocks every 4-connected path across it
    _, labels, st, _ = cv2.connectedComponentsWithStats(cut.view(np.uint8), connectivity=4,
                                                        ltype=cv2.CV_32S)
    area = st[:, cv2.CC_STAT_AREA].astype(np.int64)
    boxes = [(min(a[1], b[1]) - 1, max(a[1], b[1]) + 2, min(a[0], b[0]) - 1, max(a[0], b[0]) + 2)
             for a, b, _ in (ch for ch in chords if ch is not None)]
    labels = _fill_from_neighbours(labels, free, area=area, boxes=boxes)
    # renumber the labels in use 1..n (in order, so a side's most common label stays so)
    used = area > 0
    used[0] = False
    lut = np.zeros(area.size, np.int32)
    lut[used] = np.arange(1, int(used.sum()) + 1, dtype=np.int32)
    new_area = np.zeros(int(used.sum()) + 1, np.int64)
    new_area[1:] = area[used]
    sides = iter(_sides_of(labels, [ch for ch in chords if ch is not None],
                           depth_px=max(3.0, 0.3 / m_per_px)))
    doorways = []
    for d, ch in zip(doors, chords):
        c, r = (float(v) for v in d["centre_px"])
        if ch is None:  # no opening near the given centre: a doorway that separates nothing
            ri, ci = int(round(r)), int(round(c))
            inside = 0 <= ri < rows and 0 <= ci < cols
            lab = int(lut[labels[ri, ci]]) if inside else 0
            w = float(d.get("width_m") or 1.0) / m_per_px
            doorways.append(Doorway((c, r), w, ((c, r), (c, r)), (lab, lab)))
            continue
        a, b, w = ch
        sa, sb = next(sides)
        doorways.append(Doorway(((a[0] + b[0]) / 2, (a[1] + b[1]) / 2), w, (a, b),
                                (int(lut[sa]), int(lut[sb]))))
    return labels, lut, new_area, doorways


def _ipt(p: Point) -> tuple[int, int]:
    return int(round(p[0])), int(round(p[1]))


def _relabel(labels: np.ndarray) -> np.ndarray:
    """Renumber labels to 1..n in order of first appearance (0 stays 0)."""
    used = np.nonzero(np.bincount(labels.ravel()))[0]
    used = used[used > 0]
    lut = np.zeros(int(labels.max()) + 1, np.int32)
    lut[used] = np.arange(1, used.size + 1, dtype=np.int32)
    return lut[labels]


# ---------------------------------------------------------------------------------------
# doors detected


# Ridge directions (d_row, d_col) and the perpendicular of each: a doorway's centre is a
# maximum of clearance across the passage and a minimum along it.
_DIRS = [((0, 1), (1, 0)), ((1, 0), (0, 1)), ((1, 1), (1, -1)), ((1, -1), (1, 1))]


_REACH = 2


def _doorway_candidates(free, dist, m, door_width_m, contrast, rise_m, gap_min_m,
                        opening=None):
    """Centre points of narrow passages between wider spaces.

    A candidate pixel is a saddle of the clearance: not lower than its two neighbours
    across some direction and not higher than its two neighbours along the perpendicular
    (strictly lower than one of them, so a plateau counts once at each end). Its passage is
    accepted when its clear width (2 * clearance - 1 px) is within [gap_min_m, door max] and
    the largest clearance near each side, one window away along the passage, is at least
    ``contrast`` times and ``rise_m`` above its own. Returns (rows, cols, clearance_px,
    ridge direction index) of one point per passage (the narrowest of each cluster).
    """
    s_lo = (gap_min_m / m + 1.0) / 2.0
    s_hi = ((opening[0] if opening else door_width_m[1]) / m + 1.0) / 2.0
    k = 2 if m < 0.04 else 1  # compare over ~5-10 cm so pixel noise is not a saddle
    tol_across, tol_along = np.float32(0.5), np.float32(0.25)
    # shifted views of a padded copy (pad 0 = wall, so nothing at the border is a saddle),
    # a band of rows at a time so the temporaries stay in cache
    rows, cols = dist.shape
    padded = cv2.copyMakeBorder(dist, k, k, k, k, cv2.BORDER_CONSTANT, value=0)
    cand = [[] for _ in _DIRS]
    step = 32
    for r0 in range(0, rows, step):
        r1 = min(rows, r0 + step)
        d = dist[r0:r1]
        band = free[r0:r1] & (d >= s_lo) & (d <= s_hi)
        if not band.any():
            continue

        def nb(dr, dc):
            return padded[k + dr * k + r0:k + dr * k + r1, k + dc * k:k + dc * k + cols]

        # the tolerances added to the pixel's own clearance once, not to every neighbour's
        # (the same test up to float32 rounding at the tolerance's edge)
        d_up, d_down = d + tol_across, d - tol_along
        for i, (u, v) in enumerate(_DIRS):
            # u: along the passage (ridge); v: across it; the tolerances absorb the EDT's
            # sub-pixel ripple on digitised (scanned) walls
            sad = (band & (d_up >= np.maximum(nb(*v), nb(-v[0], -v[1])))
                   & (d_down <= np.minimum(nb(*u), nb(-u[0], -u[1]))))
            j = np.flatnonzero(sad)
            if j.size:
                cand[i].append(j + r0 * cols)
    cand = [(np.concatenate(c) if c else np.zeros(0, np.int64)) for c in cand]
    cand = [(c, np.full(c.size, i)) for i, c in enumerate(cand)]
    j = np.concatenate([c[0] for c in cand])
    kk = np.concatenate([c[1] for c in cand])
    rr, cc = np.divmod(j, cols)
    if rr.size == 0:
        return rr, cc, np.zeros(0), kk
    s = dist[rr, cc].astype(np.float64)

    # the widest clearance near each side of the passage, in windows beyond it
    rho = max(2, int(round(0.5 / m)))
    peak = cv2.dilate(dist, np.ones((2 * rho + 1, 2 * rho + 1), np.uint8))
    dirs = np.array([d[0] for d in _DIRS], np.float64)
    norm = np.hypot(dirs[:, 0], dirs[:, 1])
    ur, uc = dirs[kk, 0] / norm[kk], dirs[kk, 1] / norm[kk]
    off = s + rho + 1

    def side(sign):
        best = np.zeros(rr.size)
        for extra in range(_REACH):  # windows one after the other along the passage
            o = off + 2 * rho * extra
            r2 = np.rint(rr + sign * ur * o).astype(np.int64)
            c2 = np.rint(cc + sign * uc * o).astype(np.int64)
            inside = (r2 >= 0) & (r2 < rows) & (c2 >= 0) & (c2 < cols)  # outside: no space
            v = peak[np.clip(r2, 0, rows - 1), np.clip(c2, 0, cols - 1)]
            best = np.maximum(best, np.where(inside, v, 0.0))
        return best

    lower = np.minimum(side(1), side(-1))
    if opening:
        # wider than a door: an opening, a room of its own only behind a clear narrowing
        wide = (2 * s - 1) * m > door_width_m[1]
        ok = (lower >= np.where(wide, opening[1], contrast) * s) & (lower - s >= rise_m / m)
    else:
        ok = (lower >= contrast * s) & (lower - s >= rise_m / m)
    rr, cc, s, kk = rr[ok], cc[ok], s[ok], kk[ok]
    if rr.size == 0:
        return rr, cc, s, kk
    # one point per passage: narrowest first, each suppresses the candidates within its
    # half width (so a slit beside a door does not hide the door)
    taken = np.zeros(dist.shape, np.uint8)
    pick = []
    floor_px = 0.15 / m
    rl, cl, sl = rr.tolist(), cc.tolist(), s.tolist()  # plain numbers: thousands of looks
    for i in np.argsort(s, kind="stable").tolist():
        if taken[rl[i], cl[i]]:
            continue
        pick.append(i)
        cv2.circle(taken, (cl[i], rl[i]), int(math.ceil(max(sl[i], floor_px))), 1, -1)
    pick = np.asarray(pick, np.int64)
    return rr[pick], cc[pick], s[pick], kk[pick]


def _detect(free, free_dist, m_per_px, seeds, door_width_m, contrast, rise_m, min_space_m2, work_m,
            gap_min_m, open_frac, opening=None, wall_lines=False, elongation=5.0):
    factor = max(1, int(round(work_m / m_per_px))) if m_per_px < work_m / 1.5 else 1
    if factor > 1:
        # find passages on a coarser copy (a pixel is free when most of its block is)
        rows, cols = free.shape
        padded = np.pad(free, ((0, (-rows) % factor), (0, (-cols) % factor)))
        blocks = padded.reshape(padded.shape[0] // factor, factor, padded.shape[1] // factor, factor)
        work = blocks.mean(axis=(1, 3), dtype=np.float32) >= 0.5
        m = m_per_px * factor
    else:
        work, m = free, m_per_px
    dist = free_dist if factor == 1 else _edt(work)

    def chords_of(cands, max_m, where=None):
        rr, cc, s, kk = cands
        slide = np.array([0.0, -0.1, 0.1, -0.2, 0.2, -0.3, 0.3]) / m_per_px  # along the passage
        cs, rs = (cc + 0.5) * factor - 0.5, (rr + 0.5) * factor - 0.5
        if where is not None and cs.size:
            inside = where[np.round(rs).astype(np.int64), np.round(cs).astype(np.int64)]
            cs, rs, s, kk = cs[inside], rs[inside], s[inside], kk[inside]
        if cs.size == 0:
            return []
        w_px = (2 * s - 1) * m / m_per_px + 1.0
        # the saddle may sit at one end of a deep doorway: the narrowest chord near it, on
        # points slid along the passage (unit direction of each candidate's ridge)
        d = np.array([_DIRS[k][0] for k in range(4)], np.float64)
        un = np.hypot(d[:, 0], d[:, 1])
        ur, uc = (d[:, 0] / un)[kk], (d[:, 1] / un)[kk]
        ring = np.stack([cs[:, None] + slide[None, :] * uc[:, None],
                         rs[:, None] + slide[None, :] * ur[:, None]], axis=2)  # (n, 7, 2)
        # a run longer than max_m is no doorway: no ray needs to reach further
        reach = max_m / m_per_px + 2.0
        rays = _Rays(free, reach)
        out = []
        first = ring[:, 0]
        fwd, back, ang = rays.runs(first, reach, 24)
        run = fwd + back
        kbest = np.argmin(run, axis=1)
        rbest = run[np.arange(run.shape[0]), kbest]
        # not yet the saddle's width: try the whole ring (its first point included)
        again = ~(np.isfinite(rbest) & (np.maximum(rbest - 1.0, 0.0) <= w_px))
        redo = {}
        idx = np.flatnonzero(again)
        for lo in range(0, idx.size, 64):  # bounded memory: 64 rings of 7 points at a time
            part = idx[lo:lo + 64]
            # the first point's rays are known already
            f2, b2, _ = rays.runs(ring[part, 1:].reshape(-1, 2), reach, 24)
            f2 = np.concatenate([fwd[part][:, None], f2.reshape(part.size, 6, -1)], axis=1)
            b2 = np.concatenate([back[part][:, None], b2.reshape(part.size, 6, -1)], axis=1)
            for j, i in enumerate(part.tolist()):
                redo[i] = _best_chord(ring[i], f2[j], b2[j], ang)
        # the others' chord is the narrowest through their first point, known already
        # (what _best_chord gives for one point, in plain numbers)
        kb, rb = kbest.tolist(), rbest.tolist()
        fl, bl, pl = fwd.tolist(), back.tolist(), first.tolist()
        for i in range(cs.size):
            if i in redo:
                ch = redo[i]
            else:
                k, (cx, cy) = kb[i], pl[i]
                ch = _chord(cx, cy, ang[k], fl[i][k], bl[i][k], rb[i])
            if ch is not None and ch[2] * m_per_px <= max_m + m_per_px:
                out.append(ch)
        return out

    # slits narrower than gap_min_m (holes in scanned walls) are wall, or rooms leak
    # through them: label an opened copy and give the slits to their neighbours after
    rad = max(1, int(round(gap_min_m / (2 * m_per_px))))
    kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * rad + 1, 2 * rad + 1))
    opened = cv2.morphologyEx(free.view(np.uint8), cv2.MORPH_OPEN, kernel)

    def label(chords):
        cut = opened.copy()
        for a, b, _ in chords:
            cv2.line(cut, _ipt(a), _ipt(b), 0, 1, cv2.LINE_8)
        # 4-connectivity: an 8-connected cut line blocks every 4-connected path across it
        _, lab, st, _ = cv2.connectedComponentsWithStats(cut, connectivity=4, ltype=cv2.CV_32S)
        area = st[:, cv2.CC_STAT_AREA].astype(np.int64)
        return _fill_through_holes(lab, free, area), area

    max_m = opening[0] if opening else door_width_m[1]
    cands = _doorway_candidates(work, dist, m, door_width_m, contrast, rise_m, gap_min_m, opening)
    if opening:
        # the doors' rays need not reach as far as the openings'
        wide = (2 * cands[2] - 1) * m > door_width_m[1]
        chords = (chords_of(tuple(c[~wide] for c in cands), door_width_m[1])
                  + chords_of(tuple(c[wide] for c in cands), max_m))
    else:
        chords = chords_of(cands, max_m)
    if opening:
        chords = _clear_openings(chords, free, free_dist, door_width_m[1] / m_per_px,
                                 opening[1], 2.5 / m_per_px)
    n_saddle = len(chords)
    clutter = None
    if wall_lines:
        from perception.wall_lines import clutter_mask, structure

        # wall networks and clutter (what is no structure) from one component analysis
        struct = structure(free, m_per_px)
        clutter = clutter_mask(free, struct)
        # (the widest by two pixels more: a 3 m gap drawn or scanned is 60-62 px at 5 cm)
        chords += _line_chords(free, m_per_px, chords,
                               (door_width_m[1] / 2, max_m + 2 * m_per_px), struct)
    # wall-line chords close a straight wall: no furniture gap, never merged for width
    structural = [False] * n_saddle + [True] * (len(chords) - n_saddle)
    labels, area = label(chords)
    depth = max(3.0, 0.25 / m_per_px)
    min_area = min_space_m2 / m_per_px**2
    if len(seeds) > 1:
        # two seeds in one space: that space also splits at its wider, shallower narrowings
        merged = _merge_small(labels, chords, _sides_of(labels, chords, depth), min_area, seeds,
                              open_frac, area=area, structural=structural)
        at = [int(merged[int(round(r)), int(round(c))]) if 0 <= round(r) < free.shape[0]
              and 0 <= round(c) < free.shape[1] else 0 for c, r in seeds]
        shared = {k for k in at if k and at.count(k) > 1}
        if shared:
            where = np.isin(merged, list(shared))
            wide = (door_width_m[0], 2 * door_width_m[1])
            more = chords_of(_doorway_candidates(work, dist, m, wide, 1.0, 0.0, gap_min_m),
                             wide[1], where)
            chords += more
            structural += [False] * len(more)
            labels, area = label(chords)

    depth = max(3.0, 0.25 / m_per_px)
    sides = _sides_of(labels, chords, depth)
    roots = _merge_small(labels, chords, sides, min_space_m2 / m_per_px**2, seeds, open_frac,
                         apply=False, area=area, structural=structural)
    # renumber the merged spaces 1..n (the caller relabels the image once)
    present = area[:roots.size] > 0
    present[0] = False
    used = np.unique(roots[present])
    final = np.zeros(roots.size, np.int32)
    final[present] = np.searchsorted(used, roots[present]) + 1
    final_area = np.bincount(final[present], weights=area[:roots.size][present],
                             minlength=used.size + 1).astype(np.int64)
    doorways = []
    seen = set()
    for (a, b, wpx), (sa, sb) in zip(chords, sides):
        if wpx * m_per_px < door_width_m[0]:
            continue  # a gap, too narrow for a door: it separates spaces but is no doorway
        la, lb = int(final[sa]), int(final[sb])
        if not la or not lb or la == lb:
            continue
        centre = ((a[0] + b[0]) / 2, (a[1] + b[1]) / 2)
        key = (round(centre[0]), round(centre[1]))
        if key in seen:
            continue
        seen.add(key)
        doorways.append(Doorway(centre, wpx, (a, b), (la, lb)))
    return labels, final, final_area, doorways, clutter


def _clear_openings(chords, free, dist, door_px, contrast, reach_px):
    """Chords wider than a door (``door_px``) kept only where the free space is clearly
    wider on both sides along the passage itself: walking from the chord's middle along
    its normal (up to ``reach_px``, stopping at the first wall), the largest clearance on
    each side must be at least ``contrast`` times the chord's half width. (The saddle test
    looks along one of four grid directions, which on a plan drawn at an angle can look
    through a wall; a corridor of about the chord's width is never clearly wider.)"""
    wide = [i for i, (_, _, w) in enumerate(chords) if w > door_px]
    if not wide:
        return chords
    rows, cols = free.shape
    a = np.array([chords[i][0] for i in wide], np.float64)
    b = np.array([chords[i][1] for i in wide], np.float64)
    w = np.array([chords[i][2] for i in wide], np.float64)
    mid = (a + b) / 2
    v = b - a
    nrm = np.stack([-v[:, 1], v[:, 0]], 1) / np.maximum(np.hypot(v[:, 0], v[:, 1]), 1e-9)[:, None]
    t = np.arange(1.0, reach_px + 1.0)
    ok = np.ones(len(wide), bool)
    for sign in (1.0, -1.0):
        pc = np.rint(mid[:, None, 0] + sign * t[None, :] * nrm[:, None, 0]).astype(np.int64)
        pr = np.rint(mid[:, None, 1] + sign * t[None, :] * nrm[:, None, 1]).astype(np.int64)
        inside = (pc >= 0) & (pc < cols) & (pr >= 0) & (pr < rows)
        pc, pr = np.clip(pc, 0, cols - 1), np.clip(pr, 0, rows - 1)
        open_ = np.cumprod(inside & free[pr, pc], axis=1).astype(bool)  # up to the first wall
        best = np.where(open_, dist[pr, pc], 0.0).max(axis=1)
        ok &= best >= contrast * (w + 1.0) / 2.0
    drop = {i for i, k in zip(wide, ok.tolist()) if not k}
    return [c for i, c in enumerate(chords) if i not in drop]


def _free_run(free, p, u, reach):
    """Free pixels from points ``p`` (n, 2) (col, row) along unit directions ``u`` (n, 2)
    up to the first wall, at most ``reach`` px."""
    rows, cols = free.shape
    t = np.arange(1.0, float(int(reach)) + 1.0)
    pc = np.rint(p[:, None, 0] + t[None, :] * u[:, None, 0]).astype(np.int64)
    pr = np.rint(p[:, None, 1] + t[None, :] * u[:, None, 1]).astype(np.int64)
    inside = (pc >= 0) & (pc < cols) & (pr >= 0) & (pr < rows)
    ok = inside & free[np.clip(pr, 0, rows - 1), np.clip(pc, 0, cols - 1)]
    # the index of the first wall sample (all free: the whole reach)
    first = np.argmin(ok, axis=1)
    return np.where(ok.all(axis=1), float(t.size), first.astype(np.float64))


def _not_capping(lines, free, depth=3.0, narrow=1.3):
    """Wall-line chords that do not cap a corridor: a chord across the end of a passage
    about as wide as the chord itself (the free space behind it runs on for ``depth``
    times the chord's width or more and stays within ``narrow`` times its width at a
    quarter, half and three quarters of that) is where a corridor goes on, not the mouth
    of a room (a corridor that passes between two rooms whose walls line up, a branch at
    a T junction). A room behind its opening is wider than the opening, or shallow."""
    if not lines:
        return lines
    a = np.array([c[0] for c in lines], np.float64)
    b = np.array([c[1] for c in lines], np.float64)
    w = np.array([c[2] for c in lines], np.float64) + 1.0
    mid = (a + b) / 2
    v = (b - a) / np.maximum(np.hypot(*(b - a).T), 1e-9)[:, None]
    nrm = np.stack([-v[:, 1], v[:, 0]], 1)
    caps = np.zeros(len(lines), bool)
    reach = float(depth * w.max()) + 2.0
    for sign in (1.0, -1.0):
        run = _free_run(free, mid, sign * nrm, reach)
        n_narrow = np.zeros(len(lines), np.int64)
        for f in (0.25, 0.5, 0.75):
            q = mid + sign * nrm * (f * np.minimum(run, depth * w))[:, None]
            # (each side need only reach as far as the narrow width itself)
            side_reach = narrow * float(w.max()) + 2.0
            across = _free_run(free, q, v, side_reach) + _free_run(free, q, -v, side_reach) + 1
            n_narrow += across <= narrow * w
        caps |= (run >= depth * w) & (n_narrow >= 2)  # the median width is narrow
    return [c for c, k in zip(lines, caps.tolist()) if not k]


def _line_chords(free, m_per_px, chords, width_m, struct=None):
    """Chords closing gaps ``width_m`` (min, max) wide in straight wall lines
    (:func:`perception.wall_lines.wall_gap_chords`), but none within 0.5 m of a saddle's
    chord (the same opening, found already)."""
    from perception.wall_lines import wall_gap_chords

    lines = _not_capping(wall_gap_chords(free, m_per_px, width_m=width_m, struct=struct), free)
    if not lines or not chords:
        return lines
    have = np.array([((a[0] + b[0]) / 2, (a[1] + b[1]) / 2) for a, b, _ in chords])
    lim = 0.5 / m_per_px
    out = []
    for a, b, w in lines:
        c = np.array([(a[0] + b[0]) / 2, (a[1] + b[1]) / 2])
        if np.min(np.hypot(*(have - c).T)) > lim:
            out.append((a, b, w))
    return out


def _merge_small(labels, chords, sides, min_area_px, seeds, open_frac, apply=True, area=None,
                 structural=None):
    """Merge fragments that are not spaces of their own.

    Two neighbours merge when one is smaller than ``min_area_px`` or when the cuts between
    them are wide for the smaller one (total width >= ``open_frac * sqrt(area)``, e.g. the
    gaps around furniture that together cross a room); the widest connection first.
    Two seeds (pixel (col, row)) never end in one space. ``area``: pixels per label, when
    known.
    """
    if area is None:
        area = np.bincount(labels.ravel())
    n = area.size - 1
    area = area.astype(np.float64)
    parent = np.arange(n + 1)
    seed = np.full(n + 1, -1, np.int64)
    rows, cols = labels.shape
    for i, (c, r) in enumerate(seeds):
        ri, ci = int(round(r)), int(round(c))
        if 0 <= ri < rows and 0 <= ci < cols and labels[ri, ci] > 0 and seed[labels[ri, ci]] < 0:
            seed[labels[ri, ci]] = i

    def find(x):
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    structural = structural or [False] * len(chords)
    edges = [(w, la, lb, st) for (_, _, w), (la, lb), st in zip(chords, sides, structural)
             if la and lb and la != lb]
    changed = True
    while changed:
        changed = False
        shared: dict[tuple[int, int], float] = {}
        walled: set[tuple[int, int]] = set()
        for w, la, lb, st in edges:
            x, y = find(la), find(lb)
            if x != y:
                key = (min(x, y), max(x, y))
                shared[key] = shared.get(key, 0.0) + w
                if st:
                    walled.add(key)
        for (x, y), w in sorted(shared.items(), key=lambda kv: -kv[1]):
            key = (x, y)
            x, y = find(x), find(y)
            if x == y or (seed[x] >= 0 and seed[y] >= 0):
                continue
            small = min(area[x], area[y])
            if small >= min_area_px and (key in walled or w < open_frac * math.sqrt(small)):
                continue
            if area[x] < area[y]:
                x, y = y, x
            parent[y] = x
            area[x] += area[y]
            if seed[x] < 0:
                seed[x] = seed[y]
            changed = True
    roots = np.array([find(k) for k in range(n + 1)], np.int32)
    return roots[labels] if apply else roots


# ---------------------------------------------------------------------------------------
# corridor or room


def _classify(labels, dist, m_per_px, doorways, elongation, area=None):
    lab = labels.ravel()
    if area is None:
        area = np.bincount(lab)
    n = area.size - 1
    if n == 0:
        return {}
    area = area.astype(np.float64)
    # the mean clearance of a space from every other row and column: a quarter of the
    # work, and within a fraction of a pixel for any space with a hundred samples or more;
    # when some space has fewer, every pixel is measured
    sub, sd = labels[::2, ::2], dist[::2, ::2]
    on = sub > 0
    sv = sub[on]
    n_sub = np.bincount(sv, minlength=n + 1)
    if n_sub[1:][area[1:] > 0].min(initial=1 << 30) >= 100:
        # float64 weights given: bincount's own conversion of float32 is twice as slow
        sum_d = np.bincount(sv, weights=sd[on].astype(np.float64), minlength=n + 1)
        mean_d = sum_d / np.maximum(n_sub, 1)
    else:
        on = lab > 0
        sum_d = np.bincount(lab[on], weights=dist.ravel()[on].astype(np.float64), minlength=n + 1)
        mean_d = sum_d / np.maximum(area, 1.0)
    n_doors = np.zeros(n + 1, np.int64)
    for d in doorways:
        for s_ in set(d.spaces):
            if 0 < s_ <= n:
                n_doors[s_] += 1
    kinds = {}
    for k in range(1, n + 1):
        if area[k] == 0:
            continue
        width = 4.0 * mean_d[k]  # exact for a strip: mean clearance = width / 4
        el = area[k] / max(width * width, 1.0)
        corridor = el >= elongation or (el >= 0.6 * elongation and n_doors[k] >= 3)
        kinds[k] = "corridor" if corridor else "room"
    return kinds
