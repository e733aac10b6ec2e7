"""Stage 2: the walkable main region, with the robot's radius taken off the free space.

``clearance_px`` is the Euclidean distance (pixels; 5x5 chamfer, within 2 %) from each free
pixel's centre to the nearest non-free pixel's centre; the wall boundary lies half a pixel closer, so a pixel's
clearance in metres is ``(clearance_px - 0.5) * m_per_px``. The robot's centre may stand
where that clearance exceeds its radius (``walkable``). The main region is the walkable
component containing the entrance (the first entrance on walkable space), else the largest.
``free_main`` is the free space connected to it (the rooms and doorways a person could
reach, used for segmentation and the labels image).

Arrays are (rows, cols), points ``(col, row)``.
"""

from __future__ import annotations

from typing import Sequence

import cv2
import numpy as np

__all__ = ["Region", "clearance", "walkable_region"]


class Region:
    """``clearance_px`` float32 distance transform of the free space; ``walkable`` bool, the
    main walkable component; ``free_main`` bool, the free pixels of the free components that
    hold it (computed on first use); ``r_px`` the robot radius in pixels."""

    def __init__(self, clearance_px: np.ndarray, walkable: np.ndarray, free: np.ndarray, r_px: float):
        self.clearance_px = clearance_px
        self.walkable = walkable
        self.r_px = r_px
        self._free = free
        self._free_main: np.ndarray | None = None

    @property
    def free_main(self) -> np.ndarray:
        if self._free_main is None:
            nf, flab = cv2.connectedComponents(self._free.astype(np.uint8), connectivity=8)
            keep = np.zeros(nf, bool)
            keep[flab[self.walkable]] = True
            keep[0] = False
            self._free_main = keep[flab]
        return self._free_main


def clearance(free: np.ndarray) -> np.ndarray:
    """Euclidean distance transform (float32 pixels) of a bool free mask: OpenCV's 5x5
    chamfer approximation (within 2 % of the exact distance, a fifth of its cost)."""
    return cv2.distanceTransform(free.view(np.uint8) if free.dtype == bool else free.astype(np.uint8),
                                 cv2.DIST_L2, cv2.DIST_MASK_5)


def walkable_region(free: np.ndarray, m_per_px: float, robot_radius_m: float, *,
                    entrances_px: Sequence[tuple[float, float]] = (),
                    clearance_px: np.ndarray | None = None) -> Region:
    """The robot-centre region of the main component (see module doc). ``robot_radius_m``
    in metres; ``entrances_px`` pixel points ``(col, row)``, the first on (or within one
    robot radius plus a metre of) walkable space picks the component."""
    dist = clearance(free) if clearance_px is None else clearance_px
    r_px = robot_radius_m / m_per_px
    ok = ((dist > r_px + 0.5) & free).astype(np.uint8)
    n, lab, stats, _ = cv2.connectedComponentsWithStats(ok, connectivity=8)
    h, w = free.shape
    if n <= 1:
        empty = np.zeros(free.shape, bool)
        return Region(dist, empty, empty, r_px)
    pick = 0
    reach = int(round(r_px + 1.0 / m_per_px)) + 1
    for c, r in entrances_px:
        ci, ri = int(round(c)), int(round(r))
        r0, r1 = max(0, ri - reach), min(h, ri + reach + 1)
        c0, c1 = max(0, ci - reach), min(w, ci + reach + 1)
        if r0 >= r1 or c0 >= c1:
            continue
        win = lab[r0:r1, c0:c1]
        if not win.any():
            continue
        rr, cc = np.nonzero(win)
        k = np.argmin((rr + r0 - r) ** 2 + (cc + c0 - c) ** 2)
        pick = int(win[rr[k], cc[k]])
        break
    if pick == 0:
        pick = 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))
    walkable = lab == pick
    return Region(dist, walkable, free, r_px)
