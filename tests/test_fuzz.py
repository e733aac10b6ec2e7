"""Property-based fuzzing of every reader (hypothesis; issue 16, docs/reliability.md).

Each property is what a user is promised whatever the input: a reader returns a sound value
or raises the one error it documents (``PlanError`` / a rule-file problem / exit 2), never
another exception; numbers it accepts are finite and in their documented ranges; the
block-wise conversions give exactly what the whole-array ones give. hypothesis shrinks a
failing input to a small one and prints it.
"""

from __future__ import annotations

import math
import shutil

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import hostile
from perception import loading
from perception.errors import PlanError

FAST = settings(max_examples=300, deadline=None,
                suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
SLOW = settings(max_examples=60, deadline=None,
                suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])

numbers = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(),
                    st.sampled_from([10 ** 400, -10 ** 400, 1e-300, 0, -0.0]))
texts = st.text(alphabet=st.characters(codec="utf-8"), max_size=30)
scalars = st.one_of(st.none(), st.booleans(), numbers, texts)
values = st.recursive(scalars, lambda c: st.one_of(st.lists(c, max_size=4),
                                                  st.dictionaries(texts, c, max_size=4)),
                      max_leaves=20)
points = st.lists(numbers, min_size=0, max_size=3)
annotation_docs = st.fixed_dictionaries({}, optional={
    "scale": st.one_of(numbers, st.fixed_dictionaries({"m_per_px": numbers}), values),
    "measurement": st.one_of(values, st.fixed_dictionaries(
        {"a_px": points, "b_px": points, "distance_m": numbers})),
    "robot_radius_m": numbers,
    "style": scalars,
    "rooms": st.lists(st.fixed_dictionaries({"name": scalars}, optional={
        "label_px": points, "polygon_px": st.lists(points, max_size=5),
        "aliases": st.one_of(values, st.lists(scalars, max_size=3))}), max_size=4),
    "doors": st.lists(st.fixed_dictionaries({"centre_px": points}, optional={
        "width_m": numbers, "name": scalars, "tags": values}), max_size=4),
    "entrances": st.lists(st.fixed_dictionaries({"px": points}, optional={"name": scalars}),
                          max_size=3),
})


def _ok_point(p) -> bool:
    return len(p) == 2 and all(math.isfinite(v) for v in p)


@FAST
@given(doc=st.one_of(annotation_docs, values))
def test_annotations_are_sound_or_refused(doc):
    try:
        ann = loading.parse_annotations(doc, "a.yaml")
    except PlanError as e:
        assert str(e).startswith("a.yaml: ") and "\n" not in str(e)
        assert len(str(e)) < 600  # no value is printed whole
        return
    lo, hi = loading.M_PER_PX_RANGE
    assert ann.m_per_px is None or lo <= ann.m_per_px <= hi
    assert ann.robot_radius_m is None or 0 <= ann.robot_radius_m <= 5
    for r in ann.rooms:
        assert _ok_point(r.label_px) and all(_ok_point(q) for q in r.polygon_px)
        assert len(r.polygon_px) in (0,) or len(r.polygon_px) >= 3
        assert r.name.isprintable() and all(a.isprintable() for a in r.aliases)
    for d in ann.doors:
        assert _ok_point(d.centre_px) and (d.width_m is None or 0 < d.width_m <= 20)
        assert d.name is None or d.name.isprintable()
    for e in ann.entrances:
        assert _ok_point(e.px) and e.name.isprintable()


@FAST
@given(doc=annotation_docs, rows=st.integers(1, 50), cols=st.integers(1, 50))
def test_points_off_the_image_are_refused(doc, rows, cols):
    try:
        ann = loading.parse_annotations(doc, "a.yaml")
    except PlanError:
        return
    pts = [r.label_px for r in ann.rooms] + [q for r in ann.rooms for q in r.polygon_px] + \
        [d.centre_px for d in ann.doors] + [e.px for e in ann.entrances]
    inside = all(-0.5 <= c <= cols - 0.5 and -0.5 <= r <= rows - 0.5 for c, r in pts)
    try:
        loading.check_inside(ann, (rows, cols))
        assert inside
    except PlanError as e:
        assert not inside and "outside the image" in str(e) and f"({cols} x {rows} px" in str(e)


@FAST
@given(text=st.one_of(texts, st.text(max_size=200),
                      st.lists(st.sampled_from(["a: ", "- ", "&x ", "*x ", "[", "]", "{", "}",
                                                "\n", "  ", "!!python/name:os.system", ",",
                                                "1e999", ".nan", "? ", "|", "'", '"']),
                               max_size=40).map("".join)))
