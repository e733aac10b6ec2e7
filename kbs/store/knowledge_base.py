"""The :class:`Store`: the knowledge base's one public interface, method by method.

Each method opens one transaction (or joins the open :meth:`Store.snapshot`) and hands
the work to a module named for it: :mod:`~kbs.store.reads` (SQL queries),
:mod:`~kbs.store.place_search` (forgiving names), :mod:`~kbs.store.writes` (inserts and
deletes) on rows that :mod:`~kbs.store.to_rows` prepared before the transaction opened.
Connections, migration and error messages are :class:`~kbs.store.transactions.Transactions`'.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import cognitive_map as pm
from kbs.answer import RouteAnswer
from kbs.names import normalize
from kbs.store import place_search, reads, to_rows, writes
from kbs.store.labels_png import png16_pixel
from kbs.store.transactions import Transactions, decoded
from kbs.store.values import GraphNode, Place, PlanInfo, plan_name


class Store(Transactions):
    """The knowledge base at ``url`` (see :func:`kbs.store.database_url`).

    ``create=False`` (readers: ask, route) refuses to create a missing SQLite file and
    says to build first; ``create=True`` (build) creates it. Opening upgrades an older
    schema in place (:mod:`kbs.migrations`); a newer one is refused. SQLAlchemy is imported
    only to write, to migrate, or for a database other than a SQLite file.
    """

    # -- plans -------------------------------------------------------------------------

    def plans(self) -> list[PlanInfo]:
        """Every plan, by name."""
        with self._read() as q:
            return reads.plans(q)

    def buildings(self) -> list[str]:
        """The names of the buildings whose levels the knowledge base holds."""
        with self._read() as q:
            return reads.buildings(q)

    def levels(self, building: str) -> list[PlanInfo]:
        """The plans of a building's levels, lowest first (by elevation, then name)."""
        with self._read() as q:
            return reads.levels(q, building)

    def plan(self, name: str | None = None) -> PlanInfo:
        """The plan called ``name`` (forgiving match), or the only plan when ``name`` is
        None. :class:`UserError` when there is none, several, or no such plan."""
        return place_search.plan_named(self.plans(), name, self.path or self.url)

    def delete_plan(self, name: str) -> bool:
        """Remove a plan and everything derived from it; False when there was none."""
        with self._write() as conn:
            pid = writes.find_plan_id(conn, name)
            if pid is None:
                return False
            writes.delete_plan_rows(conn, pid)
            return True

    # -- writing -----------------------------------------------------------------------

    def save_plan(self, model: pm.PlanModel, answers: Iterable[RouteAnswer] = (),
                  distances: Any = None, rules_hash: str = "", *,
                  rules_source: str | None = None, profile: str | None = None,
                  image_path: str | None = None, labels_png: bytes | None = None,
                  level: str | None = None, build_seconds: float | None = None,
                  replace: bool = True) -> PlanInfo:
        """Store ``model`` with its precomputed routes and distances, replacing any plan of
        the same name, in ONE transaction. ``replace=False``: a plan of that name built
        from another file (``image_path``) is kept and :class:`UserError` says to pass
        ``--replace`` or another ``--name``; the same file rebuilds it.

        ``answers``: RouteAnswers (from the engine) for this plan; ``distances``: all-pairs
        walking distances in metres as a mapping ``{(a, b): metres}``, an iterable of
        ``(a, b, metres)`` or ``(names, matrix)``; ``rules_hash``: the rule set they were
        derived with, ``profile`` the walking profile; ``labels_png``: the rooms label image
        as PNG bytes, else encoded from ``model.labels`` (16-bit PNG). Everything is
        prepared before the transaction opens, so the write lock is held only while rows
        are inserted.
        """
        return self.save_plans([dict(
            model=model, answers=answers, distances=distances, image_path=image_path,
            labels_png=labels_png, level=level, build_seconds=build_seconds)],
            rules_hash, rules_source=rules_source, profile=profile, replace=replace)[0]

    def save_plans(self, plans: list[dict], rules_hash: str = "", *,
                   rules_source: str | None = None, profile: str | None = None,
                   building: str | None = None, replace: bool = True) -> list[PlanInfo]:
        """:meth:`save_plan` for several plans (a building's levels) in ONE transaction:
        each dict holds ``model`` and optionally ``answers``, ``distances``,
        ``image_path``, ``labels_png``, ``level``, ``build_seconds``. With ``building``
        every plan is stored as a level of it (``level`` defaults to the model's level), and
        the building's routes between levels (derived under the old levels) are dropped.
        ``replace``: as :meth:`save_plan`'s, for each plan."""
        prepared = [to_rows.plan_rows(rules_hash=rules_hash, profile=profile,
                                      building=building, **p) for p in plans]
        with self._write() as conn:
            if rules_hash:
                writes.ensure_rule_set(conn, rules_hash, rules_source)
            out = []
            for plan_row, rows, dist_rows, image, answers in prepared:
                pid = writes.insert_plan(conn, self.path or self.url, plan_row, rows,
                                         dist_rows, image, replace)
                writes.insert_routes(conn, pid, answers, profile)
                out.append(writes.plan_info(conn, pid))
            if building:
                writes.drop_routes_between_levels(conn, building)
            return out

    def save_routes(self, plan: str | PlanInfo, answers: Iterable[RouteAnswer],
                    profile: str | None = None, *, rules_source: str | None = None) -> int:
        """Store (or replace) routes of an existing plan in one transaction, e.g. after a
        rule set changed; ``profile`` None: the profile the plan was built with. Given a
        :class:`PlanInfo` of a plan rebuilt since, nothing is stored (the answers were
        derived from a version that is gone). Returns how many were stored (none through
        a read-only URL)."""
        if self.read_only:  # mode=ro: nothing is ever written
            return 0
        answers = list(answers)
        with self._write() as conn:
            pid = writes.plan_id(conn, plan)
            stored = writes.plan_info(conn, pid) if isinstance(plan, PlanInfo) else None
            # SQLite reuses ids: a rebuild is told by its build time (microseconds)
            if stored is not None and (pid, stored.built_at) != (plan.id, plan.built_at):
                return 0  # rebuilt since these answers were derived from it
            if profile is None:
                profile = (stored or writes.plan_info(conn, pid)).profile
            for h in {a.rules_hash for a in answers}:
                writes.ensure_rule_set(conn, h, rules_source)
            for a in answers:
                writes.delete_routes(conn, pid, a, profile)
            writes.insert_routes(conn, pid, answers, profile)
        return len(answers)

    def save_distances(self, plan: str | PlanInfo, distances: Any, rules_hash: str,
                       profile: str | None = None) -> int:
        """Store (or replace) all-pairs distances of a plan under a rule set."""
        rows = list(to_rows.distance_rows(distances, rules_hash, profile))
        with self._write() as conn:
            writes.replace_distances(conn, writes.plan_id(conn, plan), rows, rules_hash,
                                     profile)
        return len(rows)

    # -- routes ------------------------------------------------------------------------

    @decoded
    def get_route(self, plan: str | PlanInfo, origin: str, target: str, rules_hash: str,
                  profile: str | None = None, *, firings: bool = True) -> RouteAnswer | None:
        """The stored route from node ``origin`` to node ``target`` derived with rule set
        ``rules_hash`` and ``profile`` (None: the profile the plan was built with), or None
        when it was not precomputed so. ``firings=False`` skips loading the rule firings."""
        with self._read() as q:
            return reads.route(q, plan_name(plan), origin, target, rules_hash,
                               profile, firings)

    @decoded
    def routes(self, plan: str | PlanInfo, rules_hash: str | None = None,
               profile: str | None = None) -> list[RouteAnswer]:
        """Every stored route of a plan (optionally of one rule set and one profile; None:
        every profile), by origin, target."""
        with self._read() as q:
            return reads.routes(q, plan_name(plan), rules_hash, profile)

    def distance(self, plan: str | PlanInfo, a: str, b: str, rules_hash: str | None = None,
                 profile: str | None = None) -> float | None:
        """Stored walking distance in metres from node ``a`` to node ``b`` (the plan's
        build rule set and profile unless given), None when not stored."""
        return self.distances_from(plan, a, rules_hash, profile).get(b)

    def distances_from(self, plan: str | PlanInfo, a: str, rules_hash: str | None = None,
                       profile: str | None = None) -> dict[str, float]:
        """Stored distances in metres from node ``a`` to every other stored place node
        (the plan's build rule set and profile unless given)."""
        with self._read() as q:
            return reads.distances_from(q, plan_name(plan), a, rules_hash, profile)

    # -- places ------------------------------------------------------------------------

    @decoded
    def places(self, plan: str | PlanInfo) -> list[Place]:
        """Every name of every place of a plan (names, aliases, ids)."""
        with self._read() as q:
            return place_search.places(q, reads.plan_id(q, plan), None, "exact")

    @decoded
    def find_places(self, plan: str | PlanInfo, text: str) -> list[Place]:
        """The places ``text`` may name, best first, with how they matched.

        Exact matches of the normal form (:func:`kbs.names.normalize`: case, accents,
        punctuation, ``room``/``#`` prefixes, leading zeros) of a name or alias, or of an id
        as written, first; if none, the names that contain the words asked for (``12`` ->
        ``L2-12``, ``kitchen`` -> ``Staff kitchen``; a trailing number must be the name's
        trailing number); if none, spelling suggestions (``match="close"``). Callers must
        not take a ``close`` match without asking (see :mod:`kbs.questions`). Empty list:
        nothing like it.
        """
        if not normalize(text):  # nothing to look for: no plan need be read
            return []
        with self._read() as q:
            return place_search.find_places(q, reads.plan_id(q, plan), text)

    def name_sources(self, plan: str | PlanInfo) -> dict[tuple[str, str], list[pm.NameSource]]:
        """Every name of every room, corridor, door and entrance of a plan with where it
        came from: ``{(kind, key): [NameSource(name, source, confidence), ...]}``, the name
        the place is called by first. ``source``: ``annotation``, ``yaml``, ``ocr``
        (``confidence`` 0..1) or ``generated``; a plan built before sources were kept
        has none (empty dict)."""
        with self._read() as q:
            return reads.name_sources(q, reads.plan_id(q, plan))

    def entrances(self, plan: str | PlanInfo) -> list[Place]:
        """The plan's entrances (start places) as places, in id order."""
        with self._read() as q:
            return reads.entrances(q, reads.plan_id(q, plan))

    def link_places(self, plan: str | PlanInfo) -> set[str]:
        """The keys of a plan's places that are a lift's or stairs' landing."""
        with self._read() as q:
            return reads.link_places(q, reads.plan_id(q, plan))

    def place_tags(self, plan: str | PlanInfo) -> dict[str, tuple[list[str], str | None]]:
        """``{place key: (tags, link)}`` of a plan's places (entrances, named spots)."""
        with self._read() as q:
            return reads.place_tags(q, reads.plan_id(q, plan))

    # -- the graph and the spaces ------------------------------------------------------

    @decoded
    def graph_nodes(self, plan: str | PlanInfo) -> tuple[list[GraphNode], list[tuple[str, str]]]:
        """All nodes (positions, kind, space) and edges ``(u, v)`` of a plan's graph."""
        with self._read() as q:
            return reads.graph(q, reads.plan_id(q, plan))

    @decoded
    def space(self, plan: str | PlanInfo, key: str) -> pm.Space | None:
        """One space (room or corridor) of a plan by id."""
        with self._read() as q:
            return reads.space(q, reads.plan_id(q, plan), key)

    @decoded
    def doors_of(self, plan: str | PlanInfo, space_key: str) -> list[pm.Door]:
        """The doors joining space ``space_key`` to another, by id."""
        with self._read() as q:
            return reads.doors_of(q, reads.plan_id(q, plan), space_key)

    def space_of_label(self, plan: str | PlanInfo, label: int) -> str | None:
        """The id of the space whose label-image value is ``label``."""
        with self._read() as q:
            return reads.space_of_label(q, reads.plan_id(q, plan), label)

    # -- whole model -------------------------------------------------------------------

    @decoded
    def load_model(self, plan: str | PlanInfo, *, labels: bool = False) -> pm.PlanModel:
        """The :class:`cognitive_map.PlanModel` stored for ``plan``, as it was saved
        (``labels=True`` also decodes the label image, which needs numpy)."""
        with self._read() as q:
            return reads.plan_model(q, plan_name(plan), labels)

    def labels_png(self, plan: str | PlanInfo) -> bytes | None:
        """The rooms label image of a plan as 16-bit PNG bytes (None when not stored)."""
        with self._read() as q:
            return reads.labels_png(q, reads.plan_id(q, plan))

    @decoded
    def label_at(self, plan: str | PlanInfo, col: float, row: float) -> int | None:
        """The label-image value at pixel ``(col, row)`` (0 = not free space), decoding
        only the rows up to ``row`` (stdlib only); None when no label image is stored or
        the pixel lies outside the image."""
        data = self.labels_png(plan)
        if data is None:
            return None
        return png16_pixel(data, int(round(col)), int(round(row)))

    def counts(self, plan: str | PlanInfo) -> dict[str, int]:
        """Rows per table for a plan: rooms, corridors, doors, nodes, edges, routes, ..."""
        with self._read() as q:
            return reads.counts(q, reads.plan_id(q, plan))

    def rule_sets(self) -> list[tuple[str, str | None, str]]:
        """``(hash, source, first_used_at)`` of every rule set results were derived with."""
        with self._read() as q:
            return reads.rule_sets(q)
