"""Big sheet benchmark (issue 9): a 15000 x ~1600 px colour drawing (``filled`` style: grey
corridor, coloured rooms, door arcs, dimension line, scale bar, title block) perceived end to
end. ``python -m bench.big_drawing [--style lines]`` (default ``filled``); prints the sheet
size, seconds, rooms, doors, the doors marked by their swings and the peak RSS."""

from __future__ import annotations

import resource
import sys
import time


def main(argv=None) -> int:
    from perception.pipeline import perceive_array
    from perception.synth import generate

    import argparse

    ap = argparse.ArgumentParser(prog="python -m bench.big_drawing")
    ap.add_argument("--style", default="filled", choices=("filled", "lines", "rgba"))
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    p = generate(layout="straight", style=args.style, seed=0, n_rooms=84, m_per_px=0.0125)
    t1 = time.perf_counter()
    rep: dict = {}
    m = perceive_array(p.image, p.truth["m_per_px"], {"scale": {"m_per_px": p.truth["m_per_px"]}},
                       report=rep)
    t2 = time.perf_counter()
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2 ** 20
    h, w = p.image.shape[:2]
    print(f"sheet {w} x {h} px colour, {p.truth['m_per_px']} m/px; generated in {t1 - t0:.1f} s; "
          f"perceived in {t2 - t1:.1f} s ({rep['kind'].line()}): {len(m.rooms())} rooms of "
          f"{len(p.truth['rooms'])}, {len(m.doors)} doors of {len(p.truth['doors'])} "
          f"({len(rep.get('door_swings', []))} by their swings); "
          f"peak RSS {rss:.2f} GiB")
    return 0


if __name__ == "__main__":
    sys.exit(main())
