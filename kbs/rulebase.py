"""The rule base: TOML files in ``rules/`` that a domain expert edits, loaded and checked.

A rule file is data. cogmap reads numbers, words and tags from it and never executes
anything in it; the engine's rules (``kbs/engine.py``) take their parameters from here.
Five files make a rule base (``docs/rules.md``):

* ``routing.toml``    k shortest paths, length tolerance, turning threshold, preference
* ``directions.toml`` angle bands -> direction words; how steps are worded
* ``doors.toml``      where the last corridor starts; the arrival sentence
* ``policies.toml``   forbid / penalise / one-way by tag, per profile
* ``profiles.toml``   who walks: minimum clear width (metres)
* ``names.toml``      which texts printed on a plan are room names (read at build time;
  optional: a rule directory without it uses the packaged one)
* ``expert.toml``     rules an expert adds: forbid, penalise, prefer, say, rename
  (``kbs/rule_kinds.py``; optional like names.toml)

:func:`load_rules` returns a :class:`RuleBase` or raises :class:`kbs.errors.RuleError` with
every problem as ``(file, line, message)``; :func:`check_rules` returns that list.
``RuleBase.hash`` is the sha256 of the canonical parsed content (comments and layout do not
change it) and of the deriving code (:func:`derivation_code`), recorded with every derived
answer. Units: angles in degrees, lengths and widths
in metres.
"""

from __future__ import annotations

import difflib
import hashlib
import json
import math
import os
import re
import stat
import string
import tomllib
from dataclasses import dataclass, field, fields, replace
from functools import cached_property, lru_cache
from pathlib import Path
from typing import Any

from kbs.errors import RuleError

ENV_VAR = "COGMAP_RULES"
FILES = ("routing.toml", "directions.toml", "doors.toml", "policies.toml", "profiles.toml",
         "names.toml", "expert.toml")
# Files a rule directory may leave out (the packaged one is read instead): names.toml and
# expert.toml came after `cogmap rules init` had made rule directories without them.
OPTIONAL_FILES = ("names.toml", "expert.toml")
# What routes are derived with: the hash recorded with every route covers these only, so
# editing names.toml (read by `cogmap build`) leaves the stored routes current.
ROUTE_FILES = tuple(f for f in FILES if f != "names.toml")

Problem = tuple[str, "int | None", str]


# --------------------------------------------------------------------------- typed rules

@dataclass(frozen=True)
class Band:
    """One direction band: |angle| in [min_deg, max_deg) (``closed_top``: up to 180 included)."""

    name: str
    min_deg: float
    max_deg: float
    right: str
    left: str
    merge: bool
    source: str
    closed_top: bool = False
    renamed_by: str = ""     # expert.toml rename rule (file:line) that gave its words

    def interval(self) -> str:
        return f"[{self.min_deg:g}, {self.max_deg:g}{']' if self.closed_top else ')'}"

    def contains(self, angle_deg: float) -> bool:
        a = abs(angle_deg)
        return self.min_deg <= a < self.max_deg or (self.closed_top and a == self.max_deg)

    def word(self, angle_deg: float) -> str:
        return self.left if angle_deg < 0 else self.right


@dataclass(frozen=True)
class Policy:
    """Forbid, penalise or make one-way the edges (or doors) carrying ``tag``."""

    name: str
    applies_to: str          # "edge" | "door"
    action: str              # "forbid" | "penalise" | "one_way"
    source: str
    tag: str | None = None
    penalty_factor: float = 1.0
    penalty_m: float = 0.0
    direction: str = "forward"
    profiles: tuple[str, ...] = ()
    except_profiles: tuple[str, ...] = ()
    where: tuple[tuple[str, Any], ...] = ()

    def for_profile(self, profile: str) -> bool:
        if self.profiles and profile not in self.profiles:
            return False
        return profile not in self.except_profiles


@dataclass(frozen=True)
class Profile:
    name: str
    min_clear_width_m: float
    description: str
    source: str


