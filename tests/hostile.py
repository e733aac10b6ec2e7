"""Hostile and broken inputs for every command, generated (never stored), and the harness that
runs them (issue 16; what is tried and promised: docs/reliability.md).

A :class:`Case` is one ``cogmap`` command line. :func:`run_case` runs it in this process (or,
for FIFOs and kills, in a child) with a time bound and checks what a user is promised:

* exit code 0 or 2 (2 = refused with one line), never a traceback;
* a refusal names the file at fault (``Case.names``);
* nonsense is refused: a case whose input is nonsense (``expect="error"``) must exit 2;
* within :data:`TIME_LIMIT_S` seconds.

The reference knowledge base (built once from the bundled example by a child process, so
no connection of this process holds its write-ahead log) must stay byte-identical and give
the same answer after every case (:class:`Reference`). The generators take a
``random.Random`` so a failing case is reproduced from its seed; ``bench/fuzz.py`` runs
them for minutes.
"""

from __future__ import annotations

import contextlib
import copy
import hashlib
import io
import math
import os
import random
import shutil
import signal
import sqlite3
import struct
import subprocess
import sys
import time
import traceback
import zlib
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from bench.build_memory import vm_hwm_mib

ROOT = Path(__file__).resolve().parent.parent
EXAMPLE = ROOT / "kbs" / "examples"
#: No case may run longer (the issue's bar: no hang past 30 s).
TIME_LIMIT_S = 30.0
#: Peak RSS of one hostile case run as a child (docs/reliability.md): a refused input needs
#: the interpreter and its libraries (about 150 MiB), never the decoded size it claims.
MEMORY_LIMIT_MIB = 1024
QUESTION = "how do I reach lobby?"

#: Hostile numbers: not finite, huge, tiny, negative, a 400-digit integer.
BAD_NUMBERS = [math.nan, math.inf, -math.inf, 1e300, -1e300, 1e-300, -1.0, 0, 10 ** 400]
#: Hostile values of the wrong kind, and texts with control characters or no end.
BAD_VALUES = BAD_NUMBERS + ["", "x", [], {}, None, True, [1], [1, 2, 3], {"a": 1},
                            "\x1b[2J\x1b[31mred", "line\nbreak", "a" * 10000,
                            "{origin.__class__}", "'; DROP TABLE plans; --"]


@dataclass
class Case:
    """One hostile command line. ``names``: a text the refusal must contain (the file at
    fault); ``expect``: ``error`` (nonsense: must be refused) or ``any`` (0 or 2);
    ``child``: run as a child process (FIFOs, devices); ``xfail``: a known gap, reported
    but not failed (the reason)."""

    kind: str
    argv: list[str]
    names: str | tuple | None = None
    expect: str = "error"
    child: bool = False
    xfail: str | None = None
    env: dict = field(default_factory=dict)
    #: ``(path, sha256)`` of a file the case must leave byte-identical
    unchanged: tuple | None = None

    @property
    def id(self) -> str:
        return self.kind


@dataclass
class Outcome:
    rc: int
    out: str
    err: str
    seconds: float
    problems: list[str]
    peak_mib: float | None = None


class _Timeout(Exception):
    pass


def _alarm(_sig, _frame):
    raise _Timeout()


def cli_inprocess(argv: list[str], limit_s: float = TIME_LIMIT_S) -> tuple[int, str, str, float]:
    """``cogmap ARGV`` in this process: (exit code, stdout, stderr, seconds). An exception
    that escapes the CLI is returned as exit code 99 with its traceback in stderr."""
    from kbs.cli import main

    # a text stream with a byte buffer beneath, as a real stdout (export -o - writes bytes)
    out = io.TextIOWrapper(io.BytesIO(), encoding="utf-8", errors="strict", write_through=True)
    err = io.StringIO()
    t0 = time.perf_counter()
    old = signal.signal(signal.SIGALRM, _alarm)
    signal.setitimer(signal.ITIMER_REAL, limit_s)
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                rc = main(list(argv))
            except SystemExit as e:  # argparse: usage errors exit 2
                rc = e.code if isinstance(e.code, int) else 2
    except _Timeout:
        rc = 98
        err.write(f"\n[hung past {limit_s:g} s]")
    except BaseException:  # noqa: BLE001 - this is what the harness exists to catch
        rc = 99
        err.write(traceback.format_exc())
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)
    out.flush()
    text = out.buffer.getvalue().decode("utf-8", "backslashreplace")
    return rc, text, err.getvalue(), time.perf_counter() - t0


