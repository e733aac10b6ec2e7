"""Labels for the pixels no component holds: cut lines, slits closed for the labelling,
holes; by contact (in rounds, 4-neighbours first) or the nearest labelled pixel, in
windows around them where that is exact."""

from __future__ import annotations

import math

import cv2
import numpy as np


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