@dataclass(frozen=True)
class RuleBase:
    """A loaded, checked rule base. ``files`` maps file name -> path; ``hash`` is sha256 hex."""

    dir: Path
    files: dict[str, Path]
    data: dict[str, dict]
    hash: str
    lines: dict[tuple[str, str], int] = field(repr=False, default_factory=dict)
    default: bool = False

    # --- where things are written
    def display(self, file: str) -> str:
        """How a rule file is named in traces: ``rules/<file>`` for the packaged defaults."""
        return f"rules/{file}" if self.default else str(self.dir / file)

    def line(self, file: str, key: str) -> int | None:
        return self.lines.get((file, key))

    def source(self, file: str, key: str) -> str:
        ln = self.line(file, key)
        return f"{self.display(file)}:{ln}" if ln else self.display(file)

    # --- routing
    @property
    def k(self) -> int:
        return int(self.data["routing.toml"]["routing"]["k"])

    @property
    def tolerance(self) -> float:
        return float(self.data["routing.toml"]["routing"]["tolerance"])

    @property
    def turning_threshold_deg(self) -> float:
        return float(self.data["routing.toml"]["routing"]["turning_threshold_deg"])

    @property
    def merge_within_m(self) -> float:
        return float(self.data["routing.toml"]["routing"].get("merge_within_m", 0.0))

    @property
    def prefer(self) -> str:
        return self.data["routing.toml"]["routing"]["prefer"]

    # --- directions
    @cached_property
    def bands(self) -> tuple[Band, ...]:
        out = []
        raw = sorted(enumerate(self.data["directions.toml"]["band"]), key=lambda t: t[1]["min_deg"])
        for j, (i, b) in enumerate(raw):
            out.append(Band(
                name=b.get("name", f"band {i + 1}"), min_deg=float(b["min_deg"]),
                max_deg=float(b["max_deg"]), right=b.get("right", b.get("word")),
                left=b.get("left", b.get("word")), merge=bool(b.get("merge", False)),
                source=self.source("directions.toml", f"band[{i}]"),
                closed_top=(j == len(raw) - 1)))
        # expert.toml `rename` rules give a band other words (in the order written)
        for r in self.expert_rules:
            if r.kind == "rename" and r.band:
                out = [replace(b, right=r.right or b.right, left=r.left or b.left,
                               renamed_by=r.source) if b.name == r.band else b for b in out]
        return tuple(out)

    # --- rules an expert adds (expert.toml)
    @cached_property
    def expert_rules(self) -> tuple:
        """The rules of expert.toml (:class:`kbs.rule_kinds.ExpertRule`), in file order."""
        from kbs.rule_kinds import parse
        return parse(self.data.get("expert.toml", {}),
                     lambda i: self.source("expert.toml", f"rule[{i}]"))

    def place_word(self, word: str) -> str:
        """The word for a place kind in landmark texts (expert.toml `rename` place_kind)."""
        for r in self.expert_rules:
            if r.kind == "rename" and r.place_kind == word:
                word = r.word
        return word

    def band_for(self, angle_deg: float) -> Band:
        for b in self.bands:
            if b.contains(angle_deg):
                return b
        raise ValueError(f"no band for {angle_deg}")  # impossible after check_rules

    def text(self, key: str) -> str:
        text = self.data["directions.toml"]["text"]
        if key in text:
            return text[key]
        if key in ("leave_walk", "leave_turn") and "leave" in text:
            # a rule base from before these keys: its own leave, joined as it then was
            return text["leave"] + (" and go {distance} m" if key == "leave_walk" else ", {turn}")
        return TEXT_DEFAULTS[key]

    @property
    def vertical(self) -> dict[str, float]:
        """Costs of changing level (``[vertical]`` of routing.toml), metres-equivalent."""
        v = self.data["routing.toml"].get("vertical", {})
        return {k: float(v.get(k, d)) for k, d in VERTICAL_DEFAULTS.items()}

    def decision(self, key: str) -> float:
        """A value of directions.toml ``[decisions]`` (metres or corridor widths), its
        default (:data:`DECISION_DEFAULTS`) when the file predates the table."""
        got = self.data["directions.toml"].get("decisions", {}).get(key)
        return float(DECISION_DEFAULTS[key] if got is None else got)

    @property
    def landmarks(self) -> tuple[tuple[str, ...], float]:
        """(kinds, within_m) of directions.toml ``[landmarks]`` (defaults when absent)."""
        lm = self.data["directions.toml"].get("landmarks", {})
        return (tuple(lm.get("kinds", LANDMARK_DEFAULTS["kinds"])),
                float(lm.get("within_m", LANDMARK_DEFAULTS["within_m"])))

    @property
    def landmark_not_tags(self) -> tuple[str, ...]:
        """Tags of named places that are no landmark (``[landmarks] not_tags``): places for
        robots (a charger, a parking spot), not a sight a person knows."""
        lm = self.data["directions.toml"].get("landmarks", {})
        return tuple(lm.get("not_tags", LANDMARK_DEFAULTS["not_tags"]))

    @property
    def landmark_names(self) -> tuple[bool, float]:
        """``(unique, min_ocr_confidence)`` of ``[landmarks]``: which room names a person can
        use as a landmark (one no other space of the plan is called by; one read by OCR at
        least this confident). Defaults (:data:`LANDMARK_DEFAULTS`) when absent."""
        lm = self.data["directions.toml"].get("landmarks", {})
        return (bool(lm.get("unique", LANDMARK_DEFAULTS["unique"])),
                float(lm.get("min_ocr_confidence", LANDMARK_DEFAULTS["min_ocr_confidence"])))

    def decision_source(self, key: str) -> str:
        if "decisions" in self.data["directions.toml"]:
            return self.source("directions.toml", f"decisions.{key}")
        return f"{self.display('directions.toml')} (default {key} = {DECISION_DEFAULTS[key]:g})"

    # --- doors
    @property
    def doors(self) -> dict[str, Any]:
        return self.data["doors.toml"]["doors"]

    @property
    def widest_door_m(self) -> float:
        """The widest door (m): a drawing's outer-wall openings up to this wide are
        entrances, closed to tell the building's inside from the outside (default 2.0)."""
        return float(self.doors.get("widest_door_m", 2.0))

    @property
    def door_ahead(self) -> tuple[float, float, float]:
        """``(ahead_deg, ahead_back_m, ahead_offset_m)``: the target door is "the door
        ahead" when its wall faces the walker within ``ahead_deg`` degrees of head-on, the
        walker's heading taken from the route ``ahead_back_m`` metres before the door, and
        its centre lies within ``ahead_offset_m`` of the walker's line (docs/angles.md)."""
        d = self.doors
        return tuple(float(d.get(k, AHEAD_DEFAULTS[k]))
                     for k in ("ahead_deg", "ahead_back_m", "ahead_offset_m"))

    # --- policies and profiles
    @cached_property
    def policies(self) -> tuple[Policy, ...]:
        out = []
        for i, p in enumerate(self.data["policies.toml"].get("policy", [])):
            out.append(Policy(
                name=p["name"], applies_to=p["applies_to"], action=p["action"],
                source=self.source("policies.toml", f"policy[{i}]"), tag=p.get("tag"),
                penalty_factor=float(p.get("penalty_factor", 1.0)),
                penalty_m=float(p.get("penalty_m", 0.0)), direction=p.get("direction", "forward"),
                profiles=tuple(p.get("profiles", ())),
                except_profiles=tuple(p.get("except_profiles", ())),
                where=tuple(sorted(p.get("where", {}).items()))))
        return tuple(out)

    @cached_property
    def profiles(self) -> dict[str, Profile]:
        return {name: Profile(name, float(p.get("min_clear_width_m", 0.0)),
                              p.get("description", ""),
                              self.source("profiles.toml", f"profile.{name}"))
                for name, p in self.data["profiles.toml"].get("profile", {}).items()}

    @property
    def default_profile(self) -> str:
        return self.data["profiles.toml"]["default"]

    # --- names
    @property
    def names(self) -> dict[str, Any]:
        """names.toml as plain data (``perception.text.NameRules.from_data`` takes it)."""
        return self.data.get("names.toml", {})


# --------------------------------------------------------------------------- schema

@dataclass(frozen=True)
class Key:
    """What one key may hold. ``unit`` is "deg" or "m" (checked for plausible magnitudes)."""

    type: str                      # int | float | str | bool | list[str] | table
    required: bool = True
    lo: float | None = None
    hi: float | None = None
    choices: tuple[str, ...] = ()
    placeholders: tuple[str, ...] | None = None
    unit: str | None = None
    help: str = ""