def cli_child(argv: list[str], limit_s: float = TIME_LIMIT_S, env: dict | None = None
              ) -> tuple[int, str, str, float]:
    """``cogmap ARGV`` as a child process, killed at ``limit_s`` (exit code 98)."""
    rc, out, err, s, _ = cli_child_rss(argv, limit_s, env)
    return rc, out, err, s


def cli_child_rss(argv: list[str], limit_s: float = TIME_LIMIT_S, env: dict | None = None
                  ) -> tuple[int, str, str, float, float]:
    """:func:`cli_child` and the child's peak RSS in MiB: its ``VmHWM`` (the kernel's
    high-water mark of the process's own memory) read every 10 ms while it runs. Not
    ``wait4``'s ``ru_maxrss``: that one keeps the parent's peak across fork and exec."""
    import tempfile

    t0 = time.perf_counter()
    e = dict(os.environ, **(env or {}))
    with tempfile.TemporaryFile() as fo, tempfile.TemporaryFile() as fe:
        p = subprocess.Popen([sys.executable, "-m", "kbs", *argv], stdout=fo, stderr=fe,
                             cwd=ROOT, env=e, stdin=subprocess.DEVNULL)
        deadline, rc, rss = t0 + limit_s, None, 0.0
        while rc is None:
            rss = max(rss, vm_hwm_mib(p.pid))
            pid, status = os.waitpid(p.pid, os.WNOHANG)
            if pid:
                rc = os.waitstatus_to_exitcode(status)
                p.returncode = rc
            elif time.perf_counter() > deadline:
                p.kill()
                os.waitpid(p.pid, 0)
                p.returncode, rc = 98, 98
            else:
                time.sleep(0.01)
        fo.seek(0)
        fe.seek(0)
        out = fo.read().decode("utf-8", "backslashreplace")
        err = fe.read().decode("utf-8", "backslashreplace")
    if rc == 98:
        err += f"\n[hung past {limit_s:g} s]"
    return rc, out, err, time.perf_counter() - t0, rss


def judge(case: Case, rc: int, out: str, err: str, seconds: float) -> list[str]:
    """What the case broke of the promises (empty: none)."""
    problems = []
    if rc == 98 or seconds > TIME_LIMIT_S:
        problems.append(f"hang: {seconds:.1f} s")
    if "Traceback (most recent call last)" in err or rc == 99:
        problems.append("traceback: " + err.strip().splitlines()[-1][:300] if err.strip()
                        else "traceback")
    if rc not in (0, 2, 98, 99):
        problems.append(f"exit code {rc}")
    if case.expect == "error" and rc == 0:
        problems.append("nonsense accepted (exit 0)")
    if rc == 2:
        line = err.strip().splitlines()[-1] if err.strip() else ""
        if not err.strip():
            problems.append("refused without a message")
        names = (case.names,) if isinstance(case.names, str) else case.names or ()
        if names and not any(n in err for n in names):
            problems.append(f"message does not name {case.names!r}: {line[:300]!r}")
        if len(err) > 20000:
            problems.append(f"message of {len(err)} characters")
    if "\x1b" in out or "\x1b" in err:
        problems.append("a raw ESC reached the terminal")
    return problems


def run_case(case: Case, child: bool | None = None) -> Outcome:
    """Run one case (as a child when ``case.child`` or ``child``; then its peak memory is
    checked too)."""
    rss = None
    # no program can be given a NUL in its arguments: such a case runs in this process
    if (case.child or child) and not any("\x00" in a for a in case.argv):
        rc, out, err, s, rss = cli_child_rss(case.argv, env=case.env)
    else:
        rc, out, err, s = cli_inprocess(case.argv)
    problems = judge(case, rc, out, err, s)
    if rss is not None and rss > MEMORY_LIMIT_MIB:
        problems.append(f"peak RSS {rss:.0f} MiB over {MEMORY_LIMIT_MIB} MiB")
    if case.unchanged and case.unchanged[1] and _sha(case.unchanged[0]) != case.unchanged[1]:
        problems.append(f"{case.unchanged[0]} changed")
    return Outcome(rc, out, err, s, problems, rss)


# ----------------------------------------------------------------------------- reference

