"""Text printed on a plan: read it (OCR), take it out of the drawing, turn it into names.

* :func:`read_text` reads the words of a grey image with Tesseract (Debian's
  ``tesseract-ocr``, run as a program: its English model ships inside the package, nothing is
  fetched at run time) at 0 degrees and at 90 degrees (text reading bottom to top), and
  groups them into phrases (:class:`TextBox`).
* :func:`erase_text` paints the glyphs of those phrases in the paper's colour, so a label
  never becomes wall: it cannot cut a room nor close a doorway.
* :func:`names_of_spaces` keeps the phrases the name rules accept (:class:`NameRules`, plain
  data from ``rules/names.toml``; perception never reads the rule base itself) and gives each
  to the space whose pixels hold it, or to the doorway it is printed across.

Pixels are ``(col, row)``, origin top-left, of the image given; boxes are
``(col0, row0, col1, row1)`` with the end exclusive. Heights are in pixels: they are the
OCR engine's resolution, not a property of the building (see docs/perception.md, "Text").
Why Tesseract and not RapidOCR: docs/benchmarks.md, "OCR engines".
"""

from __future__ import annotations

import math
import os
import re
import shutil
import subprocess
from dataclasses import dataclass, field

import cv2
import numpy as np

__all__ = ["TextBox", "NameRules", "ReadName", "OcrUnavailable", "engine", "read_text",
           "erase_text", "classify", "names_of_spaces"]

# Tesseract reads glyphs best about 20-30 px high; printed labels of 8-60 px are scaled
# by this so the smallest become ~20 px (measured on hotel L2: 11 px text read 0/15 room
# numbers right at 1x, 15/15 at 2x; docs/benchmarks.md).
UPSCALE = 2.0
# Above this many pixels (after upscaling) the image is read at a smaller factor: Tesseract
# takes about a second per 1.5 million pixels on this machine.
MAX_OCR_PIXELS = 24_000_000
# A run of Tesseract on one image may take this long before it is given up (seconds).
TIMEOUT_S = 120.0


class OcrUnavailable(RuntimeError):
    """No OCR engine on this machine (``tesseract`` not on PATH)."""


@dataclass(frozen=True)
class TextBox:
    """One phrase read off the plan. ``confidence`` in 0..1 (the lowest of its words);
    ``box_px`` ``(col0, row0, col1, row1)``; ``angle_deg`` 0 (left to right), 90 (bottom
    to top) or 270 (top to bottom); ``height_px`` the glyphs' height (across the reading direction)."""

    text: str
    confidence: float
    box_px: tuple[float, float, float, float]
    angle_deg: int = 0

    @property
    def centre_px(self) -> tuple[float, float]:
        c0, r0, c1, r1 = self.box_px
        return ((c0 + c1 - 1) / 2.0, (r0 + r1 - 1) / 2.0)

    @property
    def height_px(self) -> float:
        c0, r0, c1, r1 = self.box_px
        return float(c1 - c0) if self.angle_deg in (90, 270) else float(r1 - r0)


def engine() -> str | None:
    """Path of the OCR program, None when it is not installed."""
    return os.environ.get("COGMAP_TESSERACT") or shutil.which("tesseract")


def _tesseract_tsv(gray: np.ndarray, exe: str, timeout_s: float) -> str:
    ok, png = cv2.imencode(".png", gray)
    if not ok:  # pragma: no cover - OpenCV encodes any uint8 image
        raise OcrUnavailable("could not encode the image for OCR")
    # one thread: the machine's cores are better spent on two plans than on one
    env = dict(os.environ, OMP_THREAD_LIMIT="1")
    try:
        res = subprocess.run([exe, "stdin", "stdout", "--psm", "11", "-l", "eng", "tsv"],
                             input=png.tobytes(), capture_output=True, timeout=timeout_s,
                             env=env, check=False)
    except (OSError, subprocess.TimeoutExpired) as e:
        raise OcrUnavailable(f"tesseract did not run: {e}") from None
    if res.returncode != 0:
        msg = res.stderr.decode("utf-8", "replace").strip().splitlines()
        raise OcrUnavailable(f"tesseract failed: {msg[-1] if msg else res.returncode}")
    return res.stdout.decode("utf-8", "replace")


