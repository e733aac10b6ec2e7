"""Bad input: every failure a user can cause is a PlanError with one line that names the
file and what to fix (the CLI turns it into exit code 2), never a traceback."""

from __future__ import annotations

import math
import struct
import zlib

import cv2
import numpy as np
import pytest
import yaml

from perception.errors import PlanError
from perception.loading import (image_size, load_annotations, load_building, load_map_yaml,
                                occupancy_from_image, read_image)
from perception.pipeline import perceive, perceive_array
from perception.synth import generate


def _one_line_naming(err: PlanError, name: str) -> None:
    msg = str(err)
    assert "\n" not in msg
    assert name in msg, msg
    assert ";" in msg, f"no fix given: {msg}"


def _plan(tmp_path, style="occupancy", layout="straight"):
    p = generate(layout=layout, style=style, seed=0)
    return p, p.write(tmp_path, "plan")


def test_missing_file(tmp_path):
    with pytest.raises(PlanError) as e:
        perceive(tmp_path / "nope.png")
    _one_line_naming(e.value, "nope.png")


def test_empty_file(tmp_path):
    f = tmp_path / "empty.png"
    f.write_bytes(b"")
    with pytest.raises(PlanError) as e:
        perceive(f, {"scale": {"m_per_px": 0.05}})
    _one_line_naming(e.value, "empty.png")
    assert "empty" in str(e.value)


def test_unreadable_image(tmp_path):
    f = tmp_path / "junk.png"
    f.write_bytes(b"this is not an image at all" * 10)
    with pytest.raises(PlanError) as e:
        perceive(f, {"scale": {"m_per_px": 0.05}})
    _one_line_naming(e.value, "junk.png")


