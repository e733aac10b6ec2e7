"""Forgiving place names: the one normal form that storage indexes and questions look up.

``normalize("#L2-12")``, ``normalize("l2 12")`` and ``normalize("L2–12.")`` are all
``"l 2 12"``; ``normalize("Room 05")`` and ``normalize("room 5")`` are ``"5"``. The rules,
in order: Unicode NFKC and case folding (so ``Küche`` matches ``KÜCHE``), accents
dropped (``cafe`` matches ``Café``; letters of other scripts stay as they are), every run of
characters that are neither letters nor digits becomes a space, letters and digits are
split apart (``room12`` -> ``room 12``), leading zeros of numbers dropped, and leading
filler words (``the``, ``room``, ``rm``, ``no``, ``number``) removed unless nothing would
be left. Changing these rules changes stored ``place_names.norm`` values: it needs a
migration that recomputes them. Standard library only.
"""

from __future__ import annotations

import re
import unicodedata

# Words a person puts in front of a name without it being part of the name.
FILLER = frozenset({"the", "a", "an", "room", "rm", "no", "nr", "number", "num"})

_SPLIT = re.compile(r"\d+|[^\W\d_]+")


def tokens(text: str) -> tuple[str, ...]:
    """The name's words: letters runs and numbers (without leading zeros), casefolded."""
    folded = unicodedata.normalize("NFKC", str(text)).casefold()
    if not folded.isascii():  # strip combining accents, keep the base letters
        folded = unicodedata.normalize("NFKC", "".join(
            ch for ch in unicodedata.normalize("NFKD", folded)
            if not unicodedata.combining(ch)))
    out = []
    for tok in _SPLIT.findall(folded):
        out.append(str(int(tok)) if tok.isdigit() and tok.isascii() else tok)
    return tuple(out)


def normalize(text: str) -> str:
    """The normal form under which a name is stored and looked up (see module doc). A name
    without a letter or digit (``"_%_"``) is its own normal form, case-folded."""
    toks = list(tokens(text))
    if not toks:
        return " ".join(str(text).split()).casefold()
    while len(toks) > 1 and toks[0] in FILLER:
        toks.pop(0)
    return " ".join(toks)
