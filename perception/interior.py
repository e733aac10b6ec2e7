"""The building's interior on a drawing: the free pixels enclosed by its outer walls.

The paper around a building is reached from beyond the image border by a disc as wide as
the widest door (``widest_door_m``, a rule parameter, default 2.0 m: ``rules/doors.toml``):
the disc cannot pass an opening of the outer wall up to that wide, so entrances are closed
for this purpose, and what the disc reaches (grown back by its radius) is the outside.
Where the interior touches the outside is an opening of the outer wall: an **entrance**.
Enclosed paper that is not a building -- the inside of a scale bar, a title block, a
legend, a text box, a north arrow -- is much smaller than the building: every interior
component smaller than ``min_share`` of the largest (or than ``min_area_m2``) is dropped;
the others are the buildings (or wings) of the sheet, largest first (a smaller component
within the largest one's convex hull is a room closed on every side, kept as a space of its
own, not a building) -- except those open to
the outside along more than ``open_edge`` of their edge (the paper between a building and a
dimension line or title block close to it: a building meets the outside at its entrances
only), and those whose edge runs along the largest building, within ``along_m`` (a wall's
width) of its free space for more than ``along_share`` of the edge and long for its width
(area / width² over ``strip_elongation``, as a corridor in ``docs/rooms.md``): the paper
between the outer wall and a dimension line drawn along it. A room closed on every side
beside the building is compact and stays.

A building cut by the image edge (a section of a floor) has no outside: the disc floods
it. When the enclosed interior is under ``open_share`` of the sheet's non-outside part,
the drawing is read as a section: everything that is no wall is free (``open=True``).

Masks bool (rows, cols); points ``(col, row)``; lengths in metres.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import cv2
import numpy as np

__all__ = ["Interior", "building_interior"]


@dataclass
class Interior:
    """``free``: the buildings' free pixels; ``entrances_px``/``entrance_widths_m``: the
    openings of the outer wall, widest first; ``buildings_m2``: the area of each building's
    free space, largest first; ``footprint_m2``: the largest building's area within its
    outer walls (walls included); ``open``: read as a section (no outside found);
    ``enclosed``: how many rooms closed on every side inside it were kept besides."""

    free: np.ndarray
    entrances_px: list = field(default_factory=list)
    entrance_widths_m: list = field(default_factory=list)
    buildings_m2: list = field(default_factory=list)
    footprint_m2: float = 0.0
    open: bool = False
    dropped: int = 0
    #: rooms closed on every side within the largest building (kept, not buildings)
    enclosed: int = 0
    #: spaces of the building cut by the image edge, kept (a sheet cropping the building)
    cut: int = 0
    #: doors marked by their swing arcs (:class:`perception.door_arcs.Swing`, this grid)
    swings: list = field(default_factory=list)


def _outside(passable: np.ndarray, m_per_px: float, gap_m: float) -> np.ndarray:
    from perception.freespace import outside_mask

    return outside_mask(passable, m_per_px, envelope_gap_m=gap_m)


def building_interior(passable: np.ndarray, m_per_px: float, *, widest_door_m: float = 2.0,
                      min_share: float = 0.10, min_area_m2: float = 4.0,
                      open_share: float = 0.05, min_entrance_m: float = 0.7,
                      open_edge: float = 0.05, along_m: float = 0.7,
                      along_share: float = 0.3, strip_elongation: float = 5.0,
                      edge_share: float = 0.5, hull_share: float = 0.9) -> Interior:
    """The interior of the drawing whose not-wall pixels are ``passable`` (see module)."""
    m2 = m_per_px * m_per_px
    # a disc one pixel wider than the widest door: an opening that wide is still closed
    outside = _outside(passable, m_per_px, widest_door_m + 2 * m_per_px)
    inner = passable & ~outside
    # the disc grown back bulges into an entrance past the wall's outer face (0.4 m for a
    # 1.6 m entrance); a disc four times as wide barely does: what only the small one
    # reaches and touches the interior is the inside of an entrance, given back
    lens = outside & ~_outside(passable, m_per_px, 4 * widest_door_m)
    if lens.any():
        nl, llab = cv2.connectedComponents(lens.view(np.uint8), connectivity=8)
        contact = inner & (cv2.dilate(lens.view(np.uint8), np.ones((3, 3), np.uint8)) > 0)
        if contact.any():
            touch = np.unique(llab[lens & (cv2.dilate(contact.view(np.uint8), np.ones((3, 3), np.uint8)) > 0)])
            back = np.zeros(nl, bool)
            back[touch[touch > 0]] = True
            back = back.view(np.uint8).take(llab).view(bool)
            # never more than the lens itself: within the disc's radius of where it meets the
            # interior (a strip of paper along the outer wall stays outside)
            near = cv2.distanceTransform((~contact).view(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_3)
            back &= near <= 0.5 * widest_door_m / m_per_px + 1
            del near
            outside = outside & ~back
            inner = passable & ~outside
        del llab
    n, lab, st, _ = cv2.connectedComponentsWithStats(inner.view(np.uint8), connectivity=8)
    area = st[:, cv2.CC_STAT_AREA].astype(np.int64)
    area[0] = 0
    solid_px = int(passable.size - np.count_nonzero(outside))
    biggest = int(area.max()) if n > 1 else 0
    if biggest * m2 < min_area_m2 or biggest < open_share * solid_px:
        free = passable.copy()
        free[0, :] = free[-1, :] = False
        free[:, 0] = free[:, -1] = False
        return Interior(free, open=True, buildings_m2=[float(np.count_nonzero(free)) * m2],
                        footprint_m2=float(free.size) * m2)
    order = np.argsort(-area)
    # a room closed on every side (its door drawn shut, a shaft) lies within the largest
    # building's convex hull: kept whatever its size (over min_area_m2), a space of its own
    mask0 = (lab == int(order[0])).view(np.uint8)
    cs, _ = cv2.findContours(mask0, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
    hull = np.zeros(lab.shape, np.uint8)
    cv2.fillPoly(hull, [cv2.convexHull(np.vstack(cs))], 1)
    within = np.bincount(lab[hull > 0], minlength=n)
    del hull, mask0
    enclosed = (area >= min_area_m2 / m2) & (within >= 0.9 * area) & (area < min_share * biggest)
    keep = (area >= max(min_share * biggest, min_area_m2 / m2)) | enclosed
    keep[0] = False
    ids = [int(k) for k in order if keep[k]]
    # paper between the building and a dimension line, scale bar or title block is
    # enclosed too, but open to the outside along much of its edge: a building (other than
    # the largest) meets the outside only at its entrances
    if len(ids) > 1:
        ring = cv2.dilate(outside.view(np.uint8), np.ones((3, 3), np.uint8)) > 0
        edge = inner & (cv2.erode(inner.view(np.uint8), np.ones((3, 3), np.uint8)) == 0)
        opened = np.bincount(lab[edge & ring], minlength=n)
        rim = np.bincount(lab[edge], minlength=n)
        # paper enclosed between the building's outer wall and a dimension line drawn along
        # it lies along the building: most of its edge is a wall's width from the building
        # (a separate building stands apart, beyond the outside paper)
        near = cv2.distanceTransform((lab != ids[0]).view(np.uint8), cv2.DIST_L2,
                                     cv2.DIST_MASK_3) <= along_m / m_per_px
        beside = np.bincount(lab[edge & near], minlength=n)
        del near
        # ... and long and thin like it: a room closed on every side (its door drawn shut)
        # beside the building is compact and stays, a space of its own
        for k in ids[1:]:
            if opened[k] > open_edge * rim[k]:
                keep[k] = False
            elif beside[k] > along_share * rim[k] and not enclosed[k]:
                x0, y0, ww, hh = (int(v) for v in st[k, :4])
                sub = np.pad((lab[y0:y0 + hh, x0:x0 + ww] == k).view(np.uint8), 1)
                r = float(cv2.distanceTransform(sub, cv2.DIST_L2, cv2.DIST_MASK_3).max())
                if area[k] / max(2 * r, 1.0) ** 2 > strip_elongation:
                    keep[k] = False
        ids = [k for k in ids if keep[k]]
    free = keep.view(np.uint8).take(lab).view(bool)
    cut = _cut_by_edge(passable, outside, lab == ids[0], m_per_px, min_area_m2, edge_share,
                       hull_share)
    n_cut = 0
    if cut is not None:
        n_cut, cut = cut
        free |= cut
        outside = outside & ~cut
        inner = inner | cut
    big = ids[0]
    # footprint: what is not outside around the largest building (its walls included)
    solid = (~outside).view(np.uint8)
    _, slab = cv2.connectedComponents(solid, connectivity=8)
    r, c = np.unravel_index(int(np.argmax(lab == big)), lab.shape)
    footprint = float(np.count_nonzero(slab == slab[r, c])) * m2
    del slab
    ents, widths = _entrances(free, outside, lab, ids, m_per_px, min_entrance_m)
    return Interior(free, ents, widths, [float(area[k]) * m2 for k in ids if not enclosed[k]],
                    footprint, dropped=int(np.count_nonzero(area[1:] > 0)) - len(ids),
                    enclosed=sum(1 for k in ids if enclosed[k]), cut=n_cut)


def _cut_by_edge(passable: np.ndarray, outside: np.ndarray, main: np.ndarray, m_per_px: float,
                 min_area_m2: float, edge_share: float, hull_share: float):
    """``(count, mask)`` of the spaces of a building cut by the image edge, or None.

    A sheet that crops the building leaves the rooms it cuts open to the edge, and the
    disc from beyond the border floods them. Walls running to the image edge say the
    building is cut there; the paper reached from the edge that lies within the convex
    hull of the largest building and those walls (``hull_share`` of it: the building's
    own extent, never the margin around its uncut sides), is bounded by walls along most
    of its rim (the edge at most ``edge_share`` of it: a room has walls on its other
    sides, the margin runs along the edge) and is over ``min_area_m2`` is the building's."""
    h, w = passable.shape
    border = np.zeros((h, w), bool)
    border[0, :] = border[-1, :] = True
    border[:, 0] = border[:, -1] = True
    wall_edge = border & ~passable
    if not wall_edge.any():
        return None
    cand = outside & passable
    n, lab, st, _ = cv2.connectedComponentsWithStats(cand.view(np.uint8), connectivity=4)
    if n <= 1:
        return None
    cs, _ = cv2.findContours(main.view(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
    pts = np.vstack([c.reshape(-1, 2) for c in cs] + [np.argwhere(wall_edge)[:, ::-1]])
    hull = np.zeros((h, w), np.uint8)
    cv2.fillPoly(hull, [cv2.convexHull(pts.astype(np.int32))], 1)
    within = np.bincount(lab[hull > 0], minlength=n)
    del hull
    rim = cand & (cv2.erode(cand.view(np.uint8), np.ones((3, 3), np.uint8),
                            borderType=cv2.BORDER_CONSTANT, borderValue=0) == 0)
    on_edge = np.bincount(lab[rim & border], minlength=n)
    rim_n = np.bincount(lab[rim], minlength=n)
    area = st[:, cv2.CC_STAT_AREA]
    ok = (area * m_per_px ** 2 >= min_area_m2) & (within >= hull_share * area) & \
        (on_edge <= edge_share * rim_n)
    ok[0] = False
    if not ok.any():
        return None
    return int(ok.sum()), ok.view(np.uint8).take(lab).view(bool)


def _entrances(free: np.ndarray, outside: np.ndarray, lab: np.ndarray, ids: list,
               m_per_px: float, min_m: float) -> tuple[list, list]:
    """Openings of the outer wall: the buildings' free pixels next to the outside, grouped
    within half a metre; each at the free pixel nearest the group's centroid, widest
    first (then largest building first)."""
    touch = free & (cv2.dilate(outside.view(np.uint8), np.ones((3, 3), np.uint8)) > 0)
    if not touch.any():
        return [], []
    k = max(3, int(math.ceil(0.5 / m_per_px)) | 1)
    grp = cv2.dilate(touch.view(np.uint8), np.ones((k, k), np.uint8))
    n, glab = cv2.connectedComponents(grp, connectivity=8)
    rr, cc = np.nonzero(touch)
    g = glab[rr, cc]
    rank = {b: i for i, b in enumerate(ids)}
    out = []
    for j in range(1, n):
        sel = g == j
        if not sel.any():
            continue
        r, c = rr[sel], cc[sel]
        width = max(int(np.ptp(r)), int(np.ptp(c))) + 1
        if width * m_per_px < min_m:
            continue
        mr, mc = float(r.mean()), float(c.mean())
        i = int(np.argmin((r - mr) ** 2 + (c - mc) ** 2))
        out.append((rank.get(int(lab[r[i], c[i]]), len(ids)), -width, (float(c[i]), float(r[i]))))
    out.sort()
    return [p for _, _, p in out], [-w * m_per_px for _, w, _ in out]