def test_truncated_png(tmp_path):
    p, files = _plan(tmp_path, "blueprint")
    data = open(files["image"], "rb").read()
    f = tmp_path / "cut.png"
    f.write_bytes(data[: len(data) // 3])
    with pytest.raises(PlanError) as e:
        perceive(f, files["annotations"])
    _one_line_naming(e.value, "cut.png")


@pytest.mark.parametrize("value,word", [(0, "black"), (255, "blank")])
def test_uniform_images(tmp_path, value, word):
    f = tmp_path / f"u{value}.png"
    cv2.imwrite(str(f), np.full((80, 120), value, np.uint8))
    with pytest.raises(PlanError) as e:
        perceive(f, {"scale": {"m_per_px": 0.05}})
    _one_line_naming(e.value, f.name)
    assert word in str(e.value)


def test_all_unknown_map(tmp_path):
    cv2.imwrite(str(tmp_path / "m.pgm"), np.full((60, 60), 205, np.uint8))
    (tmp_path / "m.yaml").write_text("image: m.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n"
                                     "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n")
    with pytest.raises(PlanError) as e:
        perceive(tmp_path / "m.yaml")
    _one_line_naming(e.value, "m.pgm")
    assert "free" in str(e.value)


def _png_header(w: int, h: int) -> bytes:
    ihdr = struct.pack(">IIBBBBB", w, h, 8, 0, 0, 0, 0)
    chunk = b"IHDR" + ihdr
    return (b"\x89PNG\r\n\x1a\n" + struct.pack(">I", len(ihdr)) + chunk
            + struct.pack(">I", zlib.crc32(chunk) & 0xFFFFFFFF))


def test_pixel_limit_checked_before_decoding(tmp_path):
    # a 100000 x 100000 header with no pixel data: rejected from the header alone
    f = tmp_path / "bomb.png"
    f.write_bytes(_png_header(100_000, 100_000))
    assert image_size(f) == (100_000, 100_000)
    with pytest.raises(PlanError) as e:
        read_image(f)
    _one_line_naming(e.value, "bomb.png")
    assert "limit" in str(e.value)


def test_pixel_limit_is_configurable(tmp_path):
    p, files = _plan(tmp_path, "blueprint")
    h, w = p.image.shape
    with pytest.raises(PlanError) as e:
        perceive(files["image"], files["annotations"], max_pixels=h * w - 1)
    _one_line_naming(e.value, "plan.png")
    model = perceive(files["image"], files["annotations"], max_pixels=h * w)
    assert model.rooms()


@pytest.mark.parametrize("ext", ["png", "jpg", "tiff", "pgm", "bmp"])
def test_header_sizes_match_decoder(tmp_path, ext):
    img = np.random.default_rng(0).integers(0, 255, (37, 53), np.uint8)
    f = tmp_path / f"x.{ext}"
    cv2.imwrite(str(f), img)
    assert image_size(f) == (53, 37)
    assert read_image(f).shape[:2] == (37, 53)


def test_no_scale(tmp_path):
    p, files = _plan(tmp_path, "blueprint")
    with pytest.raises(PlanError) as e:
        perceive(files["image"])
    _one_line_naming(e.value, "plan.png")
    assert "scale" in str(e.value)
    with pytest.raises(PlanError):
        perceive_array(p.image, None, None)


GOOD = {"image": "plan.pgm", "resolution": 0.05, "origin": [0.0, 0.0, 0.0], "negate": 0,
        "occupied_thresh": 0.65, "free_thresh": 0.196}


@pytest.mark.parametrize("change,word", [
    ({"resolution": None}, "resolution"),
    ({"resolution": -1}, "resolution"),
    ({"resolution": "fine"}, "resolution"),
    ({"origin": [0, 0]}, "origin"),
    ({"origin": None}, "origin"),
    ({"negate": None}, "negate"),
    ({"negate": 3}, "negate"),
    ({"occupied_thresh": 1.5}, "occupied_thresh"),
    ({"free_thresh": None}, "free_thresh"),
    ({"free_thresh": 0.9}, "free_thresh"),
    ({"mode": "fancy"}, "mode"),
    ({"image": None}, "image"),
    ({"image": "missing.pgm"}, "missing.pgm"),
])
def test_bad_map_yaml(tmp_path, change, word):
    _plan(tmp_path)
    doc = dict(GOOD)
    for k, v in change.items():
        if v is None:
            doc.pop(k)
        else:
            doc[k] = v
    y = tmp_path / "bad.yaml"
    y.write_text(yaml.safe_dump(doc))
    with pytest.raises(PlanError) as e:
        perceive(y)
    msg = str(e.value)
    assert "\n" not in msg and word in msg, msg


def test_map_yaml_not_yaml(tmp_path):
    y = tmp_path / "broken.yaml"
    y.write_text("image: [unclosed\n  resolution: :\n")
    with pytest.raises(PlanError) as e:
        load_map_yaml(y)
    _one_line_naming(e.value, "broken.yaml")


def test_bad_annotations(tmp_path):
    p, files = _plan(tmp_path, "blueprint")
    a = tmp_path / "a.yaml"
    a.write_text(yaml.safe_dump({"scale": {"m_per_px": -2}}))
    with pytest.raises(PlanError) as e:
        perceive(files["image"], a)
    _one_line_naming(e.value, "a.yaml")
    a.write_text(yaml.safe_dump({"scale": {"m_per_px": 0.05}, "doors": [{"centre_px": [1]}]}))
    with pytest.raises(PlanError) as e:
        perceive(files["image"], a)
    _one_line_naming(e.value, "a.yaml")


@pytest.mark.parametrize("doc", [
    [1, 2, 3],
    {"scale": {"m_per_px": 0.05}, "rooms": 5},
    {"scale": {"m_per_px": 0.05}, "rooms": [{"name": "a", "label_px": [1, 2], "aliases": 3}]},
    {"scale": {"m_per_px": 0.05}, "rooms": [{"name": "a", "polygon_px": 7}]},
    {"scale": {"m_per_px": 0.05}, "doors": [{"centre_px": [1, 2], "tags": 4}]},
    {"scale": {"m_per_px": 0.05}, "entrances": [{"name": "e"}]},
    {"scale": {"m_per_px": 0.05}, "style": "sketch"},
    {"scale": "big"},
    {"measurement": {"a_px": [1, 1], "b_px": [1, 1], "distance_m": 2}},
])
def test_malformed_annotations_are_one_line_errors(tmp_path, doc):
    p, files = _plan(tmp_path, "blueprint")
    a = tmp_path / "ann.yaml"
    a.write_text(yaml.safe_dump(doc))
    with pytest.raises(PlanError) as e:
        perceive(files["image"], a)
    _one_line_naming(e.value, "ann.yaml")


def test_measurement_gives_scale(tmp_path):
    p, files = _plan(tmp_path, "blueprint")
    ann = dict(p.annotations)
    ann.pop("scale")
    ann["measurement"] = {"a_px": [10, 10], "b_px": [10, 110], "distance_m": 5.0}
    m = perceive(files["image"], ann)
    assert m.scale.m_per_px == pytest.approx(0.05)


def test_map_yaml_gives_scale_and_origin(tmp_path):
    p = generate(layout="straight", style="occupancy", seed=0, origin_m=(-3.0, 2.0))
    files = p.write(tmp_path, "plan")
    m = perceive(files["map_yaml"], files["annotations"])
    assert m.scale.m_per_px == pytest.approx(0.05)
    assert m.scale.origin_m == pytest.approx((-3.0, 2.0))
    n = next(iter(m.nodes.values()))
    assert n.m == pytest.approx(m.scale.to_m(n.px))


def test_nav2_trinary_semantics():
    # Nav2: occ = 1 - v/255; occ > 0.65 -> occupied, occ < 0.196 -> free, else unknown
    from perception.loading import MapSpec
    spec = MapSpec("m.yaml", "m.pgm", 0.05, (0, 0, 0), False, 0.65, 0.196, "trinary")
    v = np.array([[0, 89, 90, 204, 205, 206, 254, 255]], np.uint8)
    got = occupancy_from_image(v, spec)[0].tolist()
    assert got == [100, 100, -1, -1, -1, 0, 0, 0]
    neg = MapSpec("m.yaml", "m.pgm", 0.05, (0, 0, 0), True, 0.65, 0.196, "trinary")
    assert occupancy_from_image(v, neg)[0].tolist() == [0, -1, -1, 100, 100, 100, 100, 100]
    raw = MapSpec("m.yaml", "m.pgm", 0.05, (0, 0, 0), False, 0.65, 0.196, "raw")
    assert occupancy_from_image(np.array([[0, 50, 100, 101, 255]], np.uint8), raw)[0].tolist() == [0, 50, 100, -1, -1]
    scale = MapSpec("m.yaml", "m.pgm", 0.05, (0, 0, 0), False, 0.65, 0.196, "scale")
    s = occupancy_from_image(np.array([[255, 150, 0]], np.uint8), scale)[0].tolist()
    assert s[0] == 0 and s[2] == 100 and 0 < s[1] < 100
    # a transparent pixel is unknown in scale mode
    rgba = np.zeros((1, 2, 4), np.uint8)
    rgba[..., :3] = 255
    rgba[0, 0, 3] = 255
    assert occupancy_from_image(rgba, scale)[0].tolist() == [0, -1]


def test_unknown_is_not_free(tmp_path):
    # a corridor whose far half is unknown grey: no centre line there
    img = np.zeros((60, 300), np.uint8)
    img[20:40, 10:290] = 254
    img[20:40, 200:290] = 205
    m = perceive_array(img, 0.05, None, style="occupancy", robot_radius_m=0.1)
    xs = [p[0] for e in m.edges.values() for p in e.polyline_px]
    assert xs and max(xs) < 200 and min(xs) < 30


def test_rmf_building_level(tmp_path):
    # a minimal Open-RMF building: one level, a measurement, a door, a named place
    p, files = _plan(tmp_path, "blueprint")
    d0 = p.truth["doors"][0]
    op = d0["opening_px"]
    verts = [[10.0, 10.0, 0, ""], [10.0, 110.0, 0, ""],
             [op[0][0], (op[0][1] + op[2][1]) / 2, 0, ""], [op[1][0], (op[1][1] + op[2][1]) / 2, 0, ""],
             [p.truth["entrances"][0]["px"][0], p.truth["entrances"][0]["px"][1], 0, "front"]]
    doc = {"name": "t", "levels": {"L1": {
        "drawing": {"filename": "plan.png"},
        "measurements": [[0, 1, {"distance": [3, 5.0]}]],
        "vertices": verts,
        "doors": [[2, 3, {"name": [1, "door_a"], "type": [1, "hinged"]}]]}}}
    b = tmp_path / "t.building.yaml"
    b.write_text(yaml.safe_dump(doc))
    img, ann = load_building(b)
    assert img.endswith("plan.png") and ann.m_per_px == pytest.approx(0.05)
    assert ann.doors[0].name == "door_a" and ann.entrances[0].name == "front"
    m = perceive(b, level="L1")
    assert m.scale.m_per_px == pytest.approx(0.05)
    # an RMF level lists only some doors: doorways are detected, the listed one named
    named = [d for d in m.doors.values() if d.name == "door_a"]
    assert len(named) == 1 and len(m.doors) == len(p.truth["doors"])
    assert math.dist(named[0].centre_px, d0["centre_px"]) * 0.05 <= 0.3
    assert m.entrances and next(iter(m.entrances.values())).node
    # the same file as annotations for the drawing
    assert load_annotations(b, image=files["image"]).m_per_px == pytest.approx(0.05)
    with pytest.raises(PlanError) as e:
        load_building(b, level="L9")
    _one_line_naming(e.value, "t.building.yaml")


def test_a_name_with_an_unprintable_character_is_refused_with_its_code_point():
    """Hypothesis found an entrance named by a code point no script assigns (U+1239A) let
    through: names are one line of printable text, said with the character's code point."""
    from perception import loading
    from perception.errors import PlanError

    with pytest.raises(PlanError, match=r"entrances\[0\]\.name holds the unprintable character U\+1239A"):
        loading.parse_annotations({"entrances": [{"px": [0.0, 0.0], "name": "\U0001239a"}]}, "a.yaml")
    assert loading.parse_annotations({"entrances": [{"px": [0.0, 0.0], "name": "Eingang Süd"}]},
                                     "a.yaml").entrances[0].name == "Eingang Süd"
