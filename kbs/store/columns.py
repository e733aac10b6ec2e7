"""How values are written into the knowledge base's columns, and read back.

Lists (polylines, node sequences, tags, matched facts) are stored as compact JSON text
(UTF-8, not ASCII-escaped); points as JSON ``[[a, b], ...]`` of floats, in whatever unit the
column says (``*_px`` pixels ``(col, row)``, ``*_m`` map metres ``(x, y)``); times as UTC
ISO 8601 to the microsecond. Pure functions, standard library only.
"""

from __future__ import annotations

import datetime as _dt
import json
from collections.abc import Iterable
from typing import Any


def json_text(obj: Any) -> str:
    """``obj`` as compact JSON text (no blanks, non-ASCII kept as it is)."""
    return json.dumps(obj, separators=(",", ":"), ensure_ascii=False)


def utc_now() -> str:
    """The current UTC time, ISO 8601 with microseconds (a build's ``built_at``)."""
    return _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="microseconds")


def point_list(seq: Iterable) -> list[list[float]]:
    """Points ``(a, b)`` as a JSON-ready list of float pairs."""
    return [[float(p[0]), float(p[1])] for p in seq]


def points_of(text: str) -> tuple[tuple[float, float], ...]:
    """The points of JSON text written from :func:`point_list`, as float tuples."""
    return tuple((float(a), float(b)) for a, b in json.loads(text))


def id_norm(text: str) -> str:
    """How ids are matched (the ``norm`` of an id in ``place_names``): as written, case and
    surrounding blanks aside."""
    return str(text).strip().casefold()


def sqlite_text(value: str | None) -> str | None:
    """Text SQLite can store: a file name that is not UTF-8 (Python keeps its bytes as
    surrogates) with those bytes written as ``\\xNN``."""
    if value is None:
        return None
    return value.encode("utf-8", "surrogateescape").decode("utf-8", "backslashreplace")