def _phrases(tsv: str, f: float) -> list[tuple[str, float, tuple[float, float, float, float]]]:
    """Words of a Tesseract TSV grouped into phrases: the words of one line closer than a
    glyph height apart. Boxes divided by the upscaling ``f``."""
    lines: dict[tuple, list] = {}
    for row in tsv.splitlines()[1:]:
        p = row.split("\t")
        if len(p) < 12 or not p[11].strip():
            continue
        try:
            conf = float(p[10])
            left, top, w, h = (int(x) for x in p[6:10])
        except ValueError:
            continue
        if conf < 0:
            continue
        lines.setdefault((p[1], p[2], p[3], p[4]), []).append(
            (left, top, left + w, top + h, conf / 100.0, p[11].strip()))
    out = []
    for words in lines.values():
        words.sort()
        group = [words[0]]
        for w in words[1:]:
            hgt = max(g[3] - g[1] for g in group)
            if w[0] - group[-1][2] > 1.0 * hgt:
                out.append(group)
                group = [w]
            else:
                group.append(w)
        out.append(group)
    res = []
    for g in out if lines else []:
        box = (min(w[0] for w in g) / f, min(w[1] for w in g) / f,
               max(w[2] for w in g) / f, max(w[3] for w in g) / f)
        res.append((" ".join(w[5] for w in g), min(w[4] for w in g), box))
    return res


def _iou(a, b) -> float:
    iw = min(a[2], b[2]) - max(a[0], b[0])
    ih = min(a[3], b[3]) - max(a[1], b[1])
    if iw <= 0 or ih <= 0:
        return 0.0
    inter = iw * ih
    return inter / ((a[2] - a[0]) * (a[3] - a[1]) + (b[2] - b[0]) * (b[3] - b[1]) - inter)


def read_text(gray: np.ndarray, *, angles: tuple[int, ...] = (0, 90),
              upscale: float = UPSCALE, max_pixels: int = MAX_OCR_PIXELS,
              timeout_s: float = TIMEOUT_S) -> list[TextBox]:
    """Every phrase Tesseract reads on ``gray`` (uint8, rows x cols), at each of ``angles``
    (0: left to right; 90: bottom to top, read on the image turned a quarter clockwise).
    A phrase read at 90 degrees that covers one read at 0 is kept only if more confident.
    Raises :class:`OcrUnavailable` when there is no engine."""
    exe = engine()
    if exe is None:
        raise OcrUnavailable("no OCR engine: install Debian's tesseract-ocr (`make ocr`)")
    if gray.ndim == 3:
        gray = cv2.cvtColor(gray, cv2.COLOR_BGR2GRAY)
    if gray.dtype != np.uint8:
        gray = cv2.normalize(gray, None, 0, 255, cv2.NORM_MINMAX).astype(np.uint8)
    rows, cols = gray.shape
    f = min(upscale, math.sqrt(max_pixels / max(rows * cols, 1)))
    big = cv2.resize(gray, None, fx=f, fy=f, interpolation=cv2.INTER_CUBIC) if f != 1 else gray
    found: list[TextBox] = []
    for a in angles:
        if a == 0:
            for text, conf, box in _phrases(_tesseract_tsv(big, exe, timeout_s), f):
                found.append(TextBox(text, conf, box, 0))
        elif a == 90:
            turned = cv2.rotate(big, cv2.ROTATE_90_CLOCKWISE)
            for text, conf, (c0, r0, c1, r1) in _phrases(_tesseract_tsv(turned, exe, timeout_s), f):
                # turned[r', c'] = image[rows - 1 - c', r'] (in the image's own pixels)
                box = (r0, rows - c1, r1, rows - c0)
                found.append(TextBox(text, conf, box, 90))
        elif a == 270:
            turned = cv2.rotate(big, cv2.ROTATE_90_COUNTERCLOCKWISE)
            for text, conf, (c0, r0, c1, r1) in _phrases(_tesseract_tsv(turned, exe, timeout_s), f):
                # turned[r', c'] = image[r'... ] : image col = cols - 1 - r', image row = c'
                box = (cols - r1, c0, cols - r0, c1)
                found.append(TextBox(text, conf, box, 270))
        else:
            raise ValueError(f"angle {a}: only 0, 90 and 270 are read")
    flat = [b for b in found if b.angle_deg == 0]
    keep = list(flat)
    for b in found:
        if b.angle_deg == 0:
            continue
        rivals = [x for x in flat if _iou(x.box_px, b.box_px) > 0.1]
        if all(b.confidence > x.confidence for x in rivals):
            keep = [x for x in keep if x not in rivals] + [b]
    return keep


