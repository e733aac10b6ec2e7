"""Text printed on a plan: read it (OCR), take it out of the drawing, turn it into names.

* :func:`read_text` finds the lines of glyphs on a grey image and reads them with Tesseract
  (Debian's ``tesseract-ocr``, run as a program: its English model ships inside the package,
  nothing is fetched at run time), left to right or turned a quarter either way, as phrases
  (:class:`TextBox`).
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

import bisect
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

# A run of Tesseract on one image may take this long before it is given up (seconds).
TIMEOUT_S = 120.0


class OcrUnavailable(RuntimeError):
    """No OCR engine on this machine (``tesseract`` not on PATH)."""


@dataclass(frozen=True)
class TextBox:
    """One phrase read off the plan. ``confidence`` in 0..1 (the lowest of its words);
    ``box_px`` ``(col0, row0, col1, row1)``; ``angle_deg`` 0 (left to right), 90 (bottom
    to top) or 270 (top to bottom); ``height_px`` the glyphs' height (across the reading
    direction)."""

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


# ----------------------------------------------------------------------------- finding lines

# Glyphs are the dark connected components at most this tall and wide (pixels): printed
# labels are 8-60 px high; walls, joined into one network, are far larger.
MAX_GLYPH_PX = 80
# Two glyphs are of one line when the gap between them is at most this many glyph heights.
GAP = 0.9
# Each line is scaled to this height on the sheet Tesseract reads (it reads 20-40 px best:
# 61/65 generated room names right at 24 px, 62/65 at 32 and 48; docs/benchmarks.md).
LINE_PX = 32
SHEET_GAP_PX = 24


def _glyphs(gray: np.ndarray) -> np.ndarray:
    """``(n, 4)`` int boxes ``(col0, row0, col1, row1)`` of the glyph-sized dark components."""
    thr, ink = cv2.threshold(gray, 0, 1, cv2.THRESH_BINARY_INV | cv2.THRESH_OTSU)
    n, _, stats, _ = cv2.connectedComponentsWithStats(ink, connectivity=8)
    st = stats[1:]
    keep = (st[:, 2] <= MAX_GLYPH_PX) & (st[:, 3] <= MAX_GLYPH_PX) & (st[:, 4] >= 2)
    st = st[keep]
    return np.stack([st[:, 0], st[:, 1], st[:, 0] + st[:, 2], st[:, 1] + st[:, 3]], 1)


def _group(boxes: np.ndarray, axis: int) -> list[list[int]]:
    """Glyphs joined into lines along ``axis`` (0: left to right, 1: top to bottom): a
    glyph joins its neighbour when the gap is under ``GAP`` heights (height across the
    line) and it lies mostly within the neighbour's band, or is punctuation inside it."""
    n = len(boxes)
    parent = list(range(n))

    def find(x: int) -> int:
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    a0, a1 = (0, 2) if axis == 0 else (1, 3)  # along the line
    b0, b1 = (1, 3) if axis == 0 else (0, 2)  # across it
    order = np.argsort(boxes[:, a0], kind="stable")
    across = boxes[:, b1] - boxes[:, b0]
    for ii, i in enumerate(order):
        hi = across[i]
        for j in order[ii + 1:]:
            gap = boxes[j, a0] - boxes[i, a1]
            h = max(hi, across[j])
            if gap > GAP * h:
                break
            lo, up = max(boxes[i, b0], boxes[j, b0]), min(boxes[i, b1], boxes[j, b1])
            small = min(hi, across[j])
            if up - lo < 0.5 * small or max(hi, across[j]) > 3 * small and small > 0.4 * h:
                continue
            parent[find(int(j))] = find(int(i))
    groups: dict[int, list[int]] = {}
    for i in range(n):
        groups.setdefault(find(i), []).append(i)
    return list(groups.values())


