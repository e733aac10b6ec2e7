"""Seeded, deterministic floor plans with exact ground truth (docs/synth.md, docs/ground-truth.md).

    from perception.synth import generate, LAYOUTS
    plan = generate(layout="T", style="blueprint", seed=0, m_per_px=0.05)
    plan.image        # numpy uint8 (rows, cols), grayscale
    plan.truth        # dict, format "cogmap-truth/1"
    plan.annotations  # dict, the annotation file perception reads
    plan.map_yaml     # dict (occupancy style) or None
    plan.write("out", "t")  # -> {"image": ..., "truth": ..., "annotations": ..., ...}

The generator builds an abstract building in metres (``layouts.py``), places it on the image
(rotation, scale), draws it with OpenCV straight into one uint8 array and derives the truth
from the abstract building and its corridor graph, never from the pixels.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field, fields

import numpy as np

from perception.errors import PlanError
from perception.synth.building import corridor_polygons, end_kinds, grow_convex, place
from perception.synth.layouts import LAYOUT_FUNCS, ROOM_LAYOUT_FUNCS, Opts

LAYOUTS = tuple(LAYOUT_FUNCS)
#: further layouts for room segmentation (rooms behind wide openings, bays along a hall)
ROOM_LAYOUTS = tuple(ROOM_LAYOUT_FUNCS)
_ALL_LAYOUTS = {**LAYOUT_FUNCS, **ROOM_LAYOUT_FUNCS}
STYLES = ("blueprint", "occupancy", "lines", "filled", "rgba")
MAX_SIDE_PX = 16000
MARGIN_M = 1.5


@dataclass
class SynthPlan:
    """One generated plan: the image, its ground truth, annotations and (occupancy) map YAML."""

    image: np.ndarray
    truth: dict
    annotations: dict
    map_yaml: dict | None = None
    style: str = "blueprint"
    files: dict = field(default_factory=dict)

    def write(self, directory: str | os.PathLike, stem: str) -> dict[str, str]:
        """Write the plan into ``directory`` and return ``{role: path}``.

        blueprint: ``stem.png`` (image), ``stem.yaml`` (annotations), ``stem.truth.json``.
        occupancy: ``stem.pgm`` (image), ``stem.yaml`` (map_server), ``stem.annotations.yaml``,
        ``stem.truth.json``.
        """
        import cv2
        import yaml

        os.makedirs(directory, exist_ok=True)
        d = os.fspath(directory)
        out: dict[str, str] = {}
        img_name = f"{stem}.{'pgm' if self.style == 'occupancy' else 'png'}"
        self.truth["image"] = img_name
        if self.map_yaml is not None:
            self.map_yaml["image"] = img_name
        self.annotations["image"] = img_name
        out["image"] = os.path.join(d, img_name)
        if not cv2.imwrite(out["image"], self.image):
            raise PlanError(out["image"], "could not write the image", "check the directory")
        if self.style == "occupancy":
            out["map_yaml"] = os.path.join(d, f"{stem}.yaml")
            _write_yaml(out["map_yaml"], self.map_yaml, yaml)
            out["annotations"] = os.path.join(d, f"{stem}.annotations.yaml")
        else:
            out["annotations"] = os.path.join(d, f"{stem}.yaml")
        _write_yaml(out["annotations"], self.annotations, yaml)
        out["truth"] = os.path.join(d, f"{stem}.truth.json")
        with open(out["truth"], "w", encoding="utf-8") as f:
            json.dump(self.truth, f, indent=1, sort_keys=False)
            f.write("\n")
        return out


def _write_yaml(path: str, data: dict, yaml) -> None:
    with open(path, "w", encoding="utf-8") as f:
        yaml.safe_dump(data, f, sort_keys=False, default_flow_style=None, width=100)


def _options(layout: str, style: str, m_per_px: float, size, options: dict) -> tuple[Opts, dict]:
    if layout not in _ALL_LAYOUTS:
        raise PlanError(None, f"unknown layout {layout!r}",
                        f"choose one of {', '.join(LAYOUTS + ROOM_LAYOUTS)}")
    if style not in STYLES:
        raise PlanError(None, f"unknown style {style!r}", f"choose one of {', '.join(STYLES)}")
    known = {f.name for f in fields(Opts)}
    extra = {"rotation_deg", "noise", "labels", "door_arcs", "origin_m", "robot_radius_m",
             "lettering", "line_px", "extras", "furniture", "jpeg"}
    bad = sorted(set(options) - known - extra)
    if bad:
        raise PlanError(None, f"unknown option(s) {', '.join(bad)}",
                        f"known options: {', '.join(sorted(known | extra | {'size'}))}")
    if style == "rgba" and options.get("jpeg"):
        raise PlanError(None, "JPEG has no transparency: jpeg does not go with style rgba",
                        "use style lines or filled for JPEG noise")
    if not 1 <= int(options.get("line_px", 1)) <= 3:
        raise PlanError(None, f"line_px must be 1, 2 or 3, not {options.get('line_px')!r}", None)
    o = Opts(**{k: v for k, v in options.items() if k in known})
    if not (0 < m_per_px <= 1.0):
        raise PlanError(None, f"m_per_px must be in (0, 1], not {m_per_px}", None)
    if size is not None and not (16 <= int(size) <= MAX_SIDE_PX):
        raise PlanError(None, f"size must be 16..{MAX_SIDE_PX} px, not {size}", None)
    for name in ("n_rooms", "rooms_per_side"):
        v = getattr(o, name)
        if v is not None and (isinstance(v, bool) or not isinstance(v, int) or v < 1):
            raise PlanError(None, f"{name} must be a whole number >= 1, not {v!r}", None)
    if o.corridor_width_m <= 0 or o.door_width_m <= 0 or o.wall_m <= 0:
        raise PlanError(None, "corridor_width_m, door_width_m and wall_m must be > 0", None)
    return o, options


def generate(layout: str = "T", style: str = "blueprint", seed: int = 0, m_per_px: float = 0.05,
             *, size: int | None = None, **options) -> SynthPlan:
    """Generate one plan.

    ``layout``: one of :data:`LAYOUTS` or :data:`ROOM_LAYOUTS`; ``style``: ``blueprint`` or ``occupancy``; ``seed``
    jitters room widths, door positions and hinges and the noise; ``m_per_px`` the scale
    (metres per pixel), unless ``size`` (px) fixes the longer image side, then the scale
    follows from the building's extent. Options: ``rotation_deg`` (whole plan,
    counter-clockwise on screen), ``noise`` (0 none .. 1 poor scan), ``corridor_width_m``,
    ``door_width_m``, ``wall_m``, ``room_depth_m``, ``room_width_m``, ``rooms_per_side``,
    ``n_rooms``, ``oblique_deg``, ``labels`` / ``door_arcs`` (blueprint, default True),
    ``origin_m`` (map position of the lower-left pixel corner, default (0, 0)),
    ``robot_radius_m`` (written to the annotations, default 0.25), ``lettering``
    (blueprint: rooms renamed and printed in several fonts, sizes and orientations, with
    text that is no name; truth in ``truth["texts"]``, see perception/synth/lettering.py).
    For the drawing styles
    ``lines``, ``filled``, ``rgba`` (``perception.synth.draw_styles``): ``line_px``,
    ``extras``, ``furniture``, ``jpeg``.
    Raises :class:`~perception.errors.PlanError` for unknown layouts, styles or options.
    """
    o, options = _options(layout, style, m_per_px, size, options)
    rng = np.random.default_rng(int(seed))
    b = _ALL_LAYOUTS[layout](o, rng)
    rotation = float(options.get("rotation_deg", 0.0))
    noise = float(options.get("noise", 0.0))
    if noise < 0:
        raise PlanError(None, f"noise must be >= 0, not {noise}", None)
    origin_m = tuple(float(v) for v in options.get("origin_m", (0.0, 0.0)))
    kinds = end_kinds(b)
    outlines = [corridor_polygons(b, c, kinds[c.id], b.wall) for c in b.corridors]
    outlines += [grow_convex(r.polygon, b.wall) for r in b.rooms]
    from perception.synth.draw_styles import EXTRAS_MARGIN_M, STYLES as DRAWN

    drawn = style in DRAWN
    margin = EXTRAS_MARGIN_M if drawn and options.get("extras", True) else MARGIN_M
    pl = place(outlines, b.angle_deg + rotation, m_per_px, margin, size)
    if max(pl.shape) > MAX_SIDE_PX:
        raise PlanError(None, f"the plan would be {pl.shape[1]} x {pl.shape[0]} px, more than "
                        f"{MAX_SIDE_PX}", "use a coarser m_per_px, fewer rooms or --size")

    from perception.synth import draw_blueprint, draw_occupancy
    from perception.synth.truth import build_truth

    stem_img = "plan." + ("pgm" if style == "occupancy" else "png")  # renamed by write()
    texts: list[dict] | None = None
    lettering = None
    if style == "blueprint" and options.get("lettering"):
        from perception.synth.lettering import rename_rooms

        # its own stream, so the rest of the plan is the plan of the same seed without it
        lrng = np.random.default_rng([int(seed), 12])
        rename_rooms(b, lrng)
        texts = []
        lettering = (lrng, texts)
    if style == "occupancy":
        image = draw_occupancy.draw(b, pl, noise, rng)
    elif drawn:
        from perception.synth import draw_styles

        image = draw_styles.draw(style, b, pl, rng, line_px=int(options.get("line_px", 1)),
                                 extras=bool(options.get("extras", True)),
                                 door_arcs=bool(options.get("door_arcs", True)),
                                 furniture=bool(options.get("furniture", True)),
                                 jpeg=int(options.get("jpeg", 0)))
    else:
        image = draw_blueprint.draw(b, pl, noise, rng, labels=bool(options.get("labels", True)),
                                    door_arcs=bool(options.get("door_arcs", True)),
                                    lettering=lettering)
    recorded = {k: (list(v) if isinstance(v, tuple) else v) for k, v in sorted(options.items())}
    if size is not None:
        recorded["size"] = int(size)
    truth = build_truth(b, pl, {"layout": layout, "style": style, "seed": int(seed),
                                "options": recorded, "image": stem_img, "origin_m": origin_m})
    if texts is not None:
        truth["texts"] = texts
    plan = SynthPlan(image=image, truth=truth, annotations={}, style=style)
    plan.annotations = annotations_from_truth(truth, float(options.get("robot_radius_m", 0.25)))
    if style == "occupancy":
        plan.map_yaml = draw_occupancy.map_yaml(stem_img, pl.m_per_px, origin_m)
    return plan


def annotations_from_truth(truth: dict, robot_radius_m: float = 0.25) -> dict:
    """The annotation file a user would write for this plan: scale, room label points and
    names, doors, entrances, robot radius (docs/ground-truth.md, "annotation file")."""
    return {
        "image": truth["image"],
        # the new drawing styles leave the kind of image to be detected
        **({"style": truth["style"]} if truth["style"] in ("blueprint", "occupancy") else {}),
        "scale": {"m_per_px": truth["m_per_px"]},
        "rooms": [{"name": r["name"], "label_px": r["label_px"],
                   "aliases": list(r.get("aliases", []))} for r in truth["rooms"]],
        "doors": [{"centre_px": d["centre_px"], "width_m": d["width_m"], "name": d["id"],
                   "tags": list(d.get("tags", []))} for d in truth["doors"]],
        "entrances": [{"name": e["name"], "px": e["px"]} for e in truth["entrances"]],
        "robot_radius_m": robot_radius_m,
    }


def space_labels(truth: dict, corridors: bool = True):
    """The truth's rooms (1..n) and corridors (n+1..) as an int32 label image; see
    :func:`perception.synth.labels.space_labels`."""
    from perception.synth.labels import space_labels as _labels
    return _labels(truth, corridors)


__all__ = ["generate", "LAYOUTS", "ROOM_LAYOUTS", "STYLES", "SynthPlan", "annotations_from_truth", "space_labels"]
