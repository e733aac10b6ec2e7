"""Walls perceived on the MLSTRUCT drawings against their walls in metres (issue 9).

``python -m bench.wall_score [floor848 floor302]``: for each ``../shared/data/mlstruct/NAME``
(PNG + JSON: wall rectangles in metres and the scale in px/m), the drawing's walls as
perception reads them (kind detected, :func:`perception.freespace.drawing_free`, on the
0.05 m work grid) are compared with the JSON's rectangles rasterised on the same grid:

* recall: share of the true wall pixels with a perceived wall within ``tol_m`` (0.10 m);
* precision: share of the perceived wall pixels inside the building's slab (grown by
  ``tol_m``) with a true wall within ``tol_m`` (furniture, text, hatching drawn as walls
  lower it; what is outside the slab -- title, dimension lines -- is not counted).

The JSON's metres map to pixels by the scale and an offset: the offset aligns the
rectangles' bounding box with the ink's, then phase correlation refines it.
"""

from __future__ import annotations

import json
import math
import sys
import time
from pathlib import Path

import cv2
import numpy as np

DATA = Path(__file__).resolve().parents[2] / "shared" / "data" / "mlstruct"


def _poly_mask(shape, polys, s: float, off: tuple[float, float]) -> np.ndarray:
    m = np.zeros(shape, np.uint8)
    for xs, ys in polys:
        pts = np.array([[(x * s + off[0]), (-y * s + off[1])] for x, y in zip(xs, ys)]) * 16
        cv2.fillPoly(m, [np.rint(pts).astype(np.int32)], 1, cv2.LINE_8, 4)
    return m.astype(bool)


def score(name: str, tol_m: float = 0.10) -> dict:
    from perception.drawing import detect_kind
    from perception.freespace import drawing_free
    from perception.loading import read_image

    doc = json.loads((DATA / f"{name}.json").read_text())
    px_per_m = float(next(iter(doc["floor"].values()))["scale"])
    m_per_px = 1.0 / px_per_m
    img = read_image(DATA / f"{name}.png")
    t0 = time.perf_counter()
    f = max(1, int(math.floor(0.05 / m_per_px + 1e-6)))
    kind = detect_kind(img, m_per_px)
    _, passable, kind, _ = drawing_free(img, m_per_px, kind, factor=f)
    secs = time.perf_counter() - t0
    walls = ~passable
    walls[0, :] = walls[-1, :] = walls[:, 0] = walls[:, -1] = False
    mw = m_per_px * f
    s = 1.0 / mw
    rects = [(r["x"], r["y"]) for r in doc["rect"].values()]
    slabs = [(v["x"], v["y"]) for v in doc.get("slab", {}).values()]
    xs = [x for r in rects for x in r[0]]
    ys = [y for r in rects for y in r[1]]
    # provisional offset: the rectangles' box on the ink's box (work grid)
    from perception.drawing import drawing_gray

    ink = drawing_gray(img) < 128
    r_, c_ = np.nonzero(ink[::f, ::f])
    off = (c_.min() - min(xs) * s, r_.min() + max(ys) * s)
    truth = _poly_mask(walls.shape, rects, s, off)
    # refine by phase correlation on the masks
    (dx, dy), _ = cv2.phaseCorrelate(truth.astype(np.float32), walls.astype(np.float32))
    if math.hypot(dx, dy) < 2.0 / mw:  # at most 2 m off
        off = (off[0] + dx, off[1] + dy)
        truth = _poly_mask(walls.shape, rects, s, off)
    slab = _poly_mask(walls.shape, slabs, s, off) if slabs else np.ones(walls.shape, bool)
    k = 2 * int(math.ceil(tol_m / mw)) + 1
    ker = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (k, k))
    near_w = cv2.dilate(walls.view(np.uint8), ker) > 0
    near_t = cv2.dilate(truth.view(np.uint8), ker) > 0
    in_slab = cv2.dilate(slab.view(np.uint8), ker) > 0
    recall = float(np.mean(near_w[truth])) if truth.any() else float("nan")
    mine = walls & in_slab
    precision = float(np.mean(near_t[mine])) if mine.any() else float("nan")
    # what the perceived walls off the JSON's are drawn in: the colour layer nearest each
    # (a colour drawing's partitions are walls the JSON, structure only, does not hold)
    false_by = []
    from perception.drawing import colour_layers

    lab = colour_layers(img, ink)
    if lab is not None and mine.any():
        bgr = img[:, :, :3] if img.dtype == np.uint8 else (img[:, :, :3] >> 8).astype(np.uint8)
        off_t = mine & ~near_t
        # each work pixel's layer: the most common layer in its block (any ink in it)
        blocks = np.zeros(walls.shape + (int(lab.max()) + 1,), np.int32)
        for dy in range(f):
            for dx in range(f):
                b = lab[dy: walls.shape[0] * f: f, dx: walls.shape[1] * f: f][: walls.shape[0], : walls.shape[1]]
                for k in range(1, blocks.shape[2]):
                    blocks[:, :, k] += b == k
        got = blocks[:, :, 1:].argmax(axis=2) + 1
        has = blocks[:, :, 1:].max(axis=2) > 0
        total = int(np.count_nonzero(off_t))
        for k in range(1, blocks.shape[2]):
            cnt = int(np.count_nonzero(off_t & has & (got == k)))
            if cnt:
                col = tuple(int(v) for v in np.median(bgr[lab == k], axis=0)[::-1])
                false_by.append((cnt / total, f"rgb{col}"))
        hollow = int(np.count_nonzero(off_t & ~has))
        if hollow:
            false_by.append((hollow / total, "no ink (the hollow between a wall's two lines)"))
        false_by.sort(reverse=True)
    return {"name": name, "kind": kind.line(), "recall": recall, "precision": precision,
            "grid_m": mw, "seconds": secs, "walls": len(rects), "false_by": false_by}


def main(argv=None) -> int:
    names = (argv if argv is not None else sys.argv[1:]) or ["floor848", "floor302"]
    for n in names:
        if not (DATA / f"{n}.json").exists():
            print(f"{n}: not present in {DATA}")
            continue
        r = score(n)
        print(f"{n}: {r['walls']} walls; read as {r['kind']}; grid {r['grid_m']:.4f} m/px; "
              f"recall {100 * r['recall']:.1f} %, precision {100 * r['precision']:.1f} % "
              f"(within 0.10 m); walls in {r['seconds']:.1f} s")
        if r["false_by"]:
            print("  perceived walls off the JSON's, by the colour they are drawn in: " + ", ".join(
                f"{100 * v:.0f} % {c}" for v, c in r["false_by"][:5]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