def _lines(gray: np.ndarray) -> list[tuple[tuple[int, int, int, int], bool]]:
    """Candidate text lines: ``(box, vertical)``. A glyph in a vertical run of two or more
    that stands alone across it is read as vertical text."""
    g = _glyphs(gray)
    if len(g) == 0:
        return []
    horiz = _group(g, 0)
    vert = _group(g, 1)
    h_size = {i: len(grp) for grp in horiz for i in grp}
    out = []
    used = set()
    for grp in vert:
        # a glyph of a horizontal line of three or more is no part of a vertical one; an
        # i's dot or a colon stands beside its glyph in turned text: most, not all, of a
        # vertical line's glyphs stand alone across it
        grp = [i for i in grp if h_size[i] <= 2]
        if len(grp) >= 2 and sum(h_size[i] == 1 for i in grp) >= 0.6 * len(grp):
            b = g[grp]
            w, h = b[:, 2].max() - b[:, 0].min(), b[:, 3].max() - b[:, 1].min()
            if h > w:
                out.append(((int(b[:, 0].min()), int(b[:, 1].min()), int(b[:, 2].max()),
                             int(b[:, 3].max())), True))
                used.update(grp)
    for grp in horiz:
        if used.intersection(grp):
            continue
        b = g[grp]
        out.append(((int(b[:, 0].min()), int(b[:, 1].min()), int(b[:, 2].max()),
                     int(b[:, 3].max())), False))
    return out


def _sheet(gray: np.ndarray, lines) -> tuple[np.ndarray, list[tuple[int, int, int, float, tuple]]]:
    """All candidate lines on one sheet, one under the other, each scaled to ``LINE_PX``
    high (vertical ones turned both ways): ``(sheet, [(row0, row1, angle, scale, box)])``."""
    rows, cols = gray.shape
    crops, bands = [], []
    y = SHEET_GAP_PX
    for box, vertical in lines:
        c0, r0, c1, r1 = box
        pad = max(2, int(0.15 * ((c1 - c0) if vertical else (r1 - r0))))
        crop = gray[max(0, r0 - pad):min(rows, r1 + pad), max(0, c0 - pad):min(cols, c1 + pad)]
        turns = [(90, cv2.ROTATE_90_CLOCKWISE), (270, cv2.ROTATE_90_COUNTERCLOCKWISE)] \
            if vertical else [(0, None)]
        for angle, rot in turns:
            c = cv2.rotate(crop, rot) if rot is not None else crop
            f = LINE_PX / max(c.shape[0], 1)
            c = cv2.resize(c, None, fx=f, fy=f,
                           interpolation=cv2.INTER_AREA if f < 1 else cv2.INTER_CUBIC)
            if c.shape[1] > 4000:  # a line longer than any label: not text
                continue
            crops.append((y, c))
            bands.append((y, y + c.shape[0], angle, f, box))
            y += c.shape[0] + SHEET_GAP_PX
    if not crops:
        return np.zeros((0, 0), np.uint8), []
    width = max(c.shape[1] for _, c in crops) + 2 * SHEET_GAP_PX
    sheet = np.full((y, width), 255, np.uint8)
    for yy, c in crops:
        sheet[yy:yy + c.shape[0], SHEET_GAP_PX:SHEET_GAP_PX + c.shape[1]] = c
    return sheet, bands


def _tesseract_tsv(gray: np.ndarray, exe: str, timeout_s: float, psm: int = 6) -> str:
    ok, png = cv2.imencode(".png", gray)
    if not ok:  # pragma: no cover - OpenCV encodes any uint8 image
        raise OcrUnavailable("could not encode the image for OCR")
    # one thread: the machine's cores are better spent on two plans than on one
    env = dict(os.environ, OMP_THREAD_LIMIT="1")
    try:
        res = subprocess.run([exe, "stdin", "stdout", "--psm", str(psm), "-l", "eng", "tsv"],
                             input=png.tobytes(), capture_output=True, timeout=timeout_s,
                             env=env, check=False)
    except (OSError, subprocess.TimeoutExpired) as e:
        raise OcrUnavailable(f"tesseract did not run: {e}") from None
    if res.returncode != 0:
        msg = res.stderr.decode("utf-8", "replace").strip().splitlines()
        raise OcrUnavailable(f"tesseract failed: {msg[-1] if msg else res.returncode}")
    return res.stdout.decode("utf-8", "replace")