def _sha(path: str | Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


class Reference:
    """The bundled example's knowledge base, built by a child process; :meth:`check` says
    whether it is byte-identical and answers as it did."""

    def __init__(self, folder: Path):
        folder.mkdir(parents=True, exist_ok=True)
        self.db = str(folder / "reference.db")
        if not os.path.exists(self.db):
            rc, _, err, _ = cli_child(["build", str(EXAMPLE / "office.yaml"), "--db", self.db,
                                       "-q"], limit_s=300)
            assert rc == 0, err
        self.sha = _sha(self.db)
        self.answer = self._answer()

    def _answer(self) -> str:
        rc, out, err, _ = cli_inprocess(["ask", QUESTION, "--db", self.db, "--json"])
        assert rc == 0, err
        return out

    def check(self) -> list[str]:
        problems = []
        if _sha(self.db) != self.sha:
            problems.append("reference knowledge base changed")
        if os.path.exists(self.db + "-wal") and os.path.getsize(self.db + "-wal"):
            problems.append("reference knowledge base has a write-ahead log")
        try:
            if self._answer() != self.answer:
                problems.append("reference knowledge base answers differently")
        except AssertionError as e:
            problems.append(f"reference knowledge base no longer answers: {e}")
        return problems


# ----------------------------------------------------------------------------- files

def png_header(w: int, h: int, depth: int = 8, ctype: int = 0, idat: bytes = b"") -> bytes:
    """A PNG whose header says ``w`` x ``h`` (the pixels need not be there)."""
    def chunk(tag: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + tag + data + \
            struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)
    ihdr = struct.pack(">IIBBBBB", w, h, depth, ctype, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", idat or
                                                              zlib.compress(b"\0" * 64)) + \
        chunk(b"IEND", b"")


def noise_png(rng: random.Random, w: int, h: int, channels: int = 1) -> bytes:
    import numpy as np
    import cv2

    a = np.random.default_rng(rng.randrange(1 << 30)).integers(
        0, 256, (h, w, channels) if channels > 1 else (h, w), dtype=np.uint8)
    ok, buf = cv2.imencode(".png", a)
    assert ok
    return buf.tobytes()


def alias_bomb(levels: int = 9, width: int = 9) -> str:
    """The "billion laughs" in YAML: each level an anchored list of ``width`` aliases of
    the level before (466 bytes for 9 x 9 expand to 9^9 = 387 M strings)."""
    lines = ["a0: &a0 [" + ", ".join(['"lol"'] * width) + "]"]
    for i in range(1, levels):
        lines.append(f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * width) + "]")
    return "\n".join(lines) + "\nimage: office.png\nscale: *a%d\n" % (levels - 1)


def deep_yaml(depth: int, flow: bool = True) -> str:
    """YAML nested ``depth`` deep: flow lists under a key, or block mappings (whose
    indentation grows with depth: at most 2000 levels, 4 MB, are written so)."""
    if flow or depth > 2000:
        return "scale: " + "[" * depth + "]" * depth + "\n"
    return "".join("  " * i + f"k{i}:\n" for i in range(depth)) + "  " * depth + "v\n"


def deep_toml(depth: int) -> str:
    return "[routing]\nk = " + "[" * depth + "]" * depth + "\n"


def _set_path(doc, path, value):
    d = doc
    for k in path[:-1]:
        d = d[k]
    d[path[-1]] = value


def _leaf_paths(doc, prefix=()):
    if isinstance(doc, dict):
        for k, v in doc.items():
            yield from _leaf_paths(v, prefix + (k,))
    elif isinstance(doc, list) and doc:
        for i, v in enumerate(doc):
            yield from _leaf_paths(v, prefix + (i,))
    else:
        yield prefix


def _dump(doc) -> str:
    # yaml cannot write 10**400 as a number; write it as YAML would read it back
    class D(yaml.SafeDumper):
        pass

    def big_int(dumper, v):
        return dumper.represent_scalar("tag:yaml.org,2002:int", str(v))
    D.add_representer(int, big_int)
    return yaml.dump(doc, Dumper=D, allow_unicode=True, sort_keys=False)


# ----------------------------------------------------------------------------- corpus

