"""Merging the fragments across cuts: small ones, and those the cuts between them leave
wide open (furniture gaps), widest connection first; seeds kept apart (step 6)."""

from __future__ import annotations

import math

import numpy as np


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
