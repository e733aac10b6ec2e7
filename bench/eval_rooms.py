"""Room segmentation against human ground truth on the ipa maps (Bormann et al., ICRA 2016).

Run:  python -m bench rooms [--folds 5] [--data DIR] [--variant unfurnished|furnished]
                            [--save DIR] [--cli] [--set NAME=VALUE ...]

What is scored is the product's stored segmentation: every map goes through
:func:`perception.pipeline.perceive` (what ``cogmap build`` runs) with a map_server YAML
(0.05 m/px; ipa's convention, white (> 250) free: :data:`MAP_YAML`; ``--nav2`` reads the
maps with Nav2's default thresholds instead) and :func:`kbs.export.label_image` (what
``cogmap export rooms --format png`` encodes), so the benchmark and the product cannot
drift apart; ``--cli`` runs the two commands themselves in a scratch knowledge base and
checks that their PNG is the same image.

Metric (docs/benchmarks.md): ground-truth rooms are the 4-connected white (>250) blobs of
``*_gt_segmentation.png``; segments are the exported labels; blobs of <= 100 px are ignored
on both sides; free space (white, >250) no kept segment covers counts as one extra segment.
A segment's precision is its largest overlap with one room over its area, a room's recall
its largest overlap with one segment over its area; both are averaged over segments / rooms
of a map, then over maps.

``--folds K``: cross-validation. The maps (sorted by name) are dealt into K folds; for each
fold the setting of :data:`GRID` with the best mean (recall + precision) / 2 on the other
folds' maps (both variants) is chosen and scored on the fold's own maps. Every map is scored
once, held out; the report gives each fold's choice, each map's held-out figures, the mean
and the worst map.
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
#: The settings cross-validation chooses from (perception.rooms.segment_spaces keywords):
#: how much wider than a wide opening (2-3 m) both sides must be, and how much wider than a
#: door. The product's defaults (1.5, 1.25) are the middle of each range.
GRID = [{"opening_contrast": oc, "door_contrast": dc}
        for oc in (1.3, 1.5, 1.7) for dc in (1.15, 1.25, 1.35)]
#: map_server YAML fields for an ipa map (what a user gives ``cogmap build``): ipa's
#: convention, white (> 250) free and everything else (black walls, grey unknown, the grey
#: furniture of the furnished variants) not free, so free_thresh 0.0196 (occupancy
#: (255 - p) / 255 < 0.0196 exactly for p > 250); Nav2's default 0.196 would make the grey
#: (205-250) unknown and furniture free
MAP_YAML = {"resolution": M_PER_PX, "origin": [0.0, 0.0, 0.0], "negate": 0,
            "occupied_thresh": 0.65, "free_thresh": 0.0196, "mode": "trinary"}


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


def map_yaml(image: Path, scratch: Path) -> Path:
    """A map_server YAML for an ipa image, written into ``scratch``."""
    import yaml

    scratch.mkdir(parents=True, exist_ok=True)
    out = scratch / f"{image.stem}.yaml"
    out.write_text(yaml.safe_dump({"image": str(image.resolve()), **MAP_YAML}, sort_keys=False))
    return out


def product_labels(image: Path, scratch: Path, **kw):
    """``(labels, model)``: the label image ``cogmap export rooms --format png`` writes for
    ``image`` built as ``cogmap build`` builds it (perception.pipeline.perceive on its map
    YAML, then kbs.export.label_image); ``kw``: segment_spaces keywords."""
    from kbs.export import label_image
    from perception.pipeline import perceive

    model = perceive(map_yaml(image, scratch), name=image.stem, **kw)
    return label_image(model), model


def cli_labels(image: Path, scratch: Path) -> np.ndarray:
    """The label PNG of ``cogmap build MAP.yaml`` + ``cogmap export rooms --format png``,
    run as commands in a scratch knowledge base."""
    import subprocess

    y = map_yaml(image, scratch)
    db, png = scratch / f"{image.stem}.db", scratch / f"{image.stem}_rooms.png"
    db.unlink(missing_ok=True)
    exe = [sys.executable, "-m", "kbs"]  # the cogmap command (kbs/__main__.py)
    for cmd in (["build", str(y), "--db", str(db), "-q"],
                ["export", "rooms", "--format", "png", "-o", str(png), "--db", str(db)]):
        r = subprocess.run(exe + cmd, capture_output=True, text=True)
        if r.returncode:
            raise SystemExit(f"cogmap {' '.join(cmd)} failed: {r.stderr.strip()}")
    return cv2.imread(str(png), cv2.IMREAD_UNCHANGED)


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
    print("  corridor: " + ("one space, kind corridor" if ok_corr
                            else f"NOT found as one corridor: {corr}"))
    c = next(iter(corr))
    found = 0
    for name, k in lab.items():
        distinct = k != 0 and k != c and list(lab.values()).count(k) == 1
        doors = [d for d in seg.doorways if set(d.spaces) == {k, c}]
        good = distinct and seg.kinds.get(k) == "room" and bool(doors)
        found += good
        w = ", ".join(f"{d.width_px * m:.2f} m at ({d.centre_px[0]:.0f}, {d.centre_px[1]:.0f})"
                      for d in doors)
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


def score_all(entries, settings, variants, scratch: Path, save: Path | None = None,
              verbose: bool = True) -> dict:
    """``{(setting index, variant, map name): (recall, precision, rooms, segments, doors,
    seconds)}`` for every setting, variant and map."""
    out = {}
    for name, plain, furn, gtp in entries:
        gt = gt_rooms(gtp)
        for variant, path in (("unfurnished", plain), ("furnished", furn)):
            if variant not in variants:
                continue
            free = read_free(path)
            for si, kw in enumerate(settings):
                t0 = time.perf_counter()
                labels, model = product_labels(path, scratch, **kw)
                dt = time.perf_counter() - t0
                r, p, ng, ns = recall_precision(labels, gt, free)
                out[si, variant, name] = (r, p, ng, ns, len(model.doors), dt)
                if verbose:
                    tag = "" if len(settings) == 1 else f" [{_fmt(kw)}]"
                    print(f"{variant:12s} {name:18s} recall {100*r:5.1f}  precision {100*p:5.1f}  "
                          f"rooms {ng:3d} segments {ns:3d} doors {len(model.doors):3d}  "
                          f"{dt*1000:6.0f} ms{tag}", flush=True)
                if save and si == 0:
                    save.mkdir(parents=True, exist_ok=True)
                    cv2.imwrite(str(save / f"{name}_{variant}.png"), colour(labels.astype(np.int32)))
    return out


def _fmt(kw: dict) -> str:
    return ", ".join(f"{k}={v}" for k, v in kw.items()) or "defaults"


def cross_validate(table: dict, names: list[str], variants, k: int) -> list[dict]:
    """Per fold: the chosen setting (best mean (recall + precision) / 2 over the other folds'
    maps and ``variants``; the first, i.e. the defaults' neighbourhood order of GRID, on a
    tie) and the held-out maps."""
    folds = [names[i::k] for i in range(k)]
    n_set = 1 + max(si for si, _, _ in table)
    out = []
    for fi, held in enumerate(folds):
        train = [n for n in names if n not in held]

        def fit(si):
            v = [(table[si, var, n][0] + table[si, var, n][1]) / 2 for n in train for var in variants]
            return float(np.mean(v))

        fits = [fit(si) for si in range(n_set)]
        best = max(range(n_set), key=lambda si: (round(fits[si], 6), -abs(si - n_set // 2)))
        out.append({"fold": fi + 1, "held_out": held, "setting": best, "train_fit": fits[best]})
    return out


def run(argv: list[str] | None = None) -> int:
    import tempfile

    ap = argparse.ArgumentParser(prog="python -m bench rooms", description=__doc__.splitlines()[0])
    ap.add_argument("--data", type=Path, default=DEFAULT_DATA)
    ap.add_argument("--save", type=Path, help="write coloured segmentations here")
    ap.add_argument("--only", help="comma-separated map names")
    ap.add_argument("--variant", choices=("unfurnished", "furnished"), help="only this variant")
    ap.add_argument("--folds", type=int, default=0,
                    help="cross-validate the settings of GRID over this many folds of maps")
    ap.add_argument("--cli", action="store_true",
                    help="also run cogmap build + cogmap export rooms as commands and check "
                         "their PNG is the scored image")
    ap.add_argument("--nav2", action="store_true",
                    help="read the maps with Nav2's default thresholds (free_thresh 0.196: grey "
                         "unknown and furniture free) instead of ipa's convention")
    ap.add_argument("--no-hotel", action="store_true", help="skip the rmf_hotel L2 check")
    ap.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                    help="perception.rooms.segment_spaces keyword argument (float), "
                         "e.g. --set door_contrast=1.2")
    args = ap.parse_args(argv)
    if args.nav2:
        MAP_YAML["free_thresh"] = 0.196
    kwargs = {}
    for kv in args.set:
        k, _, v = kv.partition("=")
        kwargs[k] = tuple(float(x) for x in v.split(",")) if "," in v else float(v)
    entries = [e for e in maps(args.data) if not args.only or e[0] in args.only.split(",")]
    if not entries:
        raise SystemExit(f"{args.data}: no *_gt_segmentation.png maps found")
    variants = [args.variant] if args.variant else ["unfurnished", "furnished"]
    names = [e[0] for e in entries]
    with tempfile.TemporaryDirectory(prefix="cogmap_bench_rooms_") as tmp:
        scratch = Path(tmp)
        if args.folds:
            if not 2 <= args.folds <= len(entries):
                raise SystemExit(f"--folds must be 2..{len(entries)} (maps), not {args.folds}")
            settings = [dict(g, **kwargs) for g in GRID]
            print(f"scoring {len(settings)} settings x {len(entries)} maps x {len(variants)} variants",
                  flush=True)
            table = score_all(entries, settings, variants, scratch, verbose=False)
            folds = cross_validate(table, names, variants, args.folds)
            held = {}
            for f in folds:
                print(f"fold {f['fold']}: held out {', '.join(f['held_out'])}; chosen on the other "
                      f"{len(names) - len(f['held_out'])} maps: {_fmt(settings[f['setting']])} "
                      f"(train (R+P)/2 {100 * f['train_fit']:.1f})")
                for n in f["held_out"]:
                    for var in variants:
                        held[var, n] = table[f["setting"], var, n]
            report(held, names, variants, "held out")
        else:
            table = score_all(entries, [kwargs], variants, scratch, save=args.save)
            report({(v, n): table[0, v, n] for v in variants for n in names}, names, variants,
                   "in sample" if kwargs else "defaults")
        if args.cli:
            for name, plain, furn, _ in entries:
                for var, path in (("unfurnished", plain), ("furnished", furn)):
                    if var not in variants:
                        continue
                    a = cli_labels(path, scratch)
                    b, _ = product_labels(path, scratch, **kwargs)
                    same = a is not None and a.shape == b.shape and bool(np.array_equal(a, b))
                    print(f"cli {var:12s} {name:18s} {'same image' if same else 'DIFFERENT'}")
    if not args.no_hotel and (HOTEL / "hotel_L2.png").exists():
        hotel(args.save)
    return 0


def report(rows: dict, names, variants, what: str) -> None:
    """Per-map table, then the mean and the worst map of each variant."""
    if len(rows) and next(iter(rows.values())):
        for var in variants:
            for n in names:
                r, p, ng, ns, nd, dt = rows[var, n]
                print(f"{what:9s} {var:12s} {n:18s} recall {100*r:5.1f}  precision {100*p:5.1f}  "
                      f"rooms {ng:3d} segments {ns:3d} doors {nd:3d}  {dt*1000:6.0f} ms")
    for var in variants:
        sel = [(n, rows[var, n]) for n in names]
        r = [x[1][0] for x in sel]
        p = [x[1][1] for x in sel]
        wr, wp = min(sel, key=lambda x: x[1][0]), min(sel, key=lambda x: x[1][1])
        print(f"MEAN {what} {var:12s} recall {100*np.mean(r):5.1f}  precision {100*np.mean(p):5.1f}  "
              f"over {len(sel)} maps; worst recall {100*wr[1][0]:.1f} ({wr[0]}), worst precision "
              f"{100*wp[1][1]:.1f} ({wp[0]})")


if __name__ == "__main__":
    sys.exit(run())
