"""Printed text on generated blueprints, with the truth of what each text is (docs/synth.md,
"Lettering"): room names and numbers in several OpenCV Hershey fonts, 8-60 px high, read
left to right (0 degrees), bottom to top (90) or top to bottom (270); and text that is no
name: a north arrow's "N", a scale, a title block, a dimension printed in a corridor.

``generate(..., lettering=True)`` renames the rooms (:func:`rename_rooms`: numbers such as
``104``, level numbers such as ``#L1-05``, words such as ``WAITING``), draws them with
:func:`draw_lettering` instead of the plain labels and records every text in
``truth["texts"]``: ``text``, ``kind`` (``number``, ``name`` or ``other``), ``room`` (the
room id it belongs to, None for other text), ``box_px`` ``[col0, row0, col1, row1]``,
``angle_deg``, ``font``, ``height_px``, ``fill`` (the grey of the tag a quarter of the
room names are printed on, else None). Pixels ``(col, row)``, origin top-left.
"""

from __future__ import annotations

import cv2
import numpy as np

from perception.synth.building import Building, Placement

FONTS = {
    "simplex": cv2.FONT_HERSHEY_SIMPLEX,
    "duplex": cv2.FONT_HERSHEY_DUPLEX,
    "complex": cv2.FONT_HERSHEY_COMPLEX,
    "triplex": cv2.FONT_HERSHEY_TRIPLEX,
    "simplex-italic": cv2.FONT_HERSHEY_SIMPLEX | cv2.FONT_ITALIC,
}
WORDS = ("KITCHEN", "WAITING", "RECEPTION", "OFFICE", "STORE", "LIBRARY", "ARCHIVE",
         "LOUNGE", "MEETING", "CONSULT. RM.", "Staff room", "Print room", "Laboratory",
         "Server room", "PANTRY", "Seminar", "Studio", "Clinic")
# Text that is never a name (rules/names.toml): printed outside the rooms or in a corridor.
OTHER = ("N", "SCALE 1:100", "FLOOR PLAN", "LEVEL 1", "3.60", "NOT TO SCALE")
# Capital height of a room's name, drawn uniformly, then shrunk until it fits its room.
MIN_PX, MAX_PX = 8, 60


def rename_rooms(b: Building, rng, level: str = "L1") -> None:
    """Give the rooms printed-looking names, a third each: plain numbers (``104``), level
    numbers (``#L1-05`` / ``L1-05``) and words (``WAITING``; a repeated word gets a number:
    ``MEETING 2``). Names are unique within the plan."""
    used: set[str] = set()
    words = list(WORDS)
    rng.shuffle(words)
    for i, r in enumerate(b.rooms):
        pick = int(rng.integers(0, 3))
        if pick == 0:
            name = f"{100 + i + 1}"
        elif pick == 1:
            name = f"{'#' if rng.random() < 0.5 else ''}{level}-{i + 1:02d}"
        else:
            w = words[i % len(words)]
            name = w if w not in used else f"{w} {i + 1}"
        used.add(name)
        r.name = name


def _text_size(text: str, font: int, height_px: float) -> tuple[float, int, int, int, int]:
    """(scale, thickness, width, height, baseline) putting capitals ``height_px`` high."""
    (_, h1), _ = cv2.getTextSize("H", font, 1.0, 1)
    scale = height_px / h1
    thick = max(1, int(round(height_px / 12)))
    (w, h), base = cv2.getTextSize(text, font, scale, thick)
    return scale, thick, w, h, base


def _patch(text: str, font: int, height_px: float, ink: int, paper: int) -> np.ndarray:
    """The text alone on paper, tight (a pixel of margin), horizontal."""
    scale, thick, w, h, base = _text_size(text, font, height_px)
    pad = thick + 1
    img = np.full((h + base + 2 * pad, w + 2 * pad), paper, np.uint8)
    cv2.putText(img, text, (pad, pad + h), font, scale, ink, thick, cv2.LINE_AA)
    return img


def _rotate(patch: np.ndarray, angle: int) -> np.ndarray:
    if angle == 90:  # reads bottom to top
        return cv2.rotate(patch, cv2.ROTATE_90_COUNTERCLOCKWISE)
    if angle == 270:  # reads top to bottom
        return cv2.rotate(patch, cv2.ROTATE_90_CLOCKWISE)
    return patch


def _inside(poly: np.ndarray, box: tuple[int, int, int, int], margin: float) -> bool:
    c0, r0, c1, r1 = box
    for p in ((c0, r0), (c1, r0), (c0, r1), (c1, r1)):
        if cv2.pointPolygonTest(poly, (float(p[0]), float(p[1])), True) < margin:
            return False
    return True


def _blank(img: np.ndarray, box, paper: int, margin: int = 2) -> bool:
    """Nothing drawn yet under ``box`` (grown by ``margin``): a label printed over a door
    swing is one glyph with it, which no reader separates."""
    c0, r0 = max(0, int(box[0]) - margin), max(0, int(box[1]) - margin)
    c1, r1 = int(np.ceil(box[2])) + margin, int(np.ceil(box[3])) + margin
    sub = img[r0:r1, c0:c1]
    return sub.size > 0 and int(sub.min()) >= paper