_ROUTING = {
    "k": Key("int", lo=1, hi=50, help="how many shortest simple paths are candidates"),
    "tolerance": Key("float", lo=1.0, hi=10.0,
                     help="a factor >= 1: candidates longer than tolerance x shortest lose"),
    "turning_threshold_deg": Key("float", lo=0, hi=180, unit="deg"),
    "prefer": Key("str", choices=("fewest_turnings", "shortest")),
    "merge_within_m": Key("float", required=False, lo=0.0, hi=5.0, unit="m",
                          help="route nodes closer than this are one place for turn angles"),
}
# What going between levels costs, in metres of walking it is worth (kbs/building.py).
_VERTICAL = {
    "lift_wait_m": Key("float", lo=0.0, hi=10000.0, unit="m",
                       help="waiting for a lift, as metres of walking"),
    "lift_per_floor_m": Key("float", lo=0.0, hi=10000.0, unit="m",
                            help="riding a lift one floor, as metres of walking"),
    "stairs_per_floor_m": Key("float", lo=0.0, hi=10000.0, unit="m",
                              help="climbing or descending one floor of stairs, as metres"),
}
#: Used when routing.toml has no [vertical] table (a rule base from before buildings).
VERTICAL_DEFAULTS = {"lift_wait_m": 30.0, "lift_per_floor_m": 4.0, "stairs_per_floor_m": 15.0}
_BAND = {
    "name": Key("str", required=False),
    "min_deg": Key("float", lo=0, hi=180, unit="deg"),
    "max_deg": Key("float", lo=0, hi=180, unit="deg"),
    "word": Key("str", required=False),
    "right": Key("str", required=False),
    "left": Key("str", required=False),
    "merge": Key("bool", required=False),
}
# directions.toml [decisions]: where a step is given (docs/rules.md, docs/angles.md).
DECISION_DEFAULTS = {"settle_m": 2.0, "merge_widths": 1.0, "merge_max_m": 4.0,
                     "stub_max_m": 2.0, "bypass_max_m": 20.0, "jog_min_m": 1.0,
                     "jog_max_width_m": 4.0, "walked_margin_deg": 30.0,
                     "pass_width_m": 0.5, "walked_corner_deg": 40.0}
_DECISIONS = {
    "settle_m": Key("float", required=False, lo=0.0, hi=50.0, unit="m",
                    help="a heading change must last this far; closer bends are summed"),
    "merge_widths": Key("float", required=False, lo=0.0, hi=20.0,
                        help="bends closer than this many corridor widths are one turn"),
    "merge_max_m": Key("float", required=False, lo=0.0, hi=50.0, unit="m",
                       help="groups re-joined onto a door span at most this"),
    "stub_max_m": Key("float", required=False, lo=0.0, hi=50.0, unit="m",
                      help="a side branch dead-ending within this is no way to choose"),
    "bypass_max_m": Key("float", required=False, lo=0.0, hi=500.0, unit="m",
                        help="a side branch rejoining the route within this is no way"),
    "jog_min_m": Key("float", required=False, lo=0.0, hi=50.0, unit="m",
                     help="opposite turns at two junctions this far apart are two turns"),
    "jog_max_width_m": Key("float", required=False, lo=0.0, hi=100.0, unit="m",
                           help="... at junctions of corridors at most this wide"),
    "walked_margin_deg": Key("float", required=False, lo=0.0, hi=180.0, unit="deg",
                             help="a walked turn this far from the centre line's is said"),
    "pass_width_m": Key("float", required=False, lo=0.0, hi=5.0, unit="m",
                        help="a doorway this wide seen along the heading is passed on it"),
    "walked_corner_deg": Key("float", required=False, lo=0.0, hi=180.0, unit="deg",
                             help="a walked corner this sharp that no step tells is a turn"),
}
# directions.toml [landmarks]: what may name a turn ("turn left at the lifts").
LANDMARK_KINDS = ("lift", "stairs", "escalator", "entrance", "named_room")
LANDMARK_DEFAULTS = {"kinds": ("lift", "stairs", "entrance", "named_room"), "within_m": 3.0,
                     "not_tags": ("charger", "parking_spot", "spawn", "cleaning_zone",
                                  "holding_point"),
                     "unique": True, "min_ocr_confidence": 0.85}
_LANDMARKS = {
    "kinds": Key("list[str]", required=False,
                 help="node kinds that are landmarks, and named_room for rooms with a name"),
    "within_m": Key("float", required=False, lo=0.0, hi=50.0, unit="m",
                    help="a landmark this close to a turn names it"),
    "not_tags": Key("list[str]", required=False,
                    help="named places with one of these tags (robot places) are no landmark"),
    "unique": Key("bool", required=False,
                  help="a room's name is a landmark only when no other space of the plan "
                       "(level) is called by it"),
    "min_ocr_confidence": Key("float", required=False, lo=0.0, hi=1.0,
                              help="a room name read by OCR is a landmark only at this "
                                   "confidence (0..1) or more"),
}
TEXT_PLACEHOLDERS = {
    "start": ("origin", "distance"),
    "start_turn": ("origin", "turn"),
    "turn": ("word", "distance", "angle", "node"),
    "continue": ("distance", "angle", "node"),
    "continue_many": ("count", "distance", "angle", "node"),
    "turn_at": ("word", "distance", "angle", "node", "landmark"),
    "arrival": ("ordinal", "side", "door", "target", "of"),
    "arrival_without_door": ("target",),
    "arrival_ahead": ("door", "target"),
    "ride": ("how", "name", "way", "level", "floors"),
    "leave": ("how", "name"),
    "leave_walk": ("how", "name", "distance"),
    "leave_turn": ("how", "name", "turn"),
    "take": ("how", "distance", "angle", "node"),
    "through": ("distance", "angle", "node", "door"),
    "through_turn": ("word", "distance", "angle", "node", "door"),
}
_TEXT = {k: Key("str", placeholders=v, required=k in ("start", "turn"))
         for k, v in TEXT_PLACEHOLDERS.items() if k in ("start", "turn", "ride", "leave")}
#: Used when directions.toml's [text] has no ride / leave (a rule base from before buildings).
TEXT_DEFAULTS = {"ride": "take {name} {way} to {level}", "leave": "leave the {how}",
                 "leave_walk": "leave the {how} and go {distance} m",
                 "leave_turn": "leave the {how}, {turn}",
                 "take": "take the {how} and go {distance} m",
                 "start_turn": "leave {origin}, {turn}"}