def erase_text(gray: np.ndarray, boxes: list[TextBox], *, min_confidence: float = 0.5,
               max_height_px: float = 80.0) -> np.ndarray:
    """A copy of ``gray`` with the glyphs of ``boxes`` painted in the paper's colour: in
    each box (grown by a fifth of its height), every dark connected component that does not
    reach the grown box's border. Walls a label is printed across run on beyond its box,
    so they stay. Boxes less confident than ``min_confidence``, taller than
    ``max_height_px``, without a letter or digit, or of one character read with less than
    0.8 confidence (a misread drawing: a stair's lines read "|", "=", "1") are left alone."""
    out = gray.copy()
    rows, cols = gray.shape[:2]
    for b in boxes:
        if b.confidence < min_confidence or b.height_px > max_height_px:
            continue
        # a line, a hatch or a stair read as "|", "=", "1": not enough to call it text
        alnum = sum(ch.isalnum() for ch in b.text)
        if alnum == 0 or (alnum == 1 and b.confidence < 0.8):
            continue
        pad = max(2, int(round(0.2 * b.height_px)))
        c0 = max(0, int(math.floor(b.box_px[0])) - pad)
        r0 = max(0, int(math.floor(b.box_px[1])) - pad)
        c1 = min(cols, int(math.ceil(b.box_px[2])) + pad)
        r1 = min(rows, int(math.ceil(b.box_px[3])) + pad)
        if c1 - c0 < 3 or r1 - r0 < 3:
            continue
        crop = out[r0:r1, c0:c1]
        g = crop if crop.ndim == 2 else cv2.cvtColor(crop, cv2.COLOR_BGR2GRAY)
        paper = np.percentile(g, 90)
        ink = (g < (int(paper) + int(g.min())) / 2).astype(np.uint8)
        n, lab, stats, _ = cv2.connectedComponentsWithStats(ink, connectivity=8)
        h, w = ink.shape
        for k in range(1, n):
            x, y, bw, bh = stats[k, :4]
            on_border = x == 0 or y == 0 or x + bw >= w or y + bh >= h
            if not on_border:
                crop[lab == k] = paper if crop.ndim == 2 else (paper, paper, paper)
    return out


# ----------------------------------------------------------------------------- names


@dataclass(frozen=True)
class NameRules:
    """Which texts are names (from ``rules/names.toml``; see docs/rules.md). Patterns are
    Python regular expressions matched against the whole text (case ignored)."""

    number_patterns: tuple[str, ...] = (r"#?[A-Z]{0,3}\d{0,3}[-.]?\d{1,4}[A-Z]?",)
    name_patterns: tuple[str, ...] = (r"[A-Z][A-Z .&'/-]{1,40}",)
    never: tuple[str, ...] = ()
    never_words: tuple[str, ...] = ()
    never_patterns: tuple[str, ...] = ()
    short_names: tuple[str, ...] = ()
    strip: str = " .,:;*_|!"
    min_confidence: float = 0.5
    min_letters: int = 3

    @classmethod
    def from_data(cls, data: dict | None) -> "NameRules":
        """From the plain ``[names]`` and ``[text]`` tables of ``rules/names.toml``."""
        if not data:
            return cls()
        n = data.get("names", {})
        t = data.get("text", {})
        d = cls()
        return cls(number_patterns=tuple(n.get("number_patterns", d.number_patterns)),
                   name_patterns=tuple(n.get("name_patterns", d.name_patterns)),
                   never=tuple(n.get("never", ())),
                   never_words=tuple(n.get("never_words", ())),
                   never_patterns=tuple(n.get("never_patterns", ())),
                   short_names=tuple(n.get("short_names", ())),
                   strip=n.get("strip", d.strip),
                   min_confidence=float(t.get("min_confidence", d.min_confidence)),
                   min_letters=int(n.get("min_letters", d.min_letters)))

    @property
    def _compiled(self):
        c = _COMPILED.get(self)
        if c is None:
            flags = re.I
            c = ([re.compile(p, flags) for p in self.number_patterns],
                 [re.compile(p, flags) for p in self.name_patterns],
                 [re.compile(p, flags) for p in self.never_patterns],
                 {w.casefold() for w in self.never},
                 {w.casefold() for w in self.never_words},
                 {w.casefold() for w in self.short_names})
            _COMPILED[self] = c
        return c


_COMPILED: dict = {}


def classify(text: str, rules: NameRules) -> tuple[str, str] | None:
    """``("number", "#L2-12")`` or ``("name", "CONSULT. RM")`` for a text the rules take as
    a room number or name (stripped of the ``strip`` characters at its ends), None for
    anything else: a ``never`` text ("N"), a phrase holding a ``never_words`` word
    ("SCALE"), a ``never_patterns`` phrase (a dimension), a name of fewer than
    ``min_letters`` letters not in ``short_names``, or a text no pattern fits."""
    numbers, names, never_rx, never, never_words, short = rules._compiled
    t = " ".join(text.split()).strip(rules.strip)
    if not t:
        return None
    words = re.findall(r"[^\W_]+", t.casefold())
    if t.casefold() in never or any(w in never_words for w in words):
        return None
    if t.casefold() in short:
        return "name", t
    if any(rx.fullmatch(t) for rx in never_rx):
        return None
    if any(ch.isdigit() for ch in t) and any(rx.fullmatch(t) for rx in numbers):
        return "number", t
    letters = sum(ch.isalpha() for ch in t)
    if letters >= rules.min_letters and any(rx.fullmatch(t) for rx in names):
        return "name", t
    return None


