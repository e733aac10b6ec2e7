"""Doors given (annotations): each cut across its narrowest chord through its centre, or
through a point within 0.3 m when that chord is not about the door's width.
docs/rooms.md, "Doors given"."""

from __future__ import annotations

from typing import Sequence

import cv2
import numpy as np

from perception.rooms.chords import _Rays, _best_chord, _ipt, _sides_of
from perception.rooms.fill import _fill_from_neighbours
from perception.rooms.spaces import Doorway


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