for _k in ("leave_walk", "leave_turn", "take", "start_turn", "continue", "turn_at",
           "continue_many", "through", "through_turn"):
    _TEXT[_k] = Key("str", required=False, placeholders=TEXT_PLACEHOLDERS[_k])
#: Used when doors.toml has no ahead_deg / ahead_back_m / arrival_ahead (older rule bases).
AHEAD_DEFAULTS = {"ahead_deg": 45.0, "ahead_back_m": 1.0, "ahead_offset_m": 0.5,
                  "arrival_ahead": "the target is the door ahead"}
_DOORS = {
    "last_corridor": Key("str", choices=("since_last_turning", "same_corridor")),
    "ignore_tags": Key("list[str]", required=False),
    "arrival": Key("str", placeholders=TEXT_PLACEHOLDERS["arrival"]),
    "arrival_without_door": Key("str", placeholders=TEXT_PLACEHOLDERS["arrival_without_door"]),
    "arrival_ahead": Key("str", required=False, placeholders=TEXT_PLACEHOLDERS["arrival_ahead"]),
    "ahead_deg": Key("float", required=False, lo=0.0, hi=90.0, unit="deg",
                     help="a target door whose wall faces the walker within this of head-on "
                          "is the door ahead"),
    "ahead_offset_m": Key("float", required=False, lo=0.0, hi=10.0, unit="m",
                          help="the door ahead's centre lies within this of the walker's line"),
    "ahead_back_m": Key("float", required=False, lo=0.0, hi=10.0, unit="m",
                        help="the walker's heading at the target door is that of the route "
                             "this far before it"),
    "widest_door_m": Key("float", required=False, lo=0.5, hi=10.0, unit="m",
                         help="openings of a drawing's outer wall up to this wide are entrances"),
}
_POLICY = {
    "name": Key("str"),
    "applies_to": Key("str", choices=("edge", "door")),
    "tag": Key("str", required=False),
    "action": Key("str", choices=("forbid", "penalise", "one_way")),
    "penalty_factor": Key("float", required=False, lo=1.0, hi=1000.0),
    "penalty_m": Key("float", required=False, lo=0.0, hi=100000.0, unit="m"),
    "direction": Key("str", required=False, choices=("forward", "backward")),
    "profiles": Key("list[str]", required=False),
    "except_profiles": Key("list[str]", required=False),
    "where": Key("table", required=False),
}
_PROFILE = {
    "description": Key("str", required=False),
    "min_clear_width_m": Key("float", lo=0.0, hi=5.0, unit="m"),
}

_NAMES_TEXT = {
    "min_confidence": Key("float", lo=0.0, hi=1.0,
                          help="OCR confidence (0..1) below which a phrase is no name"),
}
_NAMES = {
    "number_patterns": Key("list[str]", help="regular expressions of room numbers"),
    "name_patterns": Key("list[str]", help="regular expressions of room names"),
    "min_letters": Key("int", required=False, lo=1, hi=20),
    "min_chars": Key("int", required=False, lo=1, hi=20),
    "short_names": Key("list[str]", required=False),
    "strip": Key("str", required=False),
    "never": Key("list[str]", required=False),
    "never_words": Key("list[str]", required=False),
    "never_patterns": Key("list[str]", required=False),
}
_PATTERN_KEYS = ("number_patterns", "name_patterns", "never_patterns")

# Fact fields a policy's `where` may test (cognitive_map.Edge / Door, minus geometry).
_NOT_TESTABLE = {"polyline_px", "centre_px", "centre_m"}


def _fact_fields(kind: str) -> tuple[str, ...]:
    from cognitive_map import Door, Edge
    cls = Edge if kind == "edge" else Door
    return tuple(f.name for f in fields(cls) if f.name not in _NOT_TESTABLE)


# --------------------------------------------------------------------------- line numbers

_HEADER = re.compile(r"^\s*(\[\[?)\s*([^\]]+?)\s*\]\]?\s*(#.*)?$")
_KEYLINE = re.compile(r"^\s*((?:\"[^\"]*\"|'[^']*'|[A-Za-z0-9_\-]+)"
                      r"(?:\s*\.\s*(?:\"[^\"]*\"|'[^']*'|[A-Za-z0-9_\-]+))*)\s*=")


def _unquote(part: str) -> str:
    part = part.strip()
    return part[1:-1] if len(part) >= 2 and part[0] in "\"'" and part[-1] == part[0] else part


def scan_lines(text: str) -> dict[str, int]:
    """Dotted key path -> 1-based line, from the raw text (tomllib keeps no positions).

    Arrays of tables get an index: ``band[2].min_deg``; the header itself is ``band[2]``.
    """
    out: dict[str, int] = {}
    counts: dict[str, int] = {}
    prefix = ""
    in_multiline = False
    for n, line in enumerate(text.splitlines(), 1):
        if in_multiline:  # skip the body of a multi-line string
            if line.count('"""') % 2 == 1 or line.count("'''") % 2 == 1:
                in_multiline = False
            continue
        m = _HEADER.match(line)
        if m and "=" not in line.split("]")[0]:
            name = ".".join(_unquote(p) for p in m.group(2).split("."))
            if m.group(1) == "[[":
                i = counts.get(name, -1) + 1
                counts[name] = i
                prefix = f"{name}[{i}]"
            else:
                prefix = name
            out.setdefault(prefix, n)
            continue
        m = _KEYLINE.match(line)
        if m:
            key = ".".join(_unquote(p) for p in m.group(1).split("."))
            out.setdefault(f"{prefix}.{key}" if prefix else key, n)
            rest = line[m.end():]
            if rest.count('"""') % 2 == 1 or rest.count("'''") % 2 == 1:
                in_multiline = True
    return out


# --------------------------------------------------------------------------- checking

#: Largest rule file read (the defaults are 2-6 kB each).
MAX_RULE_FILE_BYTES = 1 << 20
#: Deepest nesting of tables and arrays in a rule file (the schema needs 3).
MAX_RULE_DEPTH = 16