def _words(tsv: str) -> list[tuple[int, int, int, int, float, str]]:
    """``(left, top, right, bottom, confidence 0..1, text)`` of every word of a TSV."""
    out = []
    for row in tsv.splitlines()[1:]:
        p = row.split("\t")
        if len(p) < 12 or not p[11].strip():
            continue
        try:
            conf = float(p[10])
            left, top, w, h = (int(x) for x in p[6:10])
        except ValueError:
            continue
        if conf >= 0:
            out.append((left, top, left + w, top + h, conf / 100.0, p[11].strip()))
    return out


# Rows of one sheet Tesseract reads at a time (its images stay well under 32767 px).
SHEET_ROWS = 12000


def read_text(gray: np.ndarray, *, timeout_s: float = TIMEOUT_S,
              max_lines: int = 2000) -> list[TextBox]:
    """Every phrase printed on ``gray`` (uint8 or colour, rows x cols) that Tesseract
    reads, left to right or turned a quarter either way.

    Glyph-sized dark components are joined into candidate lines (:func:`_lines`), each
    line is scaled to ``LINE_PX`` high onto a sheet (a vertical one turned both ways, the
    better reading kept) and the sheet is read in one run of Tesseract: reading the plan
    as a page instead missed most labels among walls and door swings (docs/benchmarks.md).
    Raises :class:`OcrUnavailable` when there is no engine."""
    exe = engine()
    if exe is None:
        raise OcrUnavailable("no OCR engine: install Debian's tesseract-ocr (`make ocr`)")
    if gray.ndim == 3:
        gray = cv2.cvtColor(gray, cv2.COLOR_BGR2GRAY)
    if gray.dtype != np.uint8:
        gray = cv2.normalize(gray, None, 0, 255, cv2.NORM_MINMAX).astype(np.uint8)
    lines = _lines(gray)[:max_lines]
    best: dict[tuple, TextBox] = {}
    i = 0
    while i < len(lines):
        chunk, rows = [], 0
        while i < len(lines) and rows < SHEET_ROWS:
            chunk.append(lines[i])
            rows += 2 * (LINE_PX + SHEET_GAP_PX)
            i += 1
        sheet, bands = _sheet(gray, chunk)
        if not bands:
            continue
        starts = [b[0] for b in bands]
        per: dict[int, list] = {}
        for w in _words(_tesseract_tsv(sheet, exe, timeout_s)):
            k = bisect.bisect_right(starts, (w[1] + w[3]) / 2) - 1
            if 0 <= k < len(bands) and (w[1] + w[3]) / 2 < bands[k][1] + SHEET_GAP_PX / 2:
                per.setdefault(k, []).append(w)
        for k, ws in per.items():
            ws.sort()
            text = " ".join(w[5] for w in ws)
            conf = min(w[4] for w in ws)
            _, _, angle, _, box = bands[k]
            tb = TextBox(text, conf, tuple(float(v) for v in box), angle)
            old = best.get(box)
            if old is None or tb.confidence > old.confidence:
                best[box] = tb
    return sorted(best.values(), key=lambda b: (b.box_px[1], b.box_px[0]))