def _paste(img: np.ndarray, patch: np.ndarray, centre) -> tuple[int, int, int, int] | None:
    """Print ``patch`` (dark on paper) centred at ``centre``; its box, None when outside."""
    ph, pw = patch.shape
    c0 = int(round(centre[0] - pw / 2))
    r0 = int(round(centre[1] - ph / 2))
    if c0 < 0 or r0 < 0 or c0 + pw > img.shape[1] or r0 + ph > img.shape[0]:
        return None
    sub = img[r0:r0 + ph, c0:c0 + pw]
    np.minimum(sub, patch, out=sub)
    return c0, r0, c0 + pw, r0 + ph


def _ink_box(patch: np.ndarray, at: tuple[int, int, int, int], paper: int) -> list[int]:
    rows, cols = np.nonzero(patch < paper)
    return [at[0] + int(cols.min()), at[1] + int(rows.min()),
            at[0] + int(cols.max()) + 1, at[1] + int(rows.max()) + 1]


def draw_lettering(img: np.ndarray, b: Building, pl: Placement, rng, ink: int,
                   paper: int = 255) -> list[dict]:
    """Print every room's name in its room and the texts that are no name around the
    building; returns the truth records (module doc). A room with no space for its name
    at 8 px clear of walls and door swings gets none (and no record)."""
    out: list[dict] = []
    fonts = list(FONTS)
    for r in b.rooms:
        poly = np.asarray(pl.pxs(r.polygon), np.float32).reshape(-1, 1, 2)
        centre = pl.px(r.label)
        font_name = fonts[int(rng.integers(0, len(fonts)))]
        font = FONTS[font_name]
        angle = int(rng.choice([0, 0, 0, 0, 90, 270]))
        # a quarter of the labels on a grey tag (a fill 200-235 around the text)
        fill = int(rng.integers(200, 236)) if rng.random() < 0.25 else None
        h = float(rng.uniform(MIN_PX, MAX_PX))
        while True:  # shrink until it fits in its room with a little paper around
            patch = _rotate(_patch(r.name, font, h, ink, paper), angle)
            ph, pw = patch.shape
            box = (centre[0] - pw / 2, centre[1] - ph / 2, centre[0] + pw / 2, centre[1] + ph / 2)
            if _inside(poly, box, 0.2 * h + 2) and _blank(img, box, paper) or h <= MIN_PX:
                break
            h = max(MIN_PX, h * 0.85)
        if not (_inside(poly, box, 2) and _blank(img, box, paper)):
            continue  # no room for it clear of the walls and door swings: printed nowhere
        if fill is not None:
            pad = int(round(0.3 * h)) + 2
            c0, r0 = int(box[0]) - pad, int(box[1]) - pad
            c1, r1 = int(np.ceil(box[2])) + pad, int(np.ceil(box[3])) + pad
            if _inside(poly, (c0, r0, c1, r1), 1) and _blank(img, (c0, r0, c1, r1), paper):
                img[r0:r1, c0:c1] = fill
            else:
                fill = None
        at = _paste(img, patch, centre)
        if at is None:
            continue
        kind = "name" if any(ch.isalpha() for ch in r.name.replace("L1", "")) else "number"
        out.append(dict(text=r.name, kind=kind, room=r.id, box_px=_ink_box(patch, at, paper),
                        angle_deg=angle, font=font_name, height_px=round(h, 1), fill=fill))
    out += _other_text(img, b, pl, rng, ink, paper)
    return out


def _other_text(img, b: Building, pl: Placement, rng, ink: int, paper: int) -> list[dict]:
    """A north arrow's N and a title block on the paper around the building, and a
    dimension in the middle of the first corridor."""
    rows, cols = img.shape
    out = []
    h = float(np.clip(0.5 / pl.m_per_px, MIN_PX, 40))
    spots = [("N", (cols - 3 * h, 2 * h)), ("SCALE 1:100", (cols / 2, rows - 1.6 * h)),
             ("FLOOR PLAN", (cols / 4, rows - 1.6 * h)),
             ("LEVEL 1", (3 * cols / 4, rows - 1.6 * h))]
    if b.corridors:
        c = b.corridors[0]
        a, e = c.segment(0)
        spots.append(("3.60", pl.px(((a[0] + e[0]) / 2, (a[1] + e[1]) / 2))))
    for text, centre in spots:
        hh = h if text != "3.60" else float(np.clip(0.3 / pl.m_per_px, MIN_PX, 30))
        patch = _patch(text, FONTS["simplex"], hh, ink, paper)
        ph, pw = patch.shape
        c0, r0 = int(round(centre[0] - pw / 2)), int(round(centre[1] - ph / 2))
        region = img[max(0, r0):r0 + ph, max(0, c0):c0 + pw]
        if region.shape != patch.shape or (text != "3.60" and region.min() < paper):
            continue  # off the image, or it would print over the drawing
        at = _paste(img, patch, centre)
        if at is not None:
            out.append(dict(text=text, kind="other", room=None,
                            box_px=_ink_box(patch, at, paper), angle_deg=0, font="simplex",
                            height_px=round(hh, 1), fill=None))
    return out