def _read_rule_file(path: Path) -> tuple[str | None, str | None]:
    """``(text, None)`` of a rule file, or ``(None, problem)``: not a regular file (a FIFO
    is refused without blocking), unreadable, over :data:`MAX_RULE_FILE_BYTES`, not
    UTF-8."""
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except OSError as e:
        return None, f"cannot read it ({e.strerror or e}); check its permissions"
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            return None, "is not a regular file (a FIFO, device or directory); give a TOML file"
        if st.st_size > MAX_RULE_FILE_BYTES:
            return None, (f"is {st.st_size} bytes, over the limit of {MAX_RULE_FILE_BYTES} "
                          "for a rule file")
        os.set_blocking(fd, True)
        with os.fdopen(fd, "rb", closefd=False) as f:
            data = f.read(MAX_RULE_FILE_BYTES + 1)
    except OSError as e:
        return None, f"cannot read it ({e.strerror or e}); check its permissions"
    finally:
        os.close(fd)
    try:
        return data.decode("utf-8"), None
    except UnicodeDecodeError as e:
        line = data[:e.start].count(b"\n") + 1
        return None, (f"is not UTF-8 text (byte 0x{data[e.start]:02x} at line {line}); "
                      "save it as UTF-8")


def _depth(v: Any) -> int:
    """Nesting depth of parsed TOML (tables and arrays), without recursion."""
    deepest, todo = 0, [(v, 0)]
    while todo:
        x, d = todo.pop()
        if isinstance(x, dict):
            todo.extend((y, d + 1) for y in x.values())
        elif isinstance(x, list):
            todo.extend((y, d + 1) for y in x)
        else:
            continue
        deepest = max(deepest, d + 1)
    return deepest


def _control(text: str) -> str | None:
    """The first control character of ``text`` (C0 incl. newline and tab, DEL, C1)."""
    for ch in text:
        o = ord(ch)
        if o < 0x20 or 0x7F <= o < 0xA0:
            return ch
    return None


def _finite(v: Any) -> bool:
    try:
        return math.isfinite(float(v))
    except (OverflowError, TypeError, ValueError):
        return False


def _type_ok(spec: Key, v: Any) -> bool:
    if spec.type == "int":
        return isinstance(v, int) and not isinstance(v, bool)
    if spec.type == "float":
        return isinstance(v, (int, float)) and not isinstance(v, bool)
    if spec.type == "str":
        return isinstance(v, str)
    if spec.type == "bool":
        return isinstance(v, bool)
    if spec.type == "list[str]":
        return isinstance(v, list) and all(isinstance(x, str) for x in v)
    if spec.type == "table":
        return isinstance(v, dict)
    return False


def _short(v: Any, n: int = 60) -> str:
    """``repr`` of a value cut to about ``n`` characters (a message never prints a whole
    huge value)."""
    r = v if isinstance(v, str) and n > 60 else repr(v)
    return r if len(r) <= n else r[:n] + "..."


_TYPE_WORDS = {"int": "a whole number", "float": "a number", "str": "a quoted text",
               "bool": "true or false", "list[str]": "a list of quoted words, e.g. [\"a\", \"b\"]",
               "table": "a table, e.g. { kind = \"doorway\" }"}


def _placeholder_problems(text: str, allowed: tuple[str, ...]) -> list[str]:
    out = []
    try:
        parts = list(string.Formatter().parse(text))
    except ValueError as exc:
        return [f"unbalanced braces in {text!r} ({exc}); write {{{{ and }}}} for literal braces"]
    for _lit, name, spec, conv in parts:
        if name is None:
            continue
        if name not in allowed:
            out.append(f"unknown placeholder {{{name}}}; this text can use "
                       + ", ".join(f"{{{a}}}" for a in allowed))
        elif spec or conv:
            out.append(f"write {{{name}}} without a format or conversion; cogmap formats it")
    return out


class _Checker:
    def __init__(self, file: str, display: str, lines: dict[str, int]):
        self.file, self.display, self.lines = file, display, lines
        self.problems: list[Problem] = []

    def line(self, path: str) -> int | None:
        while path:
            if path in self.lines:
                return self.lines[path]
            path = path.rsplit(".", 1)[0] if "." in path else ""
        return None

    def add(self, path: str, msg: str) -> None:
        self.problems.append((self.display, self.line(path), msg))

    def table(self, path: str, value: Any, schema: dict[str, Key], what: str) -> None:
        if not isinstance(value, dict):
            self.add(path, f"{what} must be a table")
            return
        for key, v in value.items():
            kp = f"{path}.{key}" if path else key
            if key not in schema:
                self.add(kp, self._unknown(key, schema, what))
                continue
            self.value(kp, key, v, schema[key])
        for key, spec in schema.items():
            if spec.required and key not in value:
                self.add(path, f"{what} lacks `{key}`; add `{key} = ...`"
                         + (f" ({spec.help})" if spec.help else ""))

    def _unknown(self, key: str, schema: dict[str, Key], what: str) -> str:
        stem = re.sub(r"_(cm|mm|m|km|ft|in|deg|degrees|rad|radians)$", "", key)
        for known, spec in schema.items():
            if spec.unit and re.sub(r"_(m|deg)$", "", known) == stem:
                unit = "metres" if spec.unit == "m" else "degrees"
                return f"unknown key `{key}`: write `{known}` in {unit}"
        close = difflib.get_close_matches(key, list(schema), n=1)
        hint = f"did you mean `{close[0]}`?" if close else \
            "known keys: " + ", ".join(f"`{k}`" for k in schema)
        return f"unknown key `{key}` in {what}; {hint}"

    def value(self, path: str, key: str, v: Any, spec: Key) -> None:
        if not _type_ok(spec, v):
            got = type(v).__name__
            extra = ""
            if isinstance(v, str) and spec.type in ("int", "float"):
                extra = " without quotes or units (the unit is in the key's name)"
            self.add(path, f"`{key}` must be {_TYPE_WORDS[spec.type]}{extra}, not {got} "
                           f"{_short(v)}")
            return
        if spec.type in ("int", "float") and not _finite(v):
            rng = f"; use {spec.lo:g}..{spec.hi:g}" if spec.lo is not None and spec.hi is not None else ""
            self.add(path, f"`{key}` = {v} is not a finite number{rng}")
            return
        for text in ([v] if isinstance(v, str) else v if spec.type == "list[str]" else []):
            ch = _control(text)
            if ch is not None:
                self.add(path, f"`{key}` holds the control character {ch!r}; texts are one "
                               "line of printable characters")
                return
        if spec.type in ("int", "float"):
            if spec.unit == "deg" and not -360 <= v <= 360:
                self.add(path, f"`{key}` = {v} is not an angle in degrees; use 0..180")
                return
            if spec.unit == "m" and spec.hi is not None and v > spec.hi and v <= spec.hi * 1000:
                self.add(path, f"`{key}` = {v} is too large for metres (at most {spec.hi:g}); "
                               f"was it centimetres or millimetres? write metres, e.g. 0.9")
                return
            if spec.lo is not None and v < spec.lo or spec.hi is not None and v > spec.hi:
                self.add(path, f"`{key}` = {v} is out of range; use {spec.lo:g}..{spec.hi:g}"
                         + (" degrees" if spec.unit == "deg" else
                            " metres" if spec.unit == "m" else ""))
        if spec.choices and v not in spec.choices:
            self.add(path, f"`{key}` = {_short(v)} is not one of "
                     + ", ".join(f'"{c}"' for c in spec.choices))
        if spec.placeholders is not None and isinstance(v, str):
            for msg in _placeholder_problems(v, spec.placeholders):
                self.add(path, f"`{key}`: {msg}")