class Corpus:
    """Writes hostile files into ``folder`` and returns the cases that use them. ``ref``:
    the reference knowledge base (cases that must not change it use it as --db);
    ``scratch``: a knowledge base builds that may succeed write into."""

    def __init__(self, folder: Path, ref: Reference, rng: random.Random):
        self.dir = Path(folder)
        self.dir.mkdir(parents=True, exist_ok=True)
        self.ref, self.rng = ref, rng
        self.scratch = str(self.dir / "scratch.db")
        # questions that may be valid derive and store routes: they ask a copy
        self.copy = str(self.dir / "copy.db")
        if not os.path.exists(self.copy):
            shutil.copyfile(ref.db, self.copy)
        self.n = 0
        self.ann = yaml.safe_load((EXAMPLE / "office.yaml").read_text())
        self.png = str(EXAMPLE / "office.png")

    def file(self, suffix: str, data: bytes | str) -> str:
        self.n += 1
        p = self.dir / f"f{self.n:05d}{suffix}"
        p.write_bytes(data.encode() if isinstance(data, str) else data)
        return str(p)

    def build(self, kind, plan, *extra, names=None, expect="error", db=None, **kw) -> Case:
        # a build that may succeed writes into the scratch knowledge base, never the reference
        db = db or (self.ref.db if expect == "error" and self.rng.random() < 0.5 else self.scratch)
        return Case(kind, ["build", plan, *extra, "--db", db, "-q"], names=names or plan,
                    expect=expect, **kw)

    # -- images
    def images(self, n: int) -> list[Case]:
        rng, out = self.rng, []
        good = Path(self.png).read_bytes()
        ann = self.file(".yaml", _dump(dict(self.ann, image=None, rooms=[], doors=[],
                                            entrances=[])))
        for _ in range(n):
            r = rng.random()
            if r < 0.25:  # truncated: decoders may give up or return part of the picture
                cut = rng.randrange(1, len(good))
                p = self.file(".png", good[:cut])
                out.append(self.build("image/truncated", p, "--annotations", ann, expect="any"))
            elif r < 0.45:  # random bytes behind a real signature
                sig = rng.choice([b"\x89PNG\r\n\x1a\n\0\0\0\rIHDR", b"\xff\xd8\xff\xe0",
                                  b"II*\0", b"MM\0*", b"P5\n", b"P6 ", b"BM", b"GIF89a", b""])
                body = bytes(rng.randrange(256) for _ in range(rng.randrange(0, 600)))
                p = self.file(".png", sig + body)
                out.append(self.build("image/garbage", p, "--annotations", ann, expect="any"))
            elif r < 0.6:  # header bombs: pixels or decoded bytes over the limits
                w, h, depth, ctype = rng.choice([
                    (12000, 12000, 16, 6), (100000, 100000, 8, 0), (2 ** 31 - 1, 2 ** 31 - 1, 8, 0),
                    (1, 2 ** 31, 8, 0), (0, 0, 8, 0), (30000, 30000, 8, 2), (65535, 65535, 16, 6),
                    (20000, 20000, 8, 0), (12000, 12000, 16, 2)])
                p = self.file(".png", png_header(w, h, depth, ctype))
                # in a child: its peak memory shows nothing near the decoded size was held
                out.append(self.build("image/bomb", p, "--annotations", ann, child=True))
            elif r < 0.7:  # a real image that is noise: builds or is refused, never crashes
                w, h = rng.randrange(1, 200), rng.randrange(1, 200)
                p = self.file(".png", noise_png(rng, w, h, rng.choice([1, 3, 4])))
                out.append(self.build("image/noise", p, "--annotations", ann, expect="any"))
            elif r < 0.8:  # other headers that lie
                data = rng.choice([
                    b"\xff\xd8\xff\xc0\x00\x11\x08\xff\xff\xff\xff\x03" + b"\0" * 20,
                    b"BM" + b"\0" * 16 + struct.pack("<ii", 100000, -100000) + b"\0\0\x20\0" + b"\0" * 30,
                    b"P5\n99999 99999\n65535\n", b"P4\n-5 -5\n", b"P2\n# only\n",
                    b"II*\0" + struct.pack("<I", 8) + struct.pack("<H", 2) +
                    struct.pack("<HHII", 256, 4, 1, 10 ** 9) + struct.pack("<HHII", 257, 4, 1, 10 ** 9),
                    b"II*\0" + struct.pack("<I", 10 ** 8)])
                p = self.file(".png", data)
                out.append(self.build("image/lying-header", p, "--annotations", ann))
            else:  # empty file, directory, device, missing, a FIFO (child), a loop
                what = rng.randrange(6)
                if what == 0:
                    p = self.file(".png", b"")
                elif what == 1:
                    self.n += 1
                    p = str(self.dir / f"d{self.n:05d}.png")
                    os.makedirs(p, exist_ok=True)
                elif what == 2:
                    p = "/dev/zero"
                elif what == 3:
                    p = str(self.dir / "missing.png")
                elif what == 4:
                    self.n += 1
                    p = str(self.dir / f"fifo{self.n:05d}.png")
                    if not os.path.exists(p):
                        os.mkfifo(p)
                    out.append(self.build("image/fifo", p, "--annotations", ann, child=True))
                    continue
                else:
                    self.n += 1
                    p = str(self.dir / f"loop{self.n:05d}.png")
                    if not os.path.lexists(p):
                        os.symlink(p, p)
                out.append(self.build("image/not-a-file", p, "--annotations", ann))
        return out

    # -- annotation YAML
    def annotations(self, n: int) -> list[Case]:
        rng, out = self.rng, []
        numeric = [("scale", "m_per_px"), ("rooms", 0, "label_px", 0), ("rooms", 1, "label_px", 1),
                   ("doors", 0, "centre_px", 0), ("doors", 0, "width_m"),
                   ("entrances", 0, "px", 1), ("robot_radius_m",)]
        doc = copy.deepcopy(self.ann)
        doc.setdefault("doors", [{"centre_px": [170.0, 136.0], "width_m": 0.9}])
        doc.setdefault("entrances", [{"name": "entrance", "px": [33.5, 158.0]}])
        doc.setdefault("robot_radius_m", 0.25)
        for _ in range(n):
            r = rng.random()
            d = copy.deepcopy(doc)
            if r < 0.35:  # a hostile number where a number is expected: refused
                path = rng.choice(numeric)
                # nonsense wherever it is put: 0 and 1e-300 are fine pixels, so not here
                v = rng.choice([math.nan, math.inf, -math.inf, 1e300, -1e300, -1.0, 10 ** 400,
                                -50, 100000, 5000.5])
                _set_path(d, path, v)
                a = self.file(".yaml", _dump(d))
                out.append(Case("annotations/number", ["build", self.png, "--annotations", a,
                                "--db", self.ref.db, "-q"], names=a))
            elif r < 0.55:  # any hostile value anywhere: refused or built, never a crash
                path = rng.choice(list(_leaf_paths(d)))
                _set_path(d, path, rng.choice(BAD_VALUES))
                a = self.file(".yaml", _dump(d))
                out.append(Case("annotations/value", ["build", self.png, "--annotations", a,
                                "--db", self.scratch, "-q"], names=a, expect="any"))
            elif r < 0.65:  # names with control characters: refused
                i = rng.randrange(len(d["rooms"]))
                d["rooms"][i]["name"] = rng.choice(["\x1b[2J", "a\nb", "x\x00y", "\x9b31m", "\x7f"])
                a = self.file(".yaml", _dump(d))
                out.append(Case("annotations/control", ["build", self.png, "--annotations", a,
                                "--db", self.ref.db, "-q"], names=a))
            elif r < 0.8:  # random bytes flipped in the text
                t = bytearray(_dump(d).encode())
                for _ in range(rng.randrange(1, 6)):
                    t[rng.randrange(len(t))] = rng.randrange(256)
                a = self.file(".yaml", bytes(t))
                out.append(Case("annotations/bytes", ["build", self.png, "--annotations", a,
                                "--db", self.scratch, "-q"], names=a, expect="any"))
            else:  # structure: bombs, depth, size, counts, tags, empty outlines
                what = rng.randrange(10)
                if what == 0:
                    text = alias_bomb(rng.randrange(6, 10), rng.randrange(6, 10))
                elif what == 1:
                    text = deep_yaml(rng.choice([100, 1000, 50000]), flow=rng.random() < 0.5)
                elif what == 2:
                    text = "rooms:\n" + "".join(
                        f"  - {{name: r{i}, label_px: [{i % 700}, {i % 600}]}}\n"
                        for i in range(MAX_ROOMS_PROBE))
                elif what == 3:
                    text = _dump(dict(d, doors=[{"centre_px": [i % 700, 136]} for i in range(5000)]))
                elif what == 4:
                    text = "!!python/object/apply:os.system ['echo pwned']\n"
                elif what == 5:
                    text = _dump(dict(d, rooms=[{"name": "x", "polygon_px": []}]))
                elif what == 6:
                    text = _dump(dict(d, rooms=[{"name": "x", "polygon_px": [[1, 1]]}]))
                elif what == 7:
                    text = "a: &a [*a]\n"
                elif what == 8:
                    text = _dump(dict(d, entrances=[{"name": f"e{i}", "px": [34, 157.5]}
                                                    for i in range(150)]))
                else:
                    text = "scale: {m_per_px: 0.05}\n# " + "x" * (5 << 20) + "\n"
                a = self.file(".yaml", text)
                out.append(Case("annotations/structure", ["build", self.png, "--annotations", a,
                                "--db", self.ref.db, "-q"], names=a))
        return out

    # -- ROS map YAML
    def map_yamls(self, n: int) -> list[Case]:
        rng, out = self.rng, []
        img = self.file(".png", Path(self.png).read_bytes())
        base = {"image": os.path.basename(img), "resolution": 0.05, "origin": [0.0, 0.0, 0.0],
                "negate": 0, "occupied_thresh": 0.65, "free_thresh": 0.196}
        for _ in range(n):
            d = copy.deepcopy(base)
            key = rng.choice(list(base))
            if key == "origin":
                d["origin"][rng.randrange(3)] = rng.choice(BAD_NUMBERS[:5] + [1e7])
            elif key == "image":
                d["image"] = rng.choice(["", "missing.png", "/dev/zero", ".", "a\x00b", None, 7])
            elif key == "negate":
                d["negate"] = rng.choice([2, -1, "yes", 0.5, math.nan])
            else:
                v = rng.choice(BAD_NUMBERS + ["0.05", None])
                if key == "free_thresh" and v == 0:
                    v = 1.5
                d[key] = v
            if rng.random() < 0.2:
                del d[key]
            m = self.file(".yaml", _dump(d))
            # a bad image may be named itself rather than the YAML that names it
            image = d.get("image") if isinstance(d.get("image"), str) else None
            # (and a map of only occupied cells, from thresholds in range, names its image)
            names = (m, image, str(Path(m).parent)) if key == "image" and image else (m, img)
            out.append(self.build("map-yaml", m, names=names, db=self.ref.db))
        return out

    # -- Open-RMF building YAML (the reader is being rewritten: issue 10)
    def buildings(self, n: int) -> list[Case]:
        rng, out = self.rng, []
        img = os.path.basename(self.file(".png", Path(self.png).read_bytes()))
        good = {"levels": {"L1": {"drawing": {"filename": img}, "elevation": 0,
                                  "vertices": [[33.5, 158.0, 0, "entrance"], [100, 100, 0, ""],
                                               [120, 100, 0, ""]],
                                  "measurements": [[1, 2, {"distance": [3, 1.0]}]],
                                  "doors": [[1, 2, {"name": [1, "D1"], "type": [1, "hinged"]}]]}}}
        bad = [{"levels": {"L1": {"drawing": "L.png"}}}, {"levels": {"L1": {"drawing": {}}}},
               {"levels": []}, {"levels": {"L1": None}}, {"levels": {"L1": {"drawing": {"filename": img},
                                                                          "vertices": [[1]]}}}]
        for _ in range(n):
            if rng.random() < 0.4:
                d = copy.deepcopy(rng.choice(bad))
            else:
                d = copy.deepcopy(good)
                lv = d["levels"]["L1"]
                what = rng.randrange(5)
                if what == 0:
                    lv["vertices"][0] = [-1000, -1000, 0, "outside"]
                elif what == 1:
                    lv["doors"][0][rng.randrange(2)] = rng.choice([99, -1, "a", None])
                elif what == 2:
                    lv["measurements"][0][2] = {"distance": [3, rng.choice(BAD_NUMBERS)]}
                elif what == 3:
                    lv["vertices"][1] = [rng.choice(BAD_NUMBERS), 5]
                else:
                    lv["doors"] = [[1, 2, 3]] * 3 + [7]
            b = self.file(".building.yaml", _dump(d))
            out.append(self.build("rmf", b, names=b, db=self.ref.db))
        return out

    # -- rule files
    def rules(self, n: int) -> list[Case]:
        from kbs.rulebase import default_rules_dir

        rng, out = self.rng, []
        src = default_rules_dir()
        edits = [("routing.toml", "tolerance = 1.25", "tolerance = {}"),
                 ("routing.toml", "merge_within_m = ", None),
                 ("policies.toml", "penalty_factor = ", None),
                 ("policies.toml", "penalty_m = ", None),
                 ("profiles.toml", "min_clear_width_m = ", None)]
        for _ in range(n):
            self.n += 1
            d = self.dir / f"rules{self.n:05d}"
            shutil.copytree(src, d)
            what = rng.random()
            name = rng.choice([e[0] for e in edits])
            p = d / name
            text = p.read_text()
            if what < 0.45:  # a number that is not finite or out of range
                v = rng.choice(["nan", "inf", "-inf", "+nan", "1e300", "-1", "9" * 400])
                lines = text.splitlines()
                keys = [i for i, ln in enumerate(lines) if any(
                    ln.strip().startswith(k) for k in ("tolerance", "merge_within_m",
                                                        "penalty_factor", "penalty_m",
                                                        "min_clear_width_m"))]
                if not keys:
                    continue
                i = rng.choice(keys)
                key = lines[i].split("=")[0].strip()
                lines[i] = f"{key} = {v}"
                p.write_text("\n".join(lines) + "\n")
                expect = "error"
            elif what < 0.6:  # a text with control characters
                p = d / "directions.toml"
                text = p.read_text()
                p.write_text(text.replace('start = "', 'start = "\\u001b[2J', 1)
                             if rng.random() < 0.5 else text.replace('start = "', 'start = "a\\nb', 1))
                expect = "error"
            elif what < 0.75:  # bytes: not UTF-8, random flips
                t = bytearray(text.encode())
                for _ in range(rng.randrange(1, 5)):
                    t[rng.randrange(len(t))] = rng.randrange(128, 256)
                p.write_bytes(bytes(t))
                expect = "any"
            elif what < 0.85:  # deep nesting, size
                p.write_bytes(rng.choice([deep_toml(50000), deep_toml(500),
                                          ("# " + "x" * (2 << 20) + "\n" + text)]).encode())
                expect = "error"
            else:  # not a regular file where a rule file must be
                p.unlink()
                if rng.random() < 0.5:
                    os.mkfifo(p)
                else:
                    p.mkdir()
                expect = "error"
            names = str(p)
            cmd = rng.choice([["rules", "check", "--rules", str(d)],
                              ["ask", QUESTION, "--db", self.copy, "--rules", str(d)],
                              ["route", "--from", "entrance", "--to", "101", "--db", self.copy,
                               "--rules", str(d)]])
            out.append(Case("rules", cmd, names=names if cmd[0] != "rules" or expect == "error"
                            else None, expect=expect, child=p.is_fifo()))
        return out

    # -- questions, places, outputs against the reference knowledge base
    def questions(self, n: int) -> list[Case]:
        rng, out = self.rng, []
        db = self.ref.db
        texts = ["", " ", "\x1b[2J", "how do I reach \x1b[31mlobby", "how do I reach " + "9" * 100000,
                 "where is '; DROP TABLE plans; --", "how do I reach {origin.__class__}",
                 "how do I reach %s%s%s", "how do I reach lobby from lobby", "\udcff",
                 "where is \u202e101", "how do I reach 101 from " * 500]
        for _ in range(n):
            r = rng.random()
            if r < 0.35:
                q = rng.choice(texts) if rng.random() < 0.5 else "".join(
                    chr(rng.choice([rng.randrange(32, 127), rng.randrange(0, 32),
                                    rng.randrange(0x80, 0x800)])) for _ in range(rng.randrange(0, 80)))
                out.append(Case("ask/text", ["ask", q, "--db", self.copy] +
                                rng.choice([[], ["--json"]]), expect="any"))
            elif r < 0.4:  # bytes that are not UTF-8 (a shell passes them as they are)
                raw = bytes(rng.randrange(0x80, 0x100) for _ in range(rng.randrange(1, 6)))
                text = os.fsdecode(b"how do I reach " + raw)
                cmd = rng.choice([["ask", text], ["route", "--from", os.fsdecode(raw), "--to", "101"],
                                  ["ask", QUESTION, "--plan", os.fsdecode(raw)]])
                try:
                    text.encode("utf-8")
                    expect = "any"
                except UnicodeEncodeError:
                    expect = "error"
                out.append(Case("ask/bytes", cmd + ["--db", db], names="UTF-8"
                                if expect == "error" and cmd[1] != QUESTION else None,
                                expect=expect))
            elif r < 0.55:
                a = rng.choice(["nan", "inf", "-1e300", "1e300", "99999", "-5", "x", "1e309"])
                b = rng.choice(["nan", "0", "-inf", "1e300", "100000"])
                place = rng.choice([f"px:{a},{b}", f"m:{a},{b}", f"px:{a}", "px:", "m:,"])
                args = ["route", "--from", place, "--to", "101"] if rng.random() < 0.5 else \
                    ["route", "--from", "entrance", "--to", place]
                out.append(Case("route/point", args + ["--db", db], expect="error"))
            elif r < 0.75:  # outputs: a missing folder, a directory, a device, a read-only place
                target = rng.choice([str(self.dir / "no" / "such" / "dir" / "x.png"),
                                     str(self.dir), "/proc/cogmap_x.png", "/dev/null/x.png",
                                     "/sys/x.png", str(self.dir / "a_file.png" / "x.png")])
                Path(self.dir / "a_file.png").write_bytes(b"x")
                cmd = rng.choice([["ask", QUESTION, "--png", target],
                                  ["render", "-o", target],
                                  ["export", "rooms", "--format", "png", "-o", target],
                                  ["export", "graph", "--format", "geojson", "-o", target],
                                  ["route", "--from", "entrance", "--to", "101", "--png", target]])
                out.append(Case("output", cmd + ["--db", db], names=target.rsplit("/", 1)[0]
                                if target != str(self.dir) else target))
            else:
                cmd = rng.choice([["ask", QUESTION, "--plan", "\x1b[31mnope"],
                                  ["ask", QUESTION, "--profile", "ghost"],
                                  ["export", "graph", "-o", "-", "--level", "\x00"],
                                  ["render", "-o", str(self.dir / "r.png"), "--zoom", "99999"],
                                  ["render", "-o", str(self.dir / "r.png"), "--from", "a"],
                                  ["rules", "init", str(EXAMPLE / "office.png")],
                                  ["rules", "show", "\x1b[2J"],
                                  ["build", self.png, "--annotations", str(EXAMPLE / "office.yaml"),
                                   "--robot-radius", rng.choice(["nan", "inf", "-1", "1e300", "x"])],
                                  ["build", self.png, "--name", "\x1b]0;pwn\x07"],
                                  ["build", self.file(".png", Path(self.png).read_bytes()),
                                   "--name", "office", "--annotations",
                                   str(EXAMPLE / "office.yaml")]])
                out.append(Case("flags", cmd + ([] if cmd[0] == "rules" else ["--db", db]),
                                names=None))
        return out

    # -- databases
    def databases(self, n: int) -> list[Case]:
        rng, out = self.rng, []
        for _ in range(n):
            self.n += 1
            p = str(self.dir / f"db{self.n:05d}.sqlite")
            what = rng.randrange(9)
            if what == 0:  # someone else's SQLite file
                con = sqlite3.connect(p)
                con.execute("CREATE TABLE invoices (id INTEGER PRIMARY KEY, total REAL)")
                con.execute("INSERT INTO invoices VALUES (1, 9.5)")
                con.commit()
                con.close()
            elif what == 1:  # truncated copy of the reference
                data = Path(self.ref.db).read_bytes()
                Path(p).write_bytes(data[:rng.randrange(1, len(data))])
            elif what == 2:  # bytes flipped in a copy
                data = bytearray(Path(self.ref.db).read_bytes())
                for _ in range(rng.randrange(1, 30)):
                    data[rng.randrange(100, len(data))] = rng.randrange(256)
                Path(p).write_bytes(bytes(data))
            elif what in (3, 4):  # a bad JSON or PNG blob
                shutil.copyfile(self.ref.db, p)
                con = sqlite3.connect(p)
                if what == 3:
                    table, col = rng.choice([("routes", "nodes"), ("edges", "polyline_px"),
                                             ("spaces", "aliases"), ("doors", "tags"),
                                             ("routes", "waypoints_px")])
                    con.execute(f"UPDATE {table} SET {col} = ?", (rng.choice(
                        ["{", "5", "null", "[[1]]", "\"x\"", "[1, [2, 3]]"]),))
                else:
                    con.execute("UPDATE images SET data = ?", (rng.choice(
                        [b"", b"\x89PNG\r\n\x1a\n", b"\x89PNG\r\n\x1a\n\0\0\0\rIHDR" + b"\xff" * 30,
                         png_header(100000, 100000, 16, 0)]),))
                con.commit()
                con.close()
            elif what == 5:  # a newer schema
                shutil.copyfile(self.ref.db, p)
                con = sqlite3.connect(p)
                con.execute("INSERT INTO schema_version VALUES (999, 'future', 'x')")
                con.commit()
                con.close()
            elif what == 6:
                Path(p).write_bytes(rng.choice([b"", b"SQLite format 3\0" + b"\0" * 84,
                                                bytes(rng.randrange(256) for _ in range(4096))]))
            elif what == 7:
                if rng.random() < 0.5:
                    os.makedirs(p, exist_ok=True)
                else:
                    os.mkfifo(p)
            else:
                p = rng.choice(["sqlite://", "sqlite:///:memory:", f"sqlite:///{self.ref.db}?mode=ro"])
            is_url = p.startswith("sqlite:")
            before = None if is_url or not os.path.isfile(p) else _sha(p)
            cmd = rng.choice([["ask", QUESTION, "--json"], ["route", "--from", "entrance", "--to", "101"],
                              ["export", "graph", "-o", "-"], ["render", "-o", str(self.dir / "r.png")],
                              ["export", "rooms", "-o", str(self.dir / "r.png")],
                              ["build", str(EXAMPLE / "office.yaml"), "-q"]])
            expect = "any" if what in (1, 2, 3, 4, 6) or is_url and "mode=ro" in p and cmd[0] != "build" \
                else "error"
            out.append(Case("db", cmd + ["--db", p], names=None if is_url else p, expect=expect,
                            unchanged=(p, before) if what in (0, 5) else None))
        return out


MAX_ROOMS_PROBE = 2500


def corpus(folder: Path, ref: Reference, seed: int, scale: float = 1.0) -> list[Case]:
    """About ``560 * scale`` cases of every family, from ``seed``."""
    c = Corpus(folder, ref, random.Random(seed))
    k = lambda n: max(1, int(round(n * scale)))  # noqa: E731
    return (c.images(k(110)) + c.annotations(k(150)) + c.map_yamls(k(50)) + c.buildings(k(25))
            + c.rules(k(60)) + c.questions(k(110)) + c.databases(k(60)))
