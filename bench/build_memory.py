"""``python -m bench memory``: peak RSS of a whole ``cogmap build`` against its image's size.

Generated floors (``perception.synth``, blueprint, 200 rooms at the largest) of several
sizes are written as 8-bit grey PNGs, one also as a 16-bit RGBA PNG (8 bytes a pixel
decoded), and built by child processes; their peak RSS comes from the kernel's accounting
(``VmHWM`` of the child, read every 10 ms). Baseline in the same run: a child that imports what a build imports and
exits. Prints, per plan, pixels, decoded bytes, peak RSS and
``(peak - baseline) / pixels`` and checks the bound documented in docs/reliability.md:

    peak RSS <= baseline + 192 MiB + decoded bytes + 20 bytes x pixels
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
#: the documented bound (docs/reliability.md): bytes a pixel beyond the decoded image, and
#: a fixed allowance over the baseline process (rule engine, knowledge base, buffers)
BYTES_PER_PIXEL = 20
FIXED_MIB = 192

IMPORTS = ("import cv2, numpy, scipy.ndimage, scipy.sparse.csgraph, sqlalchemy, experta, "
           "perception.pipeline, kbs.engine, kbs.store, kbs.commands.build")


def vm_hwm_mib(pid: int) -> float:
    """Peak resident memory so far of a running process (``VmHWM``), MiB; 0 once it exited
    (the hostile-input tests' memory bound reads it too)."""
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1]) / 1024
    except OSError:
        pass
    return 0.0


def _child(cmd: list[str]) -> tuple[int, float, float, str]:
    """(exit code, seconds, peak RSS MiB, stderr tail) of a child process. The peak is the
    child's own ``VmHWM`` (high-water mark) read every 10 ms: ``wait4``'s ``ru_maxrss``
    would keep this process's peak (the plan generation) across fork and exec."""
    t0 = time.perf_counter()
    peak = 0.0
    with tempfile.TemporaryFile() as fe:
        p = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=fe)
        while p.poll() is None:
            peak = max(peak, vm_hwm_mib(p.pid))
            time.sleep(0.01)
        fe.seek(0)
        err = fe.read().decode(errors="replace")[-300:]
    return p.returncode, time.perf_counter() - t0, peak, err


def run(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(prog="python -m bench memory", description=__doc__.split("\n\n")[0])
    ap.add_argument("--sizes", default="1000,2000,4000,8000",
                    help="longer image side in pixels of each generated floor")
    ap.add_argument("--rgba16", type=int, default=4000,
                    help="also build this size as a 16-bit RGBA PNG (0: not)")
    args = ap.parse_args(argv)
    import cv2
    import numpy as np
    import yaml

    from perception.synth import generate

    rc, s, base, err = _child([sys.executable, "-c", IMPORTS])
    assert rc == 0, err
    print(f"baseline (a child importing what a build imports): {base:.0f} MiB, {s:.1f} s")
    print(f"bound: baseline + {FIXED_MIB} MiB + decoded bytes + {BYTES_PER_PIXEL} B x pixels\n")
    print(f"{'plan':22s} {'pixels':>11s} {'decoded':>9s} {'build s':>8s} {'peak MiB':>9s} "
          f"{'B/px over base':>14s} {'bound MiB':>9s}  ok")
    worst = 0.0
    ok_all = True
    with tempfile.TemporaryDirectory() as tmp:
        jobs = [(int(x), False) for x in args.sizes.split(",")]
        if args.rgba16:
            jobs.append((args.rgba16, True))
        for size, rgba in jobs:
            plan = generate(layout="floor", style="blueprint", seed=0, size=size)
            files = plan.write(Path(tmp), f"floor{size}")
            image = files["image"]
            img = cv2.imread(image, cv2.IMREAD_UNCHANGED)
            h, w = img.shape[:2]
            decoded = img.nbytes
            if rgba:
                g = (img.astype(np.uint16) * 257)
                img16 = np.dstack([g, g, g, np.full_like(g, 65535)])
                image = str(Path(tmp) / f"floor{size}_rgba16.png")
                cv2.imwrite(image, img16)
                decoded = img16.nbytes
                del g, img16
                ann = yaml.safe_load(Path(files["annotations"]).read_text())
                ann["image"] = os.path.basename(image)
                Path(files["annotations"]).write_text(yaml.safe_dump(ann))
            del img
            db = str(Path(tmp) / f"kb{size}{'r' if rgba else ''}.db")
            rc, s, peak, err = _child([sys.executable, "-m", "kbs", "build", image,
                                       "--annotations", files["annotations"], "--db", db, "-q"])
            px = w * h
            bound = base + FIXED_MIB + (decoded + BYTES_PER_PIXEL * px) / 2 ** 20
            per_px = (peak - base) * 2 ** 20 / px
            ok = rc == 0 and peak <= bound
            ok_all &= ok
            worst = max(worst, (peak - base - FIXED_MIB) * 2 ** 20 / px - decoded / px)
            name = f"floor {w}x{h}" + (" RGBA16" if rgba else "")
            print(f"{name:22s} {px:11d} {decoded / 2**20:7.0f} M {s:8.1f} {peak:9.0f} "
                  f"{per_px:14.1f} {bound:9.0f}  {'yes' if ok else 'NO ' + err}")
    print(f"\nworst bytes a pixel beyond the decoded image and {FIXED_MIB} MiB: {worst:.1f} "
          f"(bound {BYTES_PER_PIXEL})")
    return 0 if ok_all else 1


if __name__ == "__main__":
    sys.exit(run(sys.argv[1:]))