def _check_routing(c: _Checker, data: dict) -> None:
    c.table("", data, {"routing": Key("table"), "vertical": Key("table", required=False)},
            "routing.toml")
    if isinstance(data.get("routing"), dict):
        c.table("routing", data["routing"], _ROUTING, "[routing]")
    if isinstance(data.get("vertical"), dict):
        c.table("vertical", data["vertical"], _VERTICAL, "[vertical]")


def _check_directions(c: _Checker, data: dict) -> None:
    for key in data:
        if key not in ("band", "text", "decisions", "landmarks"):
            c.add(key, c._unknown(key, {"band": Key("table"), "text": Key("table"),
                                        "decisions": Key("table"), "landmarks": Key("table")},
                                  "directions.toml"))
    if "landmarks" in data:
        lm = data["landmarks"]
        if isinstance(lm, dict):
            c.table("landmarks", lm, _LANDMARKS, "[landmarks]")
            for k in lm.get("kinds", ()) if isinstance(lm.get("kinds"), list) else ():
                if k not in LANDMARK_KINDS:
                    c.add("landmarks.kinds", f"`kinds`: {k!r} is not a landmark kind; use "
                          + ", ".join(f'"{x}"' for x in LANDMARK_KINDS))
        else:
            c.add("landmarks", "`landmarks` must be a table: [landmarks]")
    if "decisions" in data:
        if isinstance(data["decisions"], dict):
            c.table("decisions", data["decisions"], _DECISIONS, "[decisions]")
        else:
            c.add("decisions", "`decisions` must be a table: [decisions]")
    bands = data.get("band")
    if not isinstance(bands, list) or not bands:
        c.add("", "no direction bands; add [[band]] tables covering 0..180 degrees")
    else:
        good = []
        for i, b in enumerate(bands):
            path = f"band[{i}]"
            n0 = len(c.problems)
            c.table(path, b, _BAND, "[[band]]")
            if not isinstance(b, dict):
                continue
            if "word" not in b and not ("right" in b and "left" in b):
                c.add(path, "a band needs `word` (both sides) or both `right` and `left`")
            if "word" in b and ("right" in b or "left" in b):
                c.add(path, "give either `word` or `right`/`left`, not both")
            if len(c.problems) == n0 and b["min_deg"] >= b["max_deg"]:
                c.add(f"{path}.max_deg", f"`max_deg` ({b['max_deg']}) must be greater than "
                                         f"`min_deg` ({b['min_deg']})")
            elif len(c.problems) == n0:
                good.append((i, b))
        if len(good) == len(bands):
            _check_coverage(c, good)
    text = data.get("text")
    if text is None:
        c.add("", "no [text] table; add start = \"...\" and turn = \"...\"")
    else:
        c.table("text", text, _TEXT, "[text]")


def _band_label(i: int, b: dict) -> str:
    return f"band {b.get('name', i + 1)!r} [{b['min_deg']:g}, {b['max_deg']:g})"


def _check_coverage(c: _Checker, bands: list[tuple[int, dict]]) -> None:
    """|angle| bands must tile [0, 180]: sorted by min_deg, each starts where the last ended."""
    order = sorted(bands, key=lambda t: (t[1]["min_deg"], t[1]["max_deg"]))
    at = 0.0
    prev = None
    for i, b in order:
        lo, hi = b["min_deg"], b["max_deg"]
        if lo > at:
            after = f"after {_band_label(*prev)}" if prev else "from 0"
            c.add(f"band[{i}].min_deg",
                  f"gap: no band covers |angle| in [{at:g}, {lo:g}) {after} and before "
                  f"{_band_label(i, b)}; make one band end where the next begins")
        elif lo < at:
            c.add(f"band[{i}].min_deg",
                  f"overlap: {_band_label(i, b)} and {_band_label(*prev)} both cover "
                  f"[{lo:g}, {min(at, hi):g}); make one band end where the next begins")
        if hi > at:
            at, prev = hi, (i, b)
    if at < 180:
        c.add(f"band[{order[-1][0]}].max_deg",
              f"gap: no band covers |angle| in [{at:g}, 180]; the last band must end at 180")


def _check_doors(c: _Checker, data: dict) -> None:
    c.table("", data, {"doors": Key("table")}, "doors.toml")
    if isinstance(data.get("doors"), dict):
        c.table("doors", data["doors"], _DOORS, "[doors]")