@dataclass(frozen=True)
class ReadName:
    """A name read off the plan for one space: ``text`` as printed, ``kind`` ``number`` or
    ``name``, ``confidence`` the OCR's (0..1), ``px`` where it is printed."""

    text: str
    kind: str
    confidence: float
    px: tuple[float, float]
    boxes: tuple[TextBox, ...] = field(default=(), repr=False)


def _join_lines(items: list[tuple[TextBox, str, str]]) -> list[tuple[TextBox, str, str, tuple]]:
    """Name words printed on consecutive lines of one label ("CONSULT." over "RM.") are one
    name; numbers stand alone. ``items``: (box, kind, text) of one space, any order."""
    items = sorted(items, key=lambda t: (t[0].box_px[1], t[0].box_px[0]))
    out: list[list] = []
    for b, kind, text in items:
        if kind == "name" and out and out[-1][1] == "name" and b.angle_deg == 0:
            prev = out[-1][3][-1]
            h = max(prev.height_px, b.height_px)
            gap = b.box_px[1] - prev.box_px[3]
            overlap = min(prev.box_px[2], b.box_px[2]) - max(prev.box_px[0], b.box_px[0])
            if prev.angle_deg == 0 and -0.2 * h <= gap <= 0.8 * h and overlap > 0:
                out[-1][2] = out[-1][2] + " " + text
                out[-1][3].append(b)
                continue
        out.append([b, kind, text, [b]])
    return [(o[0], o[1], o[2], tuple(o[3])) for o in out]


def names_of_spaces(boxes: list[TextBox], labels: np.ndarray, rules: NameRules, *,
                    to_labels=None, doorways=()) -> tuple[dict[int, list[ReadName]],
                                                          dict[int, list[ReadName]]]:
    """``(space names, doorway names)``: ``{label: [ReadName, ...]}`` for the spaces of
    ``labels`` (int, 0 = no space) that hold a name the rules accept, numbers first then in
    reading order; ``{doorway index: [...]}`` for a name printed in no space but across a
    doorway (``doorways``: objects with ``centre_px`` in label pixels).

    A phrase belongs to the space under most of its box's pixels; a phrase over no space
    (the margin, a title block, a wall) names nothing. ``to_labels`` maps a point of the
    boxes' image to the label image's pixels (default: the same grid)."""
    to = to_labels or (lambda p: p)
    rows, cols = labels.shape
    per_space: dict[int, list] = {}
    per_door: dict[int, list] = {}
    for b in boxes:
        if b.confidence < rules.min_confidence:
            continue
        kt = classify(b.text, rules)
        if kt is None:
            continue
        (c0, r0), (c1, r1) = to(b.box_px[:2]), to(b.box_px[2:])
        ci0, ri0 = max(0, int(math.floor(c0))), max(0, int(math.floor(r0)))
        ci1, ri1 = min(cols, int(math.ceil(c1)) + 1), min(rows, int(math.ceil(r1)) + 1)
        if ci1 <= ci0 or ri1 <= ri0:
            continue
        under = labels[ri0:ri1, ci0:ci1].ravel()
        counts = np.bincount(under[under > 0]) if np.any(under > 0) else np.zeros(1, int)
        area = under.size
        lab = int(np.argmax(counts)) if counts.size > 1 else 0
        if lab and counts[lab] >= 0.3 * area:
            per_space.setdefault(lab, []).append((b, kt[0], kt[1]))
            continue
        if doorways:  # across a doorway: the nearest doorway centre inside the box, grown
            cx, cy = to(b.centre_px)
            reach = max(c1 - c0, r1 - r0)
            near = sorted((math.hypot(d.centre_px[0] - cx, d.centre_px[1] - cy), i)
                          for i, d in enumerate(doorways))
            if near and near[0][0] <= reach:
                per_door.setdefault(near[0][1], []).append((b, kt[0], kt[1]))

    def finish(groups: dict[int, list]) -> dict[int, list[ReadName]]:
        out = {}
        for k, items in groups.items():
            joined = _join_lines(items)
            names = [ReadName(text, kind, min(x.confidence for x in bs),
                              bs[0].centre_px, bs) for _b, kind, text, bs in joined]
            names.sort(key=lambda n: (n.kind != "number", n.px[1], n.px[0]))
            out[k] = names
        return out

    return finish(per_space), finish(per_door)
