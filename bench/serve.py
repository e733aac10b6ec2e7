"""``python -m bench serve``: ``cogmap serve`` under N concurrent clients on the loopback.

    python -m bench serve                       # builds a generated plan, 50 clients, 10 s
    python -m bench serve --db knowledge.db --clients 50 --seconds 10 --think-ms 100

Starts ``cogmap serve --port 0`` (a free port on 127.0.0.1; nothing else is ever addressed)
twice: with its answer cache (the default) and with ``--cache 0`` (every request resolves
the names and reads the stored route from the knowledge base). Each run, N clients (asyncio
connections, HTTP/1.1 keep-alive, each waiting for its answer and then ``--think-ms``, as
a person reads, before asking again; 0 = as fast as the server answers) ask
``/api/route?to=ROOM`` for random rooms (the entrance's routes, stored by ``cogmap build``)
and, in the same run and server, the bare static endpoint ``/api/ping`` (the framework's own
cost). First, the floor: the same clients against uvicorn alone answering a constant (no
application), which is what the loopback, the HTTP server and the clients sharing the cores
cost. Bounded: at most ``--seconds`` per phase and ``--max-requests`` per client. Prints
requests/s, p50/p95/p99 latency and the CPU the server process and the clients used (share
of one core) per phase (markdown for docs/benchmarks.md).
"""

from __future__ import annotations

import argparse
import asyncio
import json
import os
import platform
import random
import re
import subprocess
import sys
import tempfile
import threading
import time
import urllib.parse
import urllib.request
from pathlib import Path

HOST = "127.0.0.1"  # loopback only


def _build(folder: Path) -> Path:
    """A generated ``floor`` plan built into a knowledge base (routes from the entrance)."""
    db = folder / "kb.db"
    py = [sys.executable, "-m", "kbs"]
    subprocess.run(py + ["synth", "floor", "-o", str(folder / "plan")], check=True,
                   capture_output=True)
    png = next((folder / "plan").glob("*.png"))
    notes = png.with_suffix(".yaml")
    args = ["--annotations", str(notes)] if notes.exists() else []
    subprocess.run(py + ["build", str(png), *args, "--db", str(db), "-q"], check=True,
                   capture_output=True)
    return db