def erase_text(gray: np.ndarray, boxes: list[TextBox], *, min_confidence: float = 0.5,
               max_height_px: float = 80.0) -> np.ndarray:
    """A copy of ``gray`` with the glyphs of ``boxes`` painted in the paper's colour: in
    each box (grown by a fifth of its height), every dark connected component that does not
    reach the grown box's border. Walls a label is printed across run on beyond its box,
    so they stay. Boxes less confident than ``min_confidence``, taller than
    ``max_height_px``, of fewer than two letters or digits, or of two read with less than
    0.85 confidence (a misread drawing: a door swing read "D" or "is", a stair "|") are
    left alone."""
    out = gray.copy()
    rows, cols = gray.shape[:2]
    for b in boxes:
        if b.confidence < min_confidence or b.height_px > max_height_px:
            continue
        # a door swing read as "D", "is" or a stair as "|", "=": a glyph or two is no
        # evidence of text, and the swing is evidence of a door (perception.freespace)
        alnum = sum(ch.isalnum() for ch in b.text)
        if alnum < 2 or (alnum == 2 and b.confidence < 0.85):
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
    min_chars: int = 2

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
                   min_letters=int(n.get("min_letters", d.min_letters)),
                   min_chars=int(n.get("min_chars", d.min_chars)))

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
    anything else: one of fewer than ``min_chars`` letters and digits, a ``never`` text
    ("N"), a phrase holding a ``never_words`` word ("SCALE"), a ``never_patterns`` phrase
    (a dimension), a name of fewer than ``min_letters`` letters not in ``short_names``, or
    a text no pattern fits."""
    numbers, names, never_rx, never, never_words, short = rules._compiled
    t = " ".join(text.split()).strip(rules.strip)
    if not t:
        return None
    words = re.findall(r"[^\W_]+", t.casefold())
    if sum(len(w) for w in words) < rules.min_chars:
        return None
    if t.casefold() in never or any(w in never_words for w in words):
        return None
    if t.casefold() in short:
        return "name", t
    if any(rx.fullmatch(t) for rx in never_rx):
        return None
    if any(ch.isdigit() for ch in t):
        for cand in dict.fromkeys((_digits_fixed(t), t)):  # undone confusions first
            if any(rx.fullmatch(cand) for rx in numbers) and \
                    not any(rx.fullmatch(cand) for rx in never_rx):
                return "number", cand
    letters = sum(ch.isalpha() for ch in t)
    if letters >= rules.min_letters and any(rx.fullmatch(t) for rx in names):
        return "name", t
    return None


_LOOKALIKE = str.maketrans({"i": "1", "I": "1", "l": "1", "|": "1", "!": "1", "o": "0",
                            "O": "0"})


def _digits_fixed(text: str) -> str:
    """OCR's usual confusions undone in words holding a digit: after a word's first letter,
    ``i l I | !`` are ``1`` and ``o O`` are ``0`` ("Li-10" -> "L1-10", "1O4" -> "104")."""
    out = []
    for w in text.split(" "):
        if any(ch.isdigit() for ch in w):
            head = 2 if w[:1] == "#" else 1
            w = w[:head] + w[head:].translate(_LOOKALIKE) if w[:head].strip("#").isalpha() \
                else w.translate(_LOOKALIKE)
        out.append(w)
    return " ".join(out)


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
    reading order; ``{doorway index: [...]}`` for a name printed across a doorway: over
    both spaces it joins, centred on it (``doorways``: objects with ``centre_px`` and
    ``spaces`` in label pixels and labels).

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
        if doorways:
            # printed across a doorway (over both spaces it joins, its middle within half
            # the box's height of the doorway's centre): the door's name
            cx, cy = to(b.centre_px)
            near = min(((math.hypot(d.centre_px[0] - cx, d.centre_px[1] - cy), i)
                        for i, d in enumerate(doorways)), default=None)
            if near is not None:
                d = doorways[near[1]]
                # a room number names its room unless the doorway splits it about evenly
                # (rooms are numbered, doors seldom: "#L2-10" beside the suite's own door)
                share = 0.3 if kt[0] == "number" else 0.1
                both = all(int(k) < counts.size and counts[int(k)] >= share * area
                           for k in d.spaces)
                if both and near[0] <= 0.5 * max(r1 - r0, c1 - c0, 1):
                    per_door.setdefault(near[1], []).append((b, kt[0], kt[1]))
                    continue
        lab = int(np.argmax(counts)) if counts.size > 1 else 0
        if lab and counts[lab] >= 0.3 * area:
            per_space.setdefault(lab, []).append((b, kt[0], kt[1]))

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
