"""Stage 2: the walkable main region, with the robot's radius taken off the free space.

``clearance_px`` is the exact Euclidean distance (pixels) from each free pixel's centre to
the nearest non-free pixel's centre; the wall boundary lies half a pixel closer, so a pixel's
clearance in metres is ``(clearance_px - 0.5) * m_per_px``. The robot's centre may stand
where that clearance exceeds its radius (``walkable``). The main region is the walkable
component containing the entrance (the first entrance on walkable space), else the largest.
``free_main`` is the free space connected to it (the rooms and doorways a person could
reach, used for segmentation and the labels image).

Arrays are (rows, cols), points ``(col, row)``. Every step works on the bounding box of the
free space (plus a ring of wall pixels) and pastes the result into full-size arrays: a map is
often mostly unknown margin, and the results are the same as on the whole image.
"""

from __future__ import annotations

from typing import Sequence

import cv2
import numpy as np

__all__ = ["Region", "clearance", "walkable_region"]


class Region:
    """``clearance_px`` float32 distance transform of the free space; ``walkable`` bool, the
    main walkable component; ``free_main`` bool, the free pixels of the free component that
    holds it (computed on first use); ``r_px`` the robot radius in pixels."""

    def __init__(self, clearance_px: np.ndarray, walkable: np.ndarray, free: np.ndarray, r_px: float,
                 box: tuple[int, int, int, int] | None = None, several: bool = False):
        self.clearance_px = clearance_px
        self.walkable = walkable
        self.r_px = r_px
        self._free = free
        self._box = box  # (r0, r1, c0, c1) holding every free pixel, or None: everywhere
        self._free_main: np.ndarray | None = None
        self.several = several  # the walkable region is one component per building

    @property
    def free_main(self) -> np.ndarray:
        if self._free_main is None:
            r0, r1, c0, c1 = self._box or (0, self._free.shape[0], 0, self._free.shape[1])
            free = self._free[r0:r1, c0:c1]
            out = np.zeros(self._free.shape, bool)
            # the walkable region is one 8-connected component inside the free space, so
            # one free component holds all of it: the one under any of its pixels
            wb = np.ascontiguousarray(self.walkable[r0:r1, c0:c1]).ravel()
            at = int(np.argmax(wb))  # the first walkable pixel (argmax stops at it)
            if wb.size and wb[at]:
                _, flab = cv2.connectedComponents(free.view(np.uint8) if free.dtype == bool
                                                  else free.astype(np.uint8), connectivity=8)
                if self.several:
                    # one free component per building kept: all those under the walkable
                    keep = np.zeros(int(flab.max()) + 1, bool)
                    keep[np.unique(flab.ravel()[wb])] = True
                    keep[0] = False
                    out[r0:r1, c0:c1] = keep[flab]
                else:
                    out[r0:r1, c0:c1] = flab == flab.ravel()[at]
            self._free_main = out
        return self._free_main


def _box(mask: np.ndarray, ring: int) -> tuple[int, int, int, int] | None:
    """``(r0, r1, c0, c1)``: the bounding box of ``mask``'s True pixels widened by ``ring``
    (clipped to the image), None when the mask is empty."""
    u8 = mask.view(np.uint8) if mask.dtype in (bool, np.uint8) else (mask != 0).view(np.uint8)
    c0, r0, bw, bh = cv2.boundingRect(np.ascontiguousarray(u8))
    if bw == 0 or bh == 0:
        return None
    r1, c1 = r0 + bh, c0 + bw
    h, w = mask.shape
    return max(0, r0 - ring), min(h, r1 + ring), max(0, c0 - ring), min(w, c1 + ring)