def test_yaml_text_loads_or_is_refused(text):
    try:
        loading.yaml_loads(text, "f.yaml")
    except PlanError as e:
        assert str(e).startswith("f.yaml: ") and len(str(e)) < 600


@FAST
@given(levels=st.integers(1, 12), width=st.integers(1, 12))
def test_aliases_expand_within_the_bound_or_are_refused(levels, width):
    text = hostile.alias_bomb(levels, width)
    expanded = width ** levels
    try:
        loading.yaml_loads(text, "b.yaml")
        assert expanded <= loading.MAX_YAML_VALUES  # loaded: it fitted the bound
    except PlanError as e:
        assert expanded > loading.MAX_YAML_VALUES // 3 or levels + 2 > loading.MAX_YAML_DEPTH
        assert "lol" not in str(e)


@FAST
@given(depth=st.integers(1, 3000), flow=st.booleans())
def test_nesting_beyond_the_bound_is_refused(depth, flow):
    # flow: a mapping holding `depth` nested lists; block: `depth` nested mappings
    levels = depth + 1 if flow else depth
    try:
        loading.yaml_loads(hostile.deep_yaml(depth, flow), "d.yaml")
        assert levels <= loading.MAX_YAML_DEPTH
    except PlanError as e:
        assert levels > loading.MAX_YAML_DEPTH and "d.yaml" in str(e)


SIGNATURES = [b"\x89PNG\r\n\x1a\n\0\0\0\rIHDR", b"\xff\xd8\xff\xe0", b"II*\0", b"MM\0*",
              b"P5\n", b"P6 ", b"P1\n", b"BM", b""]


@FAST
@given(sig=st.sampled_from(SIGNATURES), body=st.binary(max_size=300))
def test_image_headers_are_read_or_refused(tmp_path_factory, sig, body):
    p = tmp_path_factory.mktemp("img") / "x.png"
    p.write_bytes(sig + body)
    try:
        h = loading.image_header(p)
        assert h.width >= 0 and h.height >= 0 and h.channels in (1, 3, 4) or h.channels > 4
    except PlanError as e:
        assert str(p) in str(e)
    try:
        img = loading.read_image(p)
        assert img.dtype in (np.uint8, np.uint16) and img.size > 0
    except PlanError as e:
        assert str(p) in str(e)


@SLOW
@given(data=st.data())
def test_truncated_and_damaged_real_images_decode_or_are_refused(tmp_path_factory, data):
    import cv2

    shape = data.draw(st.sampled_from([(40, 30), (40, 30, 3), (40, 30, 4)]))
    dtype = data.draw(st.sampled_from([np.uint8, np.uint16]))
    ext = data.draw(st.sampled_from([".png", ".tif", ".bmp", ".pgm", ".jpg"]))
    assume(not (dtype == np.uint16 and ext in (".bmp", ".jpg")))
    assume(not (ext == ".pgm" and len(shape) == 3))
    a = np.random.default_rng(data.draw(st.integers(0, 1000))).integers(
        0, np.iinfo(dtype).max, shape, dtype=dtype)
    ok, buf = cv2.imencode(ext, a)
    assert ok
    raw = bytearray(buf.tobytes())
    cut = data.draw(st.integers(1, len(raw)))
    for i in data.draw(st.lists(st.integers(0, len(raw) - 1), max_size=4)):
        raw[i] ^= 0xFF
    p = tmp_path_factory.mktemp("img") / f"x{ext}"
    p.write_bytes(bytes(raw[:cut]))
    try:
        img = loading.read_image(p)
        assert img.shape[:2] == (40, 30)
    except PlanError as e:
        assert str(p) in str(e)


@FAST
@given(data=st.data())
def test_block_conversions_equal_whole_array_ones(monkeypatch, data):
    dtype = data.draw(st.sampled_from([np.uint8, np.uint16]))
    ch = data.draw(st.sampled_from([0, 3, 4]))
    rows, cols = data.draw(st.integers(1, 30)), data.draw(st.integers(1, 30))
    shape = (rows, cols, ch) if ch else (rows, cols)
    a = np.random.default_rng(data.draw(st.integers(0, 10 ** 6))).integers(
        0, int(np.iinfo(dtype).max) + 1, shape, dtype=dtype)
    spec = loading.MapSpec("m.yaml", "m.png", 0.05, (0, 0, 0), data.draw(st.booleans()),
                           0.65, 0.196, data.draw(st.sampled_from(["trinary", "scale", "raw"])))
    whole_gray = loading._gray_block(a)
    whole_occ = loading._occupancy_float(a, spec) if a.ndim == 3 or a.dtype != np.uint8 else None
    monkeypatch.setattr(loading, "_BLOCK_PX", data.draw(st.integers(1, 50)))
    assert np.array_equal(loading.to_gray(a), whole_gray)
    if whole_occ is not None:
        assert np.array_equal(loading.occupancy_from_image(a, spec), whole_occ)


