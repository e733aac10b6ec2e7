"""Room segmentation against human ground truth on the ipa maps (Bormann et al., ICRA 2016).

Run:  python -m bench rooms [--data DIR] [--variant unfurnished|furnished] [--save DIR]

Metric (docs/benchmarks.md): ground-truth rooms are the 4-connected white (>250) blobs of
``*_gt_segmentation.png``; segments are the labels of :func:`perception.pipeline.spaces` (the
product's stage 3: :func:`perception.rooms.segment_spaces`, doorways snapped to their wall
gaps) on the map's whole free space (white, >250) at 0.05 m/px, as the compared methods
segment the whole map (perceive itself labels only the robot's main region); blobs of
<= 100 px are ignored on both sides; free space no kept segment covers counts as one extra
segment. A segment's precision is its largest overlap with one room over its area, a room's
recall its largest overlap with one segment over its area; both are averaged over segments /
rooms of a map, then over maps.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import cv2
import numpy as np

DEFAULT_DATA = Path(__file__).resolve().parents[2] / "shared" / "data" / "ipa"
M_PER_PX = 0.05
MIN_BLOB = 100


def maps(data: Path) -> list[tuple[str, Path, Path, Path]]:
    """(name, unfurnished map, furnished map, ground truth) for every map in ``data``."""
    out = []
    for gt in sorted(data.glob("*_gt_segmentation.png")):
        name = gt.name[: -len("_gt_segmentation.png")]
        out.append((name, data / f"{name}.png", data / f"{name}_furnitures.png", gt))
    return out


def read_free(path: Path) -> np.ndarray:
    img = cv2.imread(str(path), cv2.IMREAD_GRAYSCALE)
    if img is None:
        raise SystemExit(f"{path}: cannot read image")
    return img > 250


def gt_rooms(path: Path) -> np.ndarray:
    """Label image of the ground-truth rooms (4-connected white blobs)."""
    _, lab = cv2.connectedComponents(read_free(path).view(np.uint8), connectivity=4,
                                     ltype=cv2.CV_32S)
    return lab


def recall_precision(seg: np.ndarray, gt: np.ndarray, free: np.ndarray) -> tuple[float, float, int, int]:
    """Mean room recall, mean segment precision, number of rooms, number of segments."""
    seg = seg.astype(np.int64).copy()
    gt = gt.astype(np.int64)
    seg_area = np.bincount(seg.ravel())
    seg_area[0] = 0
    small = np.nonzero(seg_area <= MIN_BLOB)[0]
    seg[np.isin(seg, small)] = 0
    extra = int(seg.max()) + 1
    seg[(seg == 0) & free] = extra  # uncovered free space: one extra segment
    gt_area = np.bincount(gt.ravel())
    both = (seg > 0) & (gt > 0)
    n_s, n_g = int(seg.max()) + 1, int(gt.max()) + 1
    inter = np.bincount(seg[both] * n_g + gt[both], minlength=n_s * n_g).reshape(n_s, n_g)
    seg_area = np.bincount(seg.ravel(), minlength=n_s)
    rooms = [g for g in range(1, n_g) if gt_area[g] > MIN_BLOB]
    segs = [s for s in range(1, n_s) if seg_area[s] > MIN_BLOB]
    recall = float(np.mean([inter[:, g].max() / gt_area[g] for g in rooms])) if rooms else 0.0
    precision = float(np.mean([inter[s, :].max() / seg_area[s] for s in segs])) if segs else 0.0
    return recall, precision, len(rooms), len(segs)


HOTEL = Path(__file__).resolve().parents[2] / "shared" / "data" / "rmf_hotel"
# Where the printed labels of hotel_L2.png are (read off the drawing by eye, (col, row)
# px): the 15 numbered rooms and two points on the corridor's centre line (its north-south
# and east-west arms). Only the scale comes from hotel.building.yaml.
HOTEL_ROOMS = {
    "#L2-01": (172, 117), "#L2-02": (320, 121), "#L2-03": (172, 201), "#L2-04": (322, 207),
    "#L2-05": (172, 287), "#L2-06": (172, 373), "#L2-07": (172, 459), "#L2-08": (322, 459),
    "#L2-09": (462, 461), "#L2-10": (100, 595), "#L2-11": (195, 607), "#L2-12": (283, 611),
    "#L2-13": (369, 611), "#L2-14": (455, 609), "#L2-15": (540, 609),
}
HOTEL_CORRIDOR = [(245, 250), (400, 530)]


def hotel_scale(building: Path) -> float:
    """m/px of level L2 from its measurement (two vertices and their distance in metres)."""
    import yaml

    level = yaml.safe_load(building.read_text())["levels"]["L2"]
    v = level["vertices"]
    a, b, attrs = level["measurements"][0]
    return float(attrs["distance"][1]) / math.dist(v[a][:2], v[b][:2])


def hotel(save: Path | None = None) -> int:
    """Segment hotel_L2.png with no annotation but the scale; report the corridor, the 15
    numbered rooms and their doors."""
    from perception.loading import parse_annotations
    from perception.pipeline import free_space, spaces

    m = hotel_scale(HOTEL / "hotel.building.yaml")
    gray = cv2.imread(str(HOTEL / "hotel_L2.png"), cv2.IMREAD_GRAYSCALE)
    free, _, _ = free_space(gray, m, style="blueprint")  # perception.freespace stroke test
    t0 = time.perf_counter()
    seg = spaces(free, m, parse_annotations(None, None))
    dt = time.perf_counter() - t0
    lab = {n: int(seg.labels[r, c]) for n, (c, r) in HOTEL_ROOMS.items()}
    corr = {int(seg.labels[r, c]) for c, r in HOTEL_CORRIDOR}
    print(f"hotel_L2 ({m:.4f} m/px from the 3.4 m measurement): {seg.n_spaces} spaces, "
          f"{len(seg.doorways)} doorways, {dt * 1000:.0f} ms")
    ok_corr = len(corr) == 1 and 0 not in corr and seg.kinds[next(iter(corr))] == "corridor"
    print(f"  corridor: {'one space, kind corridor' if ok_corr else 'NOT found as one corridor: ' + str(corr)}")
    c = next(iter(corr))
    found = 0
    for name, k in lab.items():
        distinct = k != 0 and k != c and list(lab.values()).count(k) == 1
        doors = [d for d in seg.doorways if set(d.spaces) == {k, c}]
        good = distinct and seg.kinds.get(k) == "room" and bool(doors)
        found += good
        w = ", ".join(f"{d.width_px * m:.2f} m at ({d.centre_px[0]:.0f}, {d.centre_px[1]:.0f})" for d in doors)
        print(f"  {name}: space {k} {seg.kinds.get(k)}{'' if distinct else ' (NOT its own space)'}; "
              f"door to the corridor: {w or 'NONE'}")
    print(f"  {found}/15 numbered rooms found as rooms of their own with a door to the corridor")
    if save:
        save.mkdir(parents=True, exist_ok=True)
        img = colour(seg.labels)
        for d in seg.doorways:
            a, b = d.ends_px
            cv2.line(img, (round(a[0]), round(a[1])), (round(b[0]), round(b[1])), (0, 0, 255), 2)
        cv2.imwrite(str(save / "hotel_L2.png"), img)
    return found


def colour(labels: np.ndarray) -> np.ndarray:
    rng = np.random.default_rng(1)
    lut = rng.integers(60, 255, size=(int(labels.max()) + 1, 3), dtype=np.uint8)
    lut[0] = 0
    return lut[labels]


def run(argv: list[str] | None = None) -> int:
    from perception.loading import parse_annotations
    from perception.pipeline import spaces

    ap = argparse.ArgumentParser(prog="python -m bench rooms", description=__doc__.splitlines()[0])
    ap.add_argument("--data", type=Path, default=DEFAULT_DATA)
    ap.add_argument("--save", type=Path, help="write coloured segmentations here")
    ap.add_argument("--only", help="comma-separated map names")
    ap.add_argument("--variant", choices=("unfurnished", "furnished"), help="only this variant")
    ap.add_argument("--no-hotel", action="store_true", help="skip the rmf_hotel L2 check")
    ap.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                    help="perception.rooms.segment_spaces keyword argument (float), "
                         "e.g. --set door_contrast=1.2")
    args = ap.parse_args(argv)
    kwargs = {}
    for kv in args.set:
        k, _, v = kv.partition("=")
        kwargs[k] = tuple(float(x) for x in v.split(",")) if "," in v else float(v)

    rows = []
    for name, plain, furn, gtp in maps(args.data):
        if args.only and name not in args.only.split(","):
            continue
        gt = gt_rooms(gtp)
        for variant, path in (("unfurnished", plain), ("furnished", furn)):
            if args.variant and variant != args.variant:
                continue
            free = read_free(path)
            t0 = time.perf_counter()
            seg = spaces(free, M_PER_PX, parse_annotations(None, None), **kwargs)
            dt = time.perf_counter() - t0
            r, p, ng, ns = recall_precision(seg.labels, gt, free)
            rows.append((variant, name, r, p, ng, ns, len(seg.doorways), dt))
            print(f"{variant:12s} {name:18s} recall {100*r:5.1f}  precision {100*p:5.1f}  "
                  f"rooms {ng:3d} segments {ns:3d} doors {len(seg.doorways):3d}  {dt*1000:6.0f} ms",
                  flush=True)
            if args.save:
                args.save.mkdir(parents=True, exist_ok=True)
                img = colour(seg.labels)
                for d in seg.doorways:
                    a, b = d.ends_px
                    cv2.line(img, (round(a[0]), round(a[1])), (round(b[0]), round(b[1])), (0, 0, 255), 2)
                cv2.imwrite(str(args.save / f"{name}_{variant}.png"), img)
    for variant in ("unfurnished", "furnished"):
        sel = [x for x in rows if x[0] == variant]
        if sel:
            print(f"MEAN {variant:12s} recall {100*np.mean([x[2] for x in sel]):5.1f}  "
                  f"precision {100*np.mean([x[3] for x in sel]):5.1f}  over {len(sel)} maps")
    if not args.no_hotel and (HOTEL / "hotel_L2.png").exists():
        hotel(args.save)
    return 0


if __name__ == "__main__":
    sys.exit(run())