def _check_policies(c: _Checker, data: dict, profiles: set[str] | None) -> None:
    for key in data:
        if key != "policy":
            c.add(key, c._unknown(key, {"policy": Key("table")}, "policies.toml"))
    pols = data.get("policy", [])
    if not isinstance(pols, list):
        c.add("policy", "policies are [[policy]] tables (double brackets)")
        return
    for i, p in enumerate(pols):
        path = f"policy[{i}]"
        c.table(path, p, _POLICY, "[[policy]]")
        if not isinstance(p, dict):
            continue
        # cross-checks on what is there, so one unknown key does not hide the rest
        act = p.get("action") if p.get("action") in _POLICY["action"].choices else None
        applies = p.get("applies_to") if p.get("applies_to") in ("edge", "door") else None
        if "tag" not in p and "where" not in p:
            c.add(path, "a policy needs `tag` or `where` to say what it applies to")
        if act == "penalise" and "penalty_factor" not in p and "penalty_m" not in p:
            c.add(path, "a penalise policy needs `penalty_factor` (>= 1) or `penalty_m` (metres)")
        if act and act != "penalise" and ("penalty_factor" in p or "penalty_m" in p):
            c.add(path, f"penalty keys only apply to action = \"penalise\", not {act!r}")
        if act == "one_way" and "direction" not in p:
            c.add(path, "a one_way policy needs direction = \"forward\" (u to v) or \"backward\"")
        if act == "one_way" and applies == "door":
            c.add(f"{path}.applies_to", "one_way applies to edges: write applies_to = \"edge\"")
        if act and act != "one_way" and "direction" in p:
            c.add(f"{path}.direction", "`direction` only applies to action = \"one_way\"")
        for key in ("profiles", "except_profiles"):
            names = p.get(key, [])
            for name in names if isinstance(names, list) else []:
                if profiles is not None and name not in profiles:
                    c.add(f"{path}.{key}", f"unknown profile {name!r}; profiles.toml defines "
                          + ", ".join(sorted(profiles)))
        where = p.get("where", {})
        if applies and isinstance(where, dict):
            known = _fact_fields(applies)
            for fname, v in where.items():
                if fname not in known:
                    c.add(f"{path}.where", f"`where` tests {applies} field {fname!r}, which "
                          f"{applies} facts do not have; fields: " + ", ".join(known))
                elif not isinstance(v, (str, int, float, bool)):
                    c.add(f"{path}.where", f"`where.{fname}` must be a single value to compare")
                elif isinstance(v, float) and not _finite(v):
                    c.add(f"{path}.where", f"`where.{fname}` = {v} is not a finite number")
                elif isinstance(v, str) and _control(v) is not None:
                    c.add(f"{path}.where", f"`where.{fname}` holds a control character")


def _check_profiles(c: _Checker, data: dict) -> None:
    for key in data:
        if key not in ("default", "profile"):
            c.add(key, c._unknown(key, {"default": Key("str"), "profile": Key("table")},
                                  "profiles.toml"))
    profs = data.get("profile")
    if not isinstance(profs, dict) or not profs:
        c.add("", "no profiles; add [profile.walker] with min_clear_width_m = 0.0")
        return
    for name, p in profs.items():
        c.table(f"profile.{name}", p, _PROFILE, f"[profile.{name}]")
    d = data.get("default")
    if d is None:
        c.add("", "no `default` profile; add default = \"" + next(iter(profs)) + "\"")
    elif not isinstance(d, str) or d not in profs:
        c.add("default", f"default = {d!r} names no profile; one of " + ", ".join(profs))


def _check_names(c: _Checker, data: dict) -> None:
    c.table("", data, {"text": Key("table"), "names": Key("table")}, "names.toml")
    if isinstance(data.get("text"), dict):
        c.table("text", data["text"], _NAMES_TEXT, "[text]")
    names = data.get("names")
    if not isinstance(names, dict):
        return
    c.table("names", names, _NAMES, "[names]")
    for key in _PATTERN_KEYS:
        pats = names.get(key)
        if not isinstance(pats, list):
            continue
        if key != "never_patterns" and not pats:
            c.add(f"names.{key}", f"`{key}` is empty: no text would ever be taken as a "
                                  "room " + ("number" if key.startswith("number") else "name"))
        for i, pat in enumerate(pats):
            if not isinstance(pat, str):
                continue
            path = f"names.{key}[{i}]"
            try:
                rx = re.compile(pat, re.I)
            except re.error as exc:
                c.add(path, f"`{key}` pattern {pat!r} is not a valid regular expression "
                            f"({exc}); write it in Python's re syntax, e.g. '#?\\d{{1,4}}'")
                continue
            if rx.fullmatch(""):
                c.add(path, f"`{key}` pattern {pat!r} matches an empty text; make it need at "
                            "least one character (use + rather than *)")
    for key in ("never", "never_words", "short_names"):
        items = names.get(key, [])
        for i, w in enumerate(items if isinstance(items, list) else []):
            if isinstance(w, str) and not w.strip():
                c.add(f"names.{key}[{i}]", f"`{key}` holds an empty text; remove it")
            elif key == "never_words" and isinstance(w, str) and len(w.split()) > 1:
                c.add(f"names.{key}[{i}]", f"`never_words` entry {w!r} is several words; "
                                           "list single words, or put the phrase in `never`")


def _list_lines(text: str, lines: dict[str, int], table: str) -> None:
    """Lines of the elements of the lists of ``[table]`` (``key[i]``): the line where the
    i-th quoted element starts, found in the raw text from the key's line on."""
    raw = text.splitlines()
    tokens = re.compile(r"'{3}.*?'{3}|'[^']*'|\"(?:[^\"\\]|\\.)*\"|[\[\]]|#.*")
    for key, ln in list(lines.items()):
        if not key.startswith(table + ".") or "[" in key:
            continue
        i, n, depth = 0, ln - 1, 0
        while n < len(raw):
            line = raw[n]
            part = line.split("=", 1)[1] if n == ln - 1 and "=" in line else line
            for m in tokens.finditer(part):
                tok = m.group(0)
                if tok.startswith("#"):
                    break
                if tok == "[":
                    depth += 1
                elif tok == "]":
                    depth -= 1
                elif depth == 1:
                    lines.setdefault(f"{key}[{i}]", n + 1)
                    i += 1
            if depth <= 0:
                break
            n += 1


