"""``cogmap serve``: the web page and HTTP API over a knowledge base (docs/web.md).

    cogmap serve                          # ./knowledge.db on http://127.0.0.1:8000/
    cogmap serve --db kb.db --port 8080
    cogmap serve --host 0.0.0.0           # a kiosk network: listen beyond this machine

Read-only unless ``--allow-build``: answers the knowledge base lacks are derived by the rule
engine once and kept in the server's memory; with ``--allow-build`` they are also stored
in the knowledge base (as ``cogmap ask`` does) and an older schema is upgraded. The web
stack (FastAPI, uvicorn) is imported only here, so ``cogmap ask`` starts as fast as before.
Exit codes: 0 stopped, 2 bad input (no knowledge base: says how to build one).
"""

from __future__ import annotations

import sys

from kbs.commands import add_db_argument
from kbs.rulebase import add_rules_argument


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "serve", help="serve the page (pick a room, see the way) and the HTTP API",
        description="Start a web server over the knowledge base: a page per building "
                    "(level tabs, a search box, the route drawn on the plan, its steps and "
                    "why) and the JSON API of docs/web.md, with OpenAPI docs at /docs.")
    add_db_argument(p)
    p.add_argument("--host", default="127.0.0.1",
                   help="address to listen on (default 127.0.0.1: this machine only)")
    p.add_argument("--port", type=int, default=8000, help="port (default 8000; 0 = any free)")
    p.add_argument("--allow-build", action="store_true",
                   help="let the server write: store derived answers in the knowledge base "
                        "and upgrade an older schema (default: read-only)")
    p.add_argument("--cache", type=int, default=2048, metavar="N",
                   help="answers kept in memory (default 2048; 0 = read each one anew)")
    add_rules_argument(p)
    p.set_defaults(func=run)


def check_schema(url: str, allow_build: bool) -> None:
    """Refuse, when read-only, a SQLite knowledge base that opening would upgrade (a
    write); the file is opened read-only for the check."""
    import sqlite3

    from kbs import migrations
    from kbs.errors import UserError
    from kbs.store import _sqlite_path

    path = _sqlite_path(url)
    if allow_build or path is None:
        return
    import os

    if not os.path.exists(path):
        raise UserError(f"no knowledge base at {path}; build one with `cogmap build PLAN "
                        f"--db {path}` (or pass --db / set COGMAP_DB)")
    from urllib.parse import quote

    try:
        con = sqlite3.connect(f"file:{quote(path)}?mode=ro", uri=True)
        try:
            have = con.execute("SELECT max(version) FROM schema_version").fetchone()[0]
        finally:
            con.close()
    except sqlite3.DatabaseError:
        return  # the store says what is wrong with it
    if have is not None and have < migrations.HEAD:
        raise UserError(f"{path} has knowledge base schema {have}, this cogmap reads "
                        f"{migrations.HEAD}: upgrading writes, so start once with "
                        "--allow-build (or rebuild it)")


def run(args) -> int:
    from kbs.errors import UserError
    from kbs.store import database_url

    if not 0 <= args.port <= 65535:
        raise UserError(f"--port {args.port}: choose 0 to 65535")
    if args.cache < 0:
        raise UserError(f"--cache {args.cache}: choose 0 or more")
    url = database_url(args.db)
    check_schema(url, args.allow_build)
    import uvicorn

    from kbs.web.app import asgi, create_app

    app = create_app(args.db, allow_build=args.allow_build, rules_dir=args.rules,
                     cache_size=args.cache)
    sock = listen(args.host, args.port)
    config = uvicorn.Config(asgi(app), log_level="warning", access_log=False)
    server = uvicorn.Server(config)
    mode = "read-write (--allow-build)" if args.allow_build else "read-only"
    host, port = sock.getsockname()[:2]
    shown = f"[{host}]" if ":" in host else host
    print(f"cogmap serve: http://{shown}:{port}/ ({mode}; {app.state.service.url})",
          file=sys.stderr, flush=True)
    server.run(sockets=[sock])
    return 0


def listen(host: str, port: int):
    """A listening socket on ``host:port`` (port 0: a free one), or a one-line error."""
    import socket

    from kbs.errors import UserError

    try:
        family, kind, proto, _, addr = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM,
                                                          flags=socket.AI_PASSIVE)[0]
        sock = socket.socket(family, kind, proto)
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        sock.bind(addr)
        sock.listen(2048)
    except OSError as e:
        raise UserError(f"cannot listen on {host}:{port}: {e.strerror or e}; pass another "
                        "--port or --host") from None
    sock.set_inheritable(True)
    return sock
