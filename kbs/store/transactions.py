"""Opening a knowledge base and running one transaction on it at a time.

:class:`Transactions` is the part of :class:`kbs.store.Store` that checks what the URL
names (refusing a directory, a FIFO, someone else's database, a read-only URL for a
build), upgrades an older schema in place (:mod:`kbs.migrations`), and gives one read
snapshot (:meth:`Transactions._read`, on ``sqlite3`` for a SQLite file) or one write
transaction (:meth:`Transactions._write`, on SQLAlchemy) at a time. Database errors become
a one-line :class:`UserError` saying what is wrong and what to do (docs/reliability.md).
"""

from __future__ import annotations

import functools
import os
import sqlite3
import struct
import threading
import zlib
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

from kbs import migrations
from kbs.errors import UserError
from kbs.store.database import (Reader, check_location, database_url, row_factory,
                                sqlite_path, sqlite_transactions, url_params)

#: Seconds a writer waits for another writer's lock before it gives up with "another
#: build is writing; retry" (a build's write transaction takes seconds, not minutes).
LOCK_TIMEOUT_S = 20.0


def unusable(where: str, e: BaseException) -> UserError:
    """The one-line error for a database error ``e`` of the knowledge base at ``where``:
    locked by another writer, a constraint a write broke (a cogmap bug), not writable, or
    not a usable database."""
    text = str(e)
    if "locked" in text or "busy" in text:
        return UserError(f"{where}: another build is writing this knowledge base (waited "
                         f"{LOCK_TIMEOUT_S:g} s); retry when it has finished")
    if "constraint failed" in text:  # a write the models refuse: not a broken database
        return UserError(f"{where}: cannot store the plan: {text}; the knowledge base is "
                         "unchanged (this is a cogmap bug: please report it with the plan)")
    if "readonly" in text or "read-only" in text:
        return UserError(f"{where}: cannot write the knowledge base ({text}); check its "
                         "permissions or pass another --db")
    return UserError(f"{where}: cannot use this knowledge base: {e}; pass "
                     "another --db or rebuild it")


def decoded(method):
    """A reading method that decodes stored JSON or PNG: data that does not decode (a
    damaged or hand-edited knowledge base) is a :class:`UserError` saying so, not a
    traceback."""
    @functools.wraps(method)
    def wrapper(self, *args, **kwargs):
        try:
            return method(self, *args, **kwargs)
        except UserError:
            raise
        except UnicodeEncodeError as e:  # text from outside that is not UTF-8, not our data
            raise UserError(f"a name asked for is not UTF-8 text ({e.reason}); give it in "
                            "UTF-8") from None
        except (ValueError, TypeError, KeyError, IndexError, AttributeError, zlib.error,
                struct.error) as e:
            if type(e).__name__ == "PlanError":
                raise
            raise UserError(f"{self.path or self.url}: the knowledge base holds damaged data "
                            f"({type(e).__name__}: {str(e)[:200]}); rebuild the plan with "
                            "`cogmap build` or pass another --db") from None
    return wrapper