def _read(dir: Path, display) -> tuple[dict, dict, list[Problem]]:
    data, lines, problems = {}, {}, []
    if not dir.is_dir():
        return data, lines, [(str(dir), None, "not a directory of rule files; "
                                              "create one with `cogmap rules init DIR`")]
    for name in FILES:
        path = dir / name
        if not path.is_file() and name in OPTIONAL_FILES:
            path = default_rules_dir() / name
        if not path.is_file():
            problems.append((display(name), None, "missing; copy it from the defaults "
                                                  "(`cogmap rules init DIR`)"))
            continue
        text, problem = _read_rule_file(path)
        if problem is not None:
            problems.append((display(name), None, problem))
            continue
        try:
            parsed = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            m = re.search(r"line (\d+)", str(exc))
            problems.append((display(name), int(m.group(1)) if m else None,
                             f"not valid TOML: {_short(str(exc), 200)}"))
            continue
        except RecursionError:
            problems.append((display(name), None, f"nests tables or arrays more than "
                                                  f"{MAX_RULE_DEPTH} deep; flatten it"))
            continue
        if _depth(parsed) > MAX_RULE_DEPTH:
            problems.append((display(name), None, f"nests tables or arrays more than "
                                                  f"{MAX_RULE_DEPTH} deep; flatten it"))
            continue
        data[name] = parsed
        file_lines = scan_lines(text)
        if name == "names.toml":
            _list_lines(text, file_lines, "names")
        for key, ln in file_lines.items():
            lines[(name, key)] = ln
    for path in sorted(dir.glob("*.toml")):
        if path.name not in FILES:
            problems.append((display(path.name), None,
                             "unknown rule file; cogmap reads " + ", ".join(FILES)))
    return data, lines, problems


def _check_all(data: dict, lines: dict, display) -> list[Problem]:
    problems: list[Problem] = []
    profiles = None
    if isinstance(data.get("profiles.toml", {}).get("profile"), dict):
        profiles = set(data["profiles.toml"]["profile"])
    checks = {"routing.toml": _check_routing, "directions.toml": _check_directions,
              "doors.toml": _check_doors, "profiles.toml": _check_profiles,
              "names.toml": _check_names}
    for name in FILES:
        if name not in data:
            continue
        file_lines = {k: v for (f, k), v in lines.items() if f == name}
        c = _Checker(name, display(name), file_lines)
        if name == "policies.toml":
            _check_policies(c, data[name], profiles)
        elif name == "expert.toml":
            from kbs.rule_kinds import check as check_expert
            bands = {b.get("name") for b in data.get("directions.toml", {}).get("band", [])
                     if isinstance(b, dict)}
            check_expert(c, data[name], bands, profiles)
        else:
            checks[name](c, data[name])
        problems.extend(c.problems)
    return problems


# --------------------------------------------------------------------------- public API

def default_rules_dir() -> Path:
    """The packaged defaults: ``kbs/default_rules`` in an installed wheel, else ``<repo>/rules``."""
    here = Path(__file__).resolve().parent
    packaged = here / "default_rules"
    return packaged if packaged.is_dir() else here.parent / "rules"


def resolve_rules_dir(dir: str | os.PathLike | None = None) -> tuple[Path, bool]:
    """``dir``, else ``$COGMAP_RULES``, else the defaults; and whether it is the defaults."""
    if dir is None:
        dir = os.environ.get(ENV_VAR) or None
    if dir is None:
        return default_rules_dir(), True
    p = Path(dir)
    try:
        is_default = p.resolve() == default_rules_dir().resolve()
    except OSError:
        is_default = False
    return p, is_default


def _display_fn(dir: Path, is_default: bool):
    return (lambda f: f"rules/{f}") if is_default else (lambda f: str(dir / f))


def check_rules(dir: str | os.PathLike | None = None) -> list[Problem]:
    """Every problem of the rule base in ``dir`` as ``(file, line, message)``; [] if sound."""
    path, is_default = resolve_rules_dir(dir)
    display = _display_fn(path, is_default)
    data, lines, problems = _read(path, display)
    return problems + _check_all(data, lines, display)


def canonical_hash(data: dict, code: str = "") -> str:
    """sha256 of the route files' parsed content (:data:`ROUTE_FILES`) and ``code`` (the
    fingerprint of the code that derives routes with them, :func:`derivation_code`)."""
    # an expert.toml without rules changes no route (and leaves older hashes as they were)
    data = {k: v for k, v in data.items() if k in ROUTE_FILES
            and not (k == "expert.toml" and not v.get("rule"))}
    blob = json.dumps(data, sort_keys=True, separators=(",", ":"), ensure_ascii=False)
    return hashlib.sha256((blob + code).encode("utf-8")).hexdigest()


@lru_cache(maxsize=1)
def derivation_code() -> str:
    """sha256 of the source of the modules that turn a plan model and the rules into an
    answer (``kbs/*.py``: the engine, the walk, the directions, the door counting, ...).
    Part of :attr:`RuleBase.hash`, so a knowledge base built by an older cogmap does not go
    on serving the answers that code gave: after an upgrade they are derived again on
    demand (a few milliseconds to read; the modules' bytes, so a reinstall of the same
    release keeps them current)."""
    h = hashlib.sha256()
    for f in sorted(Path(__file__).parent.glob("*.py")):
        h.update(f.name.encode("utf-8") + b"\0" + f.read_bytes() + b"\0")
    return h.hexdigest()


def load_rules(dir: str | os.PathLike | None = None) -> RuleBase:
    """Load and check the rule base; raise :class:`RuleError` listing every problem.

    ``dir`` None -> ``$COGMAP_RULES`` or the packaged defaults (:func:`default_rules_dir`).
    """
    path, is_default = resolve_rules_dir(dir)
    display = _display_fn(path, is_default)
    data, lines, problems = _read(path, display)
    problems += _check_all(data, lines, display)
    if problems:
        raise RuleError(problems)
    return RuleBase(dir=path, files={n: path / n for n in FILES}, data=data,
                    hash=canonical_hash(data, derivation_code()), lines=lines,
                    default=is_default)


def add_rules_argument(parser) -> None:
    """Add ``--rules DIR`` to an argparse parser (default: $COGMAP_RULES or the defaults)."""
    parser.add_argument("--rules", metavar="DIR", default=None,
                        help=f"rule base directory (default: ${ENV_VAR} or the bundled "
                             "rules; make an editable copy with `cogmap rules init DIR`)")


@lru_cache(maxsize=256)
def _parsed(template: str) -> tuple:
    return tuple(string.Formatter().parse(template))


def fill(template: str, **values: Any) -> str:
    """Fill ``{name}`` placeholders of a checked rule-file text; nothing else is interpreted."""
    out = []
    for lit, name, _spec, _conv in _parsed(template):
        out.append(lit)
        if name is not None:
            v = values.get(name)
            out.append("" if v is None else str(v))
    return "".join(out)
