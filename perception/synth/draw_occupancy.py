"""Draw a building as a ROS map_server occupancy map (trinary): free 254, occupied 0,
unknown 205 (outside the building and any enclosed space nobody mapped)."""

from __future__ import annotations

import numpy as np

from perception.synth.building import Building, Placement
from perception.synth.draw_blueprint import draw_spaces
from perception.synth.noise import occupancy_noise

FREE, OCCUPIED, UNKNOWN = 254, 0, 205


def draw(b: Building, pl: Placement, noise: float, rng) -> np.ndarray:
    img = np.full(pl.shape, UNKNOWN, dtype=np.uint8)
    draw_spaces(img, b, pl, OCCUPIED, FREE)
    if noise > 0:
        occupancy_noise(img, noise, rng, FREE, OCCUPIED)
    return img


def map_yaml(image_name: str, m_per_px: float, origin_m) -> dict:
    """The map_server YAML of an occupancy image (``origin`` = lower-left pixel's corner)."""
    return {"image": image_name, "resolution": float(m_per_px),
            "origin": [float(origin_m[0]), float(origin_m[1]), 0.0], "negate": 0,
            "occupied_thresh": 0.65, "free_thresh": 0.196, "mode": "trinary"}