def _start(db: Path, extra: list[str]) -> tuple[subprocess.Popen, int]:
    proc = subprocess.Popen([sys.executable, "-m", "kbs", "serve", "--db", str(db), "--port", "0",
                             *extra], stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        line = proc.stderr.readline()
        m = re.search(r"http://127\.0\.0\.1:(\d+)/", line)
        if m:
            threading.Thread(target=proc.stderr.read, daemon=True).start()  # never a full pipe
            return proc, int(m.group(1))
        if proc.poll() is not None:
            raise SystemExit(f"cogmap serve exited: {line}{proc.stderr.read()}")
    proc.kill()
    raise SystemExit("cogmap serve did not start within 60 s")


# The floor: uvicorn (same options as `cogmap serve`) with an ASGI app that answers a
# constant at once: what the loopback, the HTTP server and these clients cost on this
# machine with no application at all.
_FLOOR = """
import socket, sys, uvicorn
async def app(scope, receive, send):
    if scope["type"] != "http":
        return
    await send({"type": "http.response.start", "status": 200,
                "headers": [(b"content-type", b"application/json"), (b"content-length", b"11")]})
    await send({"type": "http.response.body", "body": b'{"ok":true}'})
sock = socket.socket(); sock.bind(("127.0.0.1", 0)); sock.listen(2048)
print(f"floor: http://127.0.0.1:{sock.getsockname()[1]}/", file=sys.stderr, flush=True)
uvicorn.Server(uvicorn.Config(app, log_level="warning", access_log=False,
                              lifespan="off")).run(sockets=[sock])
"""


def _start_floor() -> tuple[subprocess.Popen, int]:
    proc = subprocess.Popen([sys.executable, "-c", _FLOOR], stderr=subprocess.PIPE, text=True)
    line = proc.stderr.readline()
    m = re.search(r"http://127\.0\.0\.1:(\d+)/", line)
    if not m:
        proc.kill()
        raise SystemExit(f"the floor server did not start: {line}{proc.stderr.read()}")
    threading.Thread(target=proc.stderr.read, daemon=True).start()
    return proc, int(m.group(1))


def _cpu_s(pid: int) -> float:
    """CPU seconds (user + system) a process has used (Linux /proc; nan elsewhere)."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError, IndexError):
        return float("nan")


def _measured(pid: int, port: int, paths, clients, seconds, max_requests, think_s) -> dict:
    """One phase, with the CPU the server process and these clients used meanwhile (as a
    share of one core over the phase's wall time)."""
    s0, c0, t0 = _cpu_s(pid), time.process_time(), time.perf_counter()
    r = asyncio.run(_phase(port, paths, clients, seconds, max_requests, think_s))
    wall = time.perf_counter() - t0
    r["server_cpu"] = (_cpu_s(pid) - s0) / wall
    r["client_cpu"] = (time.process_time() - c0) / wall
    return r


def _targets(port: int) -> list[str]:
    """``/api/route?to=...`` for every room (with its level in a building)."""
    def get(path):
        with urllib.request.urlopen(f"http://{HOST}:{port}{path}", timeout=60) as r:
            return json.loads(r.read())

    paths = []
    for b in get("/api/buildings"):
        many = len(b["levels"]) > 1
        for lv in b["levels"]:
            for p in get(f"/api/plans/{urllib.parse.quote(lv['plan'])}/places"):
                if p["kind"] == "room":
                    to = f"{p['name']} on {lv['level']}" if many else p["name"]
                    paths.append("/api/route?" + urllib.parse.urlencode(
                        {"to": to, "plan": lv["plan"]}))
    return paths


async def _client(port: int, paths: list[str], until: float, max_requests: int,
                  lat: list[float], errors: list[str], seed: int, think_s: float) -> None:
    rnd = random.Random(seed)
    reader, writer = await asyncio.open_connection(HOST, port)
    await asyncio.sleep(rnd.uniform(0, think_s))   # clients do not start in lockstep
    try:
        for i in range(max_requests):
            if i and think_s:
                await asyncio.sleep(think_s)
            if time.perf_counter() >= until:
                break
            path = rnd.choice(paths)
            t0 = time.perf_counter()
            writer.write(f"GET {path} HTTP/1.1\r\nHost: {HOST}\r\n\r\n".encode())
            head = await reader.readuntil(b"\r\n\r\n")
            status = int(head.split(b" ", 2)[1])
            length = int(re.search(rb"(?i)content-length:\s*(\d+)", head).group(1))
            await reader.readexactly(length)
            lat.append(time.perf_counter() - t0)
            if status != 200:
                errors.append(f"{status} {path}")
    finally:
        writer.close()


async def _phase(port: int, paths: list[str], clients: int, seconds: float,
                 max_requests: int, think_s: float) -> dict:
    lat: list[float] = []
    errors: list[str] = []
    t0 = time.perf_counter()
    until = t0 + seconds
    await asyncio.gather(*(_client(port, paths, until, max_requests, lat, errors, i, think_s)
                           for i in range(clients)))
    wall = time.perf_counter() - t0
    lat.sort()

    def pct(q):
        return lat[min(len(lat) - 1, int(q * len(lat)))] * 1000 if lat else float("nan")

    return {"requests": len(lat), "errors": len(errors), "rps": len(lat) / wall,
            "p50": pct(0.50), "p95": pct(0.95), "p99": pct(0.99),
            "max": lat[-1] * 1000 if lat else float("nan"), "first_error": errors[:1]}


def _derive_once(port: int, paths: list[str], clients: int) -> tuple[float, float, int]:
    """Routes the knowledge base does not hold (between two rooms), after one to warm the
    engine up: the time of one request alone, then of ``clients`` identical requests for
    another such route sent at once (derived once, the others wait for it)."""
    rooms = [urllib.parse.parse_qs(urllib.parse.urlparse(p).query) for p in paths]
    pair = [(rooms[i], rooms[-1 - i]) for i in range(3)]

    def path(a, b):
        return "/api/route?" + urllib.parse.urlencode({"from": a["to"][0], "to": b["to"][0],
                                                      "plan": a["plan"][0]})

    def get(p):
        t0 = time.perf_counter()
        urllib.request.urlopen(f"http://{HOST}:{port}{p}", timeout=120).read()
        return (time.perf_counter() - t0) * 1000

    get(path(*pair[0]))          # the first derivation imports the engine: not counted
    alone = get(path(*pair[1]))
    lat: list[float] = []
    errors: list[str] = []
    asyncio.run(_phase_once(port, path(*pair[2]), clients, lat, errors))
    return alone, max(lat) * 1000, len(errors)


async def _phase_once(port, path, clients, lat, errors):
    until = time.perf_counter() + 120
    await asyncio.gather(*(_client(port, [path], until, 1, lat, errors, i, 0.0)
                           for i in range(clients)))


def _line(label: str, what: str, r: dict) -> None:
    print(f"{label:16s} think {r['think']:5g} ms {what:44s} {r['requests']:7d} req "
          f"{r['rps']:8.0f}/s  p50 {r['p50']:6.1f} ms  p95 {r['p95']:6.1f} ms  "
          f"p99 {r['p99']:6.1f} ms  errors {r['errors']} {r['first_error']}  "
          f"cpu server {r['server_cpu']:.0%} client {r['client_cpu']:.0%}", flush=True)


def run(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(prog="python -m bench serve", description=__doc__.split("\n")[0])
    ap.add_argument("--db", help="knowledge base (default: build a generated floor plan)")
    ap.add_argument("--clients", type=int, default=50)
    ap.add_argument("--seconds", type=float, default=10.0, help="per phase (at most 60)")
    ap.add_argument("--max-requests", type=int, default=20000, help="per client and phase")
    ap.add_argument("--think-ms", type=float, nargs="+", default=[100.0, 0.0],
                    help="pause of a client between answer and next request; each value is "
                         "a phase (default: 100 ms as people reading, then 0: flat out)")
    a = ap.parse_args(argv)
    if not 1 <= a.clients <= 200 or not 0 < a.seconds <= 60 or min(a.think_ms) < 0:
        ap.error("--clients 1..200, --seconds up to 60, --think-ms 0 or more")
    tmp = tempfile.TemporaryDirectory(prefix="bench-serve-")
    db = Path(a.db) if a.db else _build(Path(tmp.name))
    print(f"# python -m bench serve {' '.join(argv)}".rstrip())
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True,
                            text=True, cwd=Path(__file__).parent).stdout.strip()
    print(f"# commit {commit or 'unknown'}; {platform.processor() or platform.machine()}")
    print(f"# {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, {platform.python_version()}, "
          f"{os.cpu_count()} cpus, load average {' '.join(f'{x:.2f}' for x in os.getloadavg())}; "
          f"{a.clients} clients, {a.seconds:g} s a phase")
    rows = []
    floor, fport = _start_floor()
    try:
        for think in a.think_ms:
            r = _measured(floor.pid, fport, ["/"], a.clients, a.seconds, a.max_requests,
                          think / 1000)
            r["think"] = think
            rows.append(("uvicorn alone", "constant (the floor: no application)", r))
            _line(*rows[-1])
    finally:
        floor.terminate()
        floor.wait(10)
    for label, extra in (("cache (default)", []), ("--cache 0", ["--cache", "0"])):
        proc, port = _start(db, extra)
        try:
            paths = _targets(port)
            for p in paths:  # every answer once: stored ones read, none derived
                urllib.request.urlopen(f"http://{HOST}:{port}{p}", timeout=120).read()
            for think, (what, ps) in ((t, w) for t in a.think_ms for w in (
                    ("/api/ping (bare, same server)", ["/api/ping"]),
                    (f"/api/route?to=ROOM ({len(paths)} rooms, random)", paths))):
                r = _measured(proc.pid, port, ps, a.clients, a.seconds, a.max_requests,
                              think / 1000)
                r["think"] = think
                rows.append((label, what, r))
                _line(*rows[-1])
            if not extra:
                once = _derive_once(port, paths, a.clients)
        finally:
            proc.terminate()
            proc.wait(10)
    print(f"# not stored (room to room, derived by the rule engine): one request alone "
          f"{once[0]:.0f} ms; {a.clients} identical requests at once, all answered in "
          f"{once[1]:.0f} ms (the slowest), {once[2]} errors")
    print(f"# load average at the end {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    print("\n| server | pause | endpoint | requests | requests/s | p50 ms | p95 ms | p99 ms | "
          "errors | server cpu | client cpu |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for label, what, r in rows:
        print(f"| {label} | {r['think']:g} ms | {what} | {r['requests']} | {r['rps']:.0f} | "
              f"{r['p50']:.1f} | {r['p95']:.1f} | {r['p99']:.1f} | {r['errors']} | "
              f"{r['server_cpu']:.0%} | {r['client_cpu']:.0%} |")
    tmp.cleanup()
    return 0