class Transactions:
    """The knowledge base at ``url`` (see :func:`database_url`), opened.

    ``create=False`` (readers: ask, route) refuses to create a missing SQLite file and
    says to build first; ``create=True`` (build) creates it. Opening upgrades an older
    schema in place (:mod:`kbs.migrations`); a newer one is refused. SQLAlchemy is imported
    only to write, to migrate, or for a database other than a SQLite file.
    """

    def __init__(self, url: str | None = None, *, create: bool = True):
        self.url = database_url(url)
        self.create = create
        self._engine = None
        self._con: sqlite3.Connection | None = None
        self._lock = threading.RLock()
        self._snap: Reader | None = None   # the reader of an open snapshot()
        self._snap_thread: int | None = None
        self.path = sqlite_path(self.url)
        self.is_sqlite = self.path is not None or self.url.startswith("sqlite")
        params = url_params(self.url)
        #: ``?mode=ro`` (or ``immutable=1``): never written, not even a derived route
        self.read_only = params.get("mode") == "ro" or params.get("immutable") == "1"
        #: an in-memory SQLite database (gone when the process ends)
        self.in_memory = self.is_sqlite and self.path is None
        check_location(self.url, self.path, create=create, read_only=self.read_only)
        with self._errors():
            self._migrate()

    # -- connections -------------------------------------------------------------------

    @property
    def engine(self):
        """The SQLAlchemy engine (created on first use)."""
        if self._engine is None:
            import sqlalchemy as sa
            from sqlalchemy import exc as sa_exc

            kwargs: dict[str, Any] = {}
            if self.is_sqlite:
                kwargs["connect_args"] = {"timeout": LOCK_TIMEOUT_S}
            try:
                self._engine = sa.create_engine(self.url, **kwargs)
            except (sa_exc.ArgumentError, sa_exc.NoSuchModuleError, ImportError) as e:
                raise UserError(f"cannot use database URL {self.url!r}: {e}") from None
            if self.is_sqlite:
                sqlite_transactions(self._engine)
        return self._engine

    @contextmanager
    def _errors(self) -> Iterator[None]:
        try:
            yield
        except sqlite3.DatabaseError as e:
            raise unusable(self.path or self.url, e) from None
        except UnicodeDecodeError as e:  # text that is not UTF-8: a damaged database
            raise UserError(f"{self.path or self.url}: the knowledge base holds damaged text "
                            f"({e.reason} at byte {e.start}); rebuild it with `cogmap build` "
                            "or pass another --db") from None
        except Exception as e:  # SQLAlchemy's DatabaseError, without importing it here
            if type(e).__module__.startswith("sqlalchemy") and \
                    type(e).__name__ in ("DatabaseError", "OperationalError", "ProgrammingError",
                                         "InterfaceError", "IntegrityError"):
                raise unusable(self.path or self.url, getattr(e, "orig", e)) from None
            raise

    def _sqlite(self) -> sqlite3.Connection:
        if self._con is None:
            # isolation_level=None: we say BEGIN ourselves, so a read is one snapshot.
            # mode=ro: opened read-only, so reading can never change a byte of the file.
            target, uri = self.path, False
            if self.read_only:
                from urllib.parse import quote
                target, uri = f"file:{quote(os.path.abspath(self.path))}?mode=ro", True
            self._con = sqlite3.connect(target, timeout=LOCK_TIMEOUT_S, isolation_level=None,
                                        check_same_thread=False, uri=uri)
            self._con.row_factory = row_factory
        return self._con

    @contextmanager
    def _read(self) -> Iterator[Reader]:
        """One read transaction (a consistent snapshot); inside :meth:`snapshot`, that one."""
        if self._snap is not None and self._snap_thread == threading.get_ident():
            yield self._snap
            return
        with self._errors():
            if self.path is not None:
                with self._lock:
                    con = self._sqlite()
                    con.execute("BEGIN")
                    try:
                        yield Reader(lambda sql, p: con.execute(sql, p).fetchall())
                    finally:
                        con.execute("COMMIT")
            else:
                import sqlalchemy as sa

                with self.engine.connect() as conn, conn.begin():
                    yield Reader(lambda sql, p: conn.execute(sa.text(sql), p).all())

    @contextmanager
    def snapshot(self) -> Iterator["Transactions"]:
        """Make every read inside one read transaction: an answer that takes several reads
        (the plan, the place names, the entrance, the route) sees one version of the
        knowledge base even while a rebuild commits. Do not write inside it (store what it
        derived after it ends)."""
        if self._snap is not None and self._snap_thread == threading.get_ident():
            yield self
            return
        with self._read() as q:
            self._snap, self._snap_thread = q, threading.get_ident()
            try:
                yield self
            finally:
                self._snap, self._snap_thread = None, None

    @contextmanager
    def _write(self):
        """One SQLAlchemy write transaction; SQLite takes the write lock up front."""
        with self._errors(), \
                self.engine.connect().execution_options(cogmap_begin="IMMEDIATE") as conn, \
                conn.begin():
            yield conn

    def _migrate(self) -> None:
        """Upgrade the schema to :data:`kbs.migrations.HEAD` in one write transaction when
        it is older (nothing is written when it is current, or to a foreign database)."""
        have, count = None, 0
        if self.path is not None:
            try:
                with self._read() as q:
                    r = q.first("SELECT max(version) AS v, count(*) AS n FROM schema_version")
                    have, count = (r.v, r.n) if r is not None else (None, 0)
            except UserError as e:
                if "no such table" not in str(e):
                    raise
        if have == migrations.HEAD and count == len(migrations.MODULES):
            return
        if have is not None and have > migrations.HEAD:
            raise UserError(str(migrations.too_new(have)), path=self.path or self.url)
        if have is None and self.path is not None:
            with self._read() as q:
                tables = [r[0] for r in q.all("SELECT name FROM sqlite_master WHERE "
                                              "type = 'table'")]
            if tables:  # someone else's database: refused before anything is written
                raise UserError(f"{self.path}: this database is not a cogmap knowledge base "
                                f"(it has tables {', '.join(sorted(tables)[:5])} but no "
                                "schema_version); it is left unchanged; pass another --db")
            if not self.create:
                raise UserError(f"no knowledge base at {self.path} (an empty database); run "
                                "`cogmap build PLAN` first")
        if self.read_only:
            raise UserError(f"{self.path or self.url}: the knowledge base has schema version "
                            f"{have or 0} and needs upgrading to {migrations.HEAD}, which a "
                            "read-only URL (mode=ro) does not allow; open it once without "
                            "'?mode=ro'")
        with self._write() as conn:
            migrations.upgrade(conn)  # refuses a newer schema or a foreign database

    def close(self) -> None:
        with self._lock:
            if self._con is not None:
                self._con.close()
                self._con = None
        if self._engine is not None:
            self._engine.dispose()

    def __enter__(self) -> "Transactions":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def schema_version(self) -> int:
        with self._read() as q:
            return int(q.scalar("SELECT max(version) FROM schema_version") or 0)

    def integrity_check(self) -> str:
        """SQLite's ``PRAGMA integrity_check`` (``"ok"`` when sound); ``"ok"`` elsewhere."""
        if not self.is_sqlite:
            return "ok"
        with self._read() as q:
            return "\n".join(r[0] for r in q.all("PRAGMA integrity_check"))
