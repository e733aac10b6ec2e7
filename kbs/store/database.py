"""Where the knowledge base is and the two ways of reading it.

A knowledge base is named by a SQLAlchemy URL; a plain path is a SQLite file. A SQLite
file is read with the standard library's ``sqlite3`` (so answering a question never imports
SQLAlchemy); any other URL, and every write, goes through SQLAlchemy. Both read paths run
the same SQL text with named parameters (``:name``) through a :class:`Reader`.
"""

from __future__ import annotations

import os
import sqlite3
from collections import namedtuple
from typing import Any

from kbs.errors import UserError

DEFAULT_DB = "knowledge.db"
ENV_DB = "COGMAP_DB"


def database_url(url: str | None = None) -> str:
    """The SQLAlchemy URL to use: ``url``, else ``$COGMAP_DB``, else ``./knowledge.db``.
    A plain path (no ``://``) is a SQLite file."""
    url = url or os.environ.get(ENV_DB) or DEFAULT_DB
    if "://" not in url:
        url = "sqlite:///" + os.path.abspath(os.path.expanduser(url))
    return url


def sqlite_path(url: str) -> str | None:
    """The file of a ``sqlite:///PATH`` URL (None for memory databases and other URLs)."""
    for prefix in ("sqlite:///", "sqlite+pysqlite:///"):
        if url.startswith(prefix):
            path = url[len(prefix):].split("?", 1)[0]
            return None if path in ("", ":memory:") else path
    return None


def check_location(url: str, path: str | None, *, create: bool, read_only: bool) -> None:
    """Refuse, with a :class:`UserError` saying what to do, what cannot be a knowledge base
    at ``url`` (SQLite file ``path``, None for other databases): a read-only URL for a build,
    a directory, a FIFO or device, a missing file for a reader. For a build (``create``),
    make the file's directory."""
    if create and read_only:
        raise UserError(f"{url}: the URL opens the knowledge base read-only "
                        "(mode=ro), so a build cannot store into it; drop '?mode=ro'")
    if path and os.path.isdir(path):
        raise UserError(f"{path} is a directory, not a knowledge base; pass --db FILE")
    if path and os.path.exists(path) and not os.path.isfile(path):
        raise UserError(f"{path} is not a regular file (a FIFO or device), not a "
                        "knowledge base; pass --db FILE")
    if path and not create and not os.path.exists(path):
        raise UserError(f"no knowledge base at {path}; run `cogmap build PLAN` first "
                        f"(or pass --db / set {ENV_DB})")
    if path and create:
        try:
            os.makedirs(os.path.dirname(path) or ".", exist_ok=True)
        except OSError as e:
            raise UserError(f"cannot create the knowledge base at {path}: "
                            f"{e.strerror}; pass another --db") from None


def url_params(url: str) -> dict[str, str]:
    """The query parameters of a URL (``?mode=ro&x=1`` -> ``{"mode": "ro", "x": "1"}``)."""
    query = url.split("?", 1)[1] if "?" in url else ""
    return dict(kv.partition("=")[::2] for kv in query.split("&") if kv)


_ROW_TYPES: dict[tuple[str, ...], type] = {}


def row_factory(cursor: sqlite3.Cursor, row: tuple) -> Any:
    """sqlite3 rows with attribute access by column name, like SQLAlchemy's Row."""
    fields = tuple(c[0] for c in cursor.description)
    cls = _ROW_TYPES.get(fields)
    if cls is None:
        cls = _ROW_TYPES[fields] = namedtuple("Row", fields, rename=True)
    return cls(*row)


class Reader:
    """Runs the read queries of one transaction: ``all``/``first``/``scalar`` with named
    parameters (``:name``); ``in_(name, values)`` expands a list parameter. ``run(sql,
    params)`` is the read path's own execute-and-fetch-all."""

    def __init__(self, run):
        self._run = run

    def all(self, sql: str, **params: Any) -> list:
        return self._run(sql, params)

    def first(self, sql: str, **params: Any) -> Any:
        rows = self._run(sql, params)
        return rows[0] if rows else None

    def scalar(self, sql: str, **params: Any) -> Any:
        row = self.first(sql, **params)
        return None if row is None else row[0]

    @staticmethod
    def in_(name: str, values: list, params: dict) -> str:
        keys = [f"{name}{i}" for i in range(len(values))]
        params.update(zip(keys, values))
        return "(" + ", ".join(f":{k}" for k in keys) + ")" if keys else "(NULL)"


def sqlite_transactions(engine) -> None:
    """Real transactions through SQLAlchemy too: pysqlite otherwise runs each SELECT on its
    own, and BEGIN IMMEDIATE for writers, so two builds never deadlock on the upgrade."""
    from sqlalchemy import event

    @event.listens_for(engine, "connect")
    def _connect(dbapi_conn, _record):  # noqa: ANN001
        dbapi_conn.isolation_level = None  # we issue BEGIN ourselves
        cur = dbapi_conn.cursor()
        cur.execute("PRAGMA foreign_keys=ON")
        # Persistent and a no-op once set: readers never wait for a rebuild's writer.
        cur.execute("PRAGMA journal_mode=WAL")
        cur.close()

    @event.listens_for(engine, "begin")
    def _begin(conn):  # noqa: ANN001
        mode = conn.get_execution_options().get("cogmap_begin", "")
        conn.exec_driver_sql(f"BEGIN {mode}".strip())
