"""The knowledge base: the cognitive map of every plan, its routes and their reasons, in SQL.

SQLAlchemy 2.0 models (:mod:`kbs.models`, one class a table, listed in
``docs/knowledge-base.md``) over any SQLAlchemy URL; by default the SQLite file
``./knowledge.db`` (or ``$COGMAP_DB``). The schema is versioned by :mod:`kbs.migrations`:
opening an older knowledge base upgrades it in place, in one transaction.

Guarantees the CLI relies on:

* :meth:`Store.save_plan` writes a whole plan (graph, facts, names, routes, firings,
  distances, label image) in ONE transaction, replacing any plan of the same name (with
  ``replace=False``, as ``cogmap build`` without ``--replace``, only one built from the
  same file). A build
  that raises or is killed before the commit leaves the previous knowledge base exactly as
  it was (SQLite's write-ahead log; nothing is written until everything is computed).
* Every read (:meth:`get_route`, :meth:`load_model`, ...) runs inside one read
  transaction, so a reader sees the plan before or after a concurrent rebuild, never a mix.
  SQLite runs in WAL mode, so readers are not blocked while a rebuild writes.
* Every value reaches SQL as a bound parameter: names with quotes, ``;`` or ``%`` are data.
* Nothing is written to a database that is not a cogmap knowledge base (refused before any
  write, so not even the WAL switch changes it), nor through a ``?mode=ro`` URL. A writer
  waits :data:`LOCK_TIMEOUT_S` for another writer, then says "another build is writing".
  Stored data that does not decode is reported as a damaged knowledge base, a constraint a
  write breaks as a cogmap bug (docs/reliability.md).

Writes go through SQLAlchemy Core on the models' tables. Reads are plain SQL with named
parameters, run by the standard library's ``sqlite3`` for a SQLite file (so answering a
question never imports SQLAlchemy, OpenCV, scipy or experta and ``cogmap ask`` stays fast)
and by SQLAlchemy for any other URL.

Where each part lives (this file is the one public API; import from ``kbs.store``):

* :mod:`~kbs.store.knowledge_base` the :class:`Store` and its methods;
* :mod:`~kbs.store.transactions` opening, migrating, one transaction at a time, errors;
* :mod:`~kbs.store.database` URLs, the two read paths (``sqlite3``, SQLAlchemy);
* :mod:`~kbs.store.reads` the read queries; :mod:`~kbs.store.place_search` forgiving names;
* :mod:`~kbs.store.writes` inserts and deletes in a write transaction;
* :mod:`~kbs.store.to_rows` / :mod:`~kbs.store.from_rows` facts and answers <-> rows (pure);
* :mod:`~kbs.store.columns` JSON text, points, times; :mod:`~kbs.store.labels_png` the
  label image's PNG codec; :mod:`~kbs.store.values` PlanInfo, Place, GraphNode.

Coordinates as in :mod:`cognitive_map`: ``col``/``row`` pixels (origin top-left),
``x``/``y`` map metres (y up). Lengths in metres, angles in degrees (positive right).
Lists (polylines, node sequences, tags, matched facts) are stored as JSON text.
"""

from __future__ import annotations

from kbs.store.columns import sqlite_text as _text
from kbs.store.database import DEFAULT_DB, ENV_DB, database_url
from kbs.store.database import sqlite_path as _sqlite_path
from kbs.store.knowledge_base import Store
from kbs.store.labels_png import decode_labels_png, encode_labels_png, png16_pixel, png_size
from kbs.store.columns import id_norm
from kbs.store.place_search import KIND_ORDER
from kbs.store.to_rows import model_rows as _model_rows
from kbs.store.transactions import LOCK_TIMEOUT_S
from kbs.store.values import GraphNode, Place, PlanInfo

# Also here for the callers that import them from kbs.store (the CLI's build and serve, tests):
# _text = columns.sqlite_text, _sqlite_path = database.sqlite_path, _model_rows =
# to_rows.model_rows. LOCK_TIMEOUT_S is read where it is defined: to change it (a test), set
# kbs.store.transactions.LOCK_TIMEOUT_S.

__all__ = ["DEFAULT_DB", "ENV_DB", "KIND_ORDER", "LOCK_TIMEOUT_S", "GraphNode", "Place",
           "PlanInfo", "Store", "database_url", "decode_labels_png", "encode_labels_png",
           "id_norm", "png16_pixel", "png_size"]

_MODEL_NAMES = {"Base", "T", "CHILD_TABLES", "RuleSet", "Plan", "Space", "PlaceName", "Door",
                "Node", "Edge", "Corridor", "Turning", "Junction", "Entrance", "Route",
                "RouteStep", "RouteCandidate", "RuleFiring", "Distance", "Image"}


def __getattr__(name: str):
    # The models live in kbs.models (importing SQLAlchemy); kbs.store.Plan etc. still work.
    if name in _MODEL_NAMES:
        from kbs import models
        return getattr(models, name)
    raise AttributeError(f"module 'kbs.store' has no attribute {name!r}")
