"""Stage 1: free space. Which pixels of a plan a person or robot could stand on.

* **Occupancy maps** (ROS map_server semantics, :mod:`perception.loading`): free is exactly
  the cells Nav2 calls free (0); occupied and unknown are not free.
* **Blueprints**: ink is what is darker than Otsu's threshold of the grey image. Walls are
  told from thin strokes (door-swing arcs, text, dimension and furniture lines) by stroke
  width: an opening of the ink with a disc of radius ``wall_min_m / 2`` keeps only strokes
  at least ``wall_min_m`` thick; wall blobs smaller than ``blob_min_m`` across (bold
  letters, dots) are dropped. So door openings stay free and printed labels never block a
  corridor. Everything outside the building envelope (paper around the plan, reached
  through openings narrower than ``envelope_gap_m``) is not free.

All masks are ``bool`` (rows, cols), indexed ``[row, col]``; lengths are metres and
converted with ``m_per_px``.
"""

from __future__ import annotations

import math

import cv2
import numpy as np

from perception.loading import FREE

__all__ = ["detect_style", "occupancy_free", "blueprint_walls", "blueprint_free", "outside_mask"]


def detect_style(gray: np.ndarray) -> str:
    """``"blueprint"`` when the image frame is mostly white paper, else ``"occupancy"``
    (a SLAM/occupancy map has unknown grey or black around the mapped area)."""
    h, w = gray.shape
    k = max(1, min(h, w) // 50)
    frame = np.concatenate([gray[:k].ravel(), gray[-k:].ravel(), gray[:, :k].ravel(), gray[:, -k:].ravel()])
    return "blueprint" if np.mean(frame >= 235) > 0.5 else "occupancy"


def occupancy_free(cells: np.ndarray) -> np.ndarray:
    """Free cells of a Nav2 occupancy grid (int8, 0 free, 100 occupied, -1 unknown):
    exactly the value 0. Unknown is not free."""
    return cells == FREE


def blueprint_walls(gray: np.ndarray, m_per_px: float, *, wall_min_m: float = 0.1,
                    blob_min_m: float = 0.25, text_max_m: float = 0.6, bridge_m: float = 0.15,
                    ink_threshold: int | None = None) -> np.ndarray:
    """Wall pixels of a drawing (``uint8`` grey, dark ink on light paper).

    ``wall_min_m``: thinnest stroke that counts as a wall (at least 2 px whatever the scale,
    so 1-px hairlines are never walls). ``blob_min_m``: isolated thick blobs whose bounding
    box is smaller than this on both sides are dropped (dots); blobs under ``text_max_m``
    are kept only when at least 0.2 m thick (pillars, not letters).
    ``bridge_m``: kept walls grow back this far into the ink (closing thin spots).
    ``ink_threshold``: grey level below which a pixel is ink (default Otsu).
    """
    if ink_threshold is None:
        t, _ = cv2.threshold(gray, 0, 255, cv2.THRESH_BINARY + cv2.THRESH_OTSU)
        ink_threshold = int(t)
    ink = (gray <= ink_threshold).astype(np.uint8)
    # stroke half-thickness test: the opening of the ink by a disc of radius r, done with
    # two distance transforms (exact Euclidean disc, any radius, no per-pixel loop)
    r = max(1.0, 0.5 * wall_min_m / m_per_px)
    # exact distances are not needed for a thickness threshold; a big plan takes the
    # cheaper 3x3 chamfer approximation
    mask = cv2.DIST_MASK_5 if ink.size <= 16_000_000 else cv2.DIST_MASK_3
    dt_ink = cv2.distanceTransform(ink, cv2.DIST_L2, mask)
    core = (dt_ink > r).astype(np.uint8)          # centres of discs that fit in the stroke
    if not core.any():
        return np.zeros(gray.shape, bool)
    dt_core = cv2.distanceTransform(1 - core, cv2.DIST_L2, mask)
    walls = ((dt_core <= r + 0.5) & (ink > 0)).astype(np.uint8)
    del dt_core
    # a wall drawn just at the limit is thinner than the test in places (a rotated,
    # blurred 3-px line): grow the kept walls back into the ink for ``bridge_m``, so such
    # gaps close; a door arc or text touching a wall only gains a stub that short
    k = int(math.ceil(bridge_m / m_per_px))
    if k > 0:
        walls = cv2.dilate(walls, np.ones((2 * k + 1, 2 * k + 1), np.uint8)) & ink
    walls = walls.astype(bool)
    # isolated blobs: smaller than blob_min_m -> dots, dropped; smaller than text_max_m ->
    # kept only when solid (a pillar, at least 0.2 m and 4 px thick), not a printed glyph
    # whose blurred strokes passed the thickness test here and there
    blob_px, text_px = blob_min_m / m_per_px, text_max_m / m_per_px
    if text_px > 2:
        n, lab, stats, _ = cv2.connectedComponentsWithStats(walls.astype(np.uint8), connectivity=8)
        w_, h_ = stats[:, cv2.CC_STAT_WIDTH], stats[:, cv2.CC_STAT_HEIGHT]
        small = (w_ < text_px) & (h_ < text_px)
        small[0] = False
        if small.any():
            thick = np.zeros(n, np.float32)
            np.maximum.at(thick, lab[walls], dt_ink[walls])
            drop = small & ((np.maximum(w_, h_) < blob_px) | (thick < max(2.0, 0.1 / m_per_px)))
            if drop.any():
                walls &= ~drop[lab]
    return walls


def outside_mask(free: np.ndarray, m_per_px: float, *, envelope_gap_m: float = 2.5) -> np.ndarray:
    """Free pixels outside the building envelope: reachable from beyond the image border by
    a disc of diameter ``envelope_gap_m`` (so it cannot enter through doors and entrances
    narrower than that), grown back by the disc radius. The image is padded with free
    paper first, so a narrow margin between the building and the image edge still counts
    as outside."""
    g = 0.5 * envelope_gap_m / m_per_px
    pad = int(math.ceil(g)) + 2
    big = cv2.copyMakeBorder(free.astype(np.uint8), pad, pad, pad, pad, cv2.BORDER_CONSTANT, value=1)
    dist = cv2.distanceTransform(big, cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
    core = (dist > g).astype(np.uint8)
    del dist
    # the core component holding the padding is the outside
    n, lab = cv2.connectedComponents(core, connectivity=8)
    out_lab = lab[0, 0]
    if out_lab == 0:
        return np.zeros(free.shape, bool)
    outer = (lab == out_lab).astype(np.uint8)
    del lab, core
    d = cv2.distanceTransform(1 - outer, cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
    return (d[pad:-pad, pad:-pad] <= g + 1.0) & free


def blueprint_free(gray: np.ndarray, m_per_px: float, *, wall_min_m: float = 0.1,
                   blob_min_m: float = 0.25, envelope_gap_m: float = 2.5,
                   ink_threshold: int | None = None) -> np.ndarray:
    """Free space of a drawing: not a wall and inside the building envelope (see
    :func:`blueprint_walls`, :func:`outside_mask`). The image's outermost pixel ring is
    never free."""
    free = ~blueprint_walls(gray, m_per_px, wall_min_m=wall_min_m, blob_min_m=blob_min_m,
                            ink_threshold=ink_threshold)
    free &= ~outside_mask(free, m_per_px, envelope_gap_m=envelope_gap_m)
    free[0, :] = free[-1, :] = False
    free[:, 0] = free[:, -1] = False
    return free