def clearance(free: np.ndarray) -> np.ndarray:
    """Exact Euclidean distance transform (float32 pixels) of a bool free mask (OpenCV's
    ``DIST_MASK_PRECISE``, which runs on every core; the 5x5 chamfer is no cheaper there).

    Computed on the free pixels' bounding box with a ring of two non-free pixels: for a
    non-free pixel outside the box, the ring pixel nearest to it is no farther from any pixel
    inside, so the distances are those of the whole image."""
    u8 = free.view(np.uint8) if free.dtype == bool else free.astype(np.uint8)
    box = _box(u8, 2) if u8.size > 4096 else None
    # the copy in and out costs more than it saves unless the box is much smaller
    if box is None or (box[1] - box[0]) * (box[3] - box[2]) > 0.6 * u8.size:
        return cv2.distanceTransform(u8, cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
    r0, r1, c0, c1 = box
    out = np.zeros(u8.shape, np.float32)
    out[r0:r1, c0:c1] = cv2.distanceTransform(np.ascontiguousarray(u8[r0:r1, c0:c1]), cv2.DIST_L2,
                                              cv2.DIST_MASK_PRECISE)
    return out


def walkable_region(free: np.ndarray, m_per_px: float, robot_radius_m: float, *,
                    entrances_px: Sequence[tuple[float, float]] = (),
                    clearance_px: np.ndarray | None = None, several: bool = False) -> Region:
    """The robot-centre region of the main component (see module doc). ``robot_radius_m``
    in metres; ``entrances_px`` pixel points ``(col, row)``, the first on (or within one
    robot radius plus a metre of) walkable space picks the component. ``several``: every
    free component is a building of its own (a sheet of several): the region is the main
    component of each (the picked one in its building, the largest in the others)."""
    dist = clearance(free) if clearance_px is None else clearance_px
    r_px = robot_radius_m / m_per_px
    box = _box(free, 1)
    if box is None:
        empty = np.zeros(free.shape, bool)
        return Region(dist, empty, empty, r_px)
    # the walkable region lies inside the free space's box: label that window only
    r0, r1, c0, c1 = box
    ok = ((dist[r0:r1, c0:c1] > r_px + 0.5) & free[r0:r1, c0:c1]).view(np.uint8)
    n, lab, stats, _ = cv2.connectedComponentsWithStats(ok, connectivity=8)
    if n <= 1:
        empty = np.zeros(free.shape, bool)
        return Region(dist, empty, empty, r_px)
    pick = 0
    reach = int(round(r_px + 1.0 / m_per_px)) + 1
    for c, r in entrances_px:
        ci, ri = int(round(c)), int(round(r))
        # the search window in image pixels, then in the labelled box's
        y0, y1 = max(r0, ri - reach), min(r1, ri + reach + 1)
        x0, x1 = max(c0, ci - reach), min(c1, ci + reach + 1)
        if y0 >= y1 or x0 >= x1:
            continue
        win = lab[y0 - r0:y1 - r0, x0 - c0:x1 - c0]
        if not win.any():
            continue
        rr, cc = np.nonzero(win)
        k = np.argmin((rr + y0 - r) ** 2 + (cc + x0 - c) ** 2)
        pick = int(win[rr[k], cc[k]])
        break
    if pick == 0:
        pick = 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))
    walkable = np.zeros(free.shape, bool)
    if several:
        # the largest walkable component of every free component (building), the picked
        # one in its own
        _, flab = cv2.connectedComponents(np.ascontiguousarray(free[r0:r1, c0:c1]).view(np.uint8),
                                          connectivity=8)
        fg = np.flatnonzero(lab.ravel())
        owner = np.zeros(n, np.int64)
        owner[lab.ravel()[fg]] = flab.ravel()[fg]
        area = stats[:, cv2.CC_STAT_AREA].astype(np.int64)
        keep = np.zeros(n, bool)
        taken = {int(owner[pick])}
        keep[pick] = True
        for k in np.argsort(-area):
            if k > 0 and int(owner[k]) not in taken:
                taken.add(int(owner[k]))
                keep[k] = True
        walkable[r0:r1, c0:c1] = keep[lab]
    else:
        walkable[r0:r1, c0:c1] = lab == pick
    return Region(dist, walkable, free, r_px, box, several)