# ----------------------------------------------------------------------------- rule files

RULE_KEYS = [("routing.toml", "tolerance", 1.0, 10.0), ("routing.toml", "merge_within_m", 0.0, 5.0),
             ("profiles.toml", "min_clear_width_m", 0.0, 5.0)]


@SLOW
@given(which=st.sampled_from(RULE_KEYS),
       v=st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-10, 10 ** 5)))
def test_rule_numbers_must_be_finite_and_in_range(tmp_path_factory, which, v):
    from kbs.rulebase import check_rules, default_rules_dir

    file, key, lo, hi = which
    d = tmp_path_factory.mktemp("rules") / "r"
    shutil.copytree(default_rules_dir(), d)
    p = d / file
    lines = p.read_text().splitlines()
    i = next(i for i, ln in enumerate(lines) if ln.strip().startswith(key + " "))
    text = "nan" if isinstance(v, float) and math.isnan(v) else \
        ("inf" if v > 0 else "-inf") if isinstance(v, float) and math.isinf(v) else repr(v)
    lines[i] = f"{key} = {text}"
    p.write_text("\n".join(lines) + "\n")
    problems = check_rules(d)
    sound = math.isfinite(v) and lo <= v <= hi
    mine = [m for f, _, m in problems if f.endswith(file) and f"`{key}`" in m]
    assert bool(mine) != sound, (v, problems)


@SLOW
@given(text=st.text(alphabet=st.characters(codec="utf-8"), max_size=40))
def test_rule_texts_with_control_characters_are_refused(tmp_path_factory, text):
    from kbs.rulebase import check_rules, default_rules_dir

    d = tmp_path_factory.mktemp("rules") / "r"
    shutil.copytree(default_rules_dir(), d)
    p = d / "directions.toml"
    body = p.read_text()
    esc = text.replace("\\", "\\\\").replace('"', '\\"')
    esc = "".join(c if c.isprintable() else f"\\u{ord(c):04x}" if ord(c) < 0x10000 else
                  f"\\U{ord(c):08x}" for c in esc)
    import re
    body = re.sub(r'^start = ".*"$', lambda _m: f'start = "{esc}"', body, count=1, flags=re.M)
    p.write_text(body)
    problems = [m for _, _, m in check_rules(d) if "`start`" in m and "control" in m]
    has_control = any(ord(c) < 0x20 or 0x7F <= ord(c) < 0xA0 for c in text)
    assert bool(problems) == has_control


# ----------------------------------------------------------------------------- the command line

@pytest.fixture(scope="module")
def kb(tmp_path_factory):
    ref = hostile.Reference(tmp_path_factory.mktemp("ref"))
    copy = tmp_path_factory.mktemp("copy") / "kb.db"
    shutil.copyfile(ref.db, copy)
    return ref, str(copy)


@SLOW
@given(q=st.text(max_size=60), as_json=st.booleans())
def test_any_question_is_answered_or_refused_cleanly(kb, q, as_json):
    ref, db = kb
    rc, out, err, s = hostile.cli_inprocess(["ask", q, "--db", db] + (["--json"] if as_json else []))
    assert not hostile.judge(hostile.Case("ask", [], expect="any"), rc, out, err, s)


@SLOW
@given(a=st.one_of(numbers.map(str), texts), b=st.one_of(numbers.map(str), texts),
       kind=st.sampled_from(["px", "m"]))
def test_any_position_is_routed_or_refused_cleanly(kb, a, b, kind):
    ref, db = kb
    rc, out, err, s = hostile.cli_inprocess(["route", "--from", f"{kind}:{a},{b}", "--to", "101",
                                             "--db", db])
    assert not hostile.judge(hostile.Case("route", [], expect="any"), rc, out, err, s)
    try:
        fa, fb = float(a), float(b)
    except (ValueError, OverflowError):
        return
    if not (math.isfinite(fa) and math.isfinite(fb)):
        assert rc == 2  # nan / inf is no position
