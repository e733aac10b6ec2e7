"""A bounded in-memory cache of answers where concurrent identical requests compute once.

The server derives an answer that the knowledge base does not hold (another profile, a
pair not precomputed) with the rule engine, which takes seconds; a kiosk's visitors ask the
same few routes. :meth:`SingleFlight.get` runs ``compute`` once per key: the first request
computes, the ones that arrive meanwhile wait for its result (or its error), later ones
read it. A :class:`kbs.errors.UserError` ("no walkable route") is remembered like a result,
since asking again gives the same error until the knowledge base changes (the keys carry
the plan's build time and the rule set's hash).
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from concurrent.futures import Future
from typing import Any, Callable, Hashable

from kbs.errors import UserError


class SingleFlight:
    """Least-recently-used cache of at most ``size`` entries with single-flight misses."""

    def __init__(self, size: int = 2048):
        self.size = size
        self._lock = threading.Lock()
        self._done: OrderedDict[Hashable, tuple[bool, Any]] = OrderedDict()
        self._running: dict[Hashable, Future] = {}
        self.computed = 0  # how many times compute ran (tests and the benchmark read it)

    def peek(self, key: Hashable) -> tuple[bool, Any] | None:
        """``(ok, value-or-error)`` when ``key`` is cached, else None (never computes)."""
        with self._lock:
            hit = self._done.get(key)
            if hit is not None:
                self._done.move_to_end(key)
            return hit

    def get(self, key: Hashable, compute: Callable[[], Any]) -> Any:
        """The value for ``key``, computing it at most once at a time; re-raises a
        remembered :class:`UserError`."""
        with self._lock:
            hit = self._done.get(key)
            if hit is not None:
                self._done.move_to_end(key)
            else:
                fut = self._running.get(key)
                owner = fut is None
                if owner:
                    fut = self._running[key] = Future()
        if hit is not None:
            return _unwrap(hit)
        if not owner:
            return fut.result()
        try:
            value = compute()
            entry = (True, value)
        except UserError as e:
            entry = (False, e)
        except BaseException as e:  # a bug: tell the waiters, remember nothing
            with self._lock:
                self._running.pop(key, None)
            fut.set_exception(e)
            raise
        with self._lock:
            self.computed += 1
            self._done[key] = entry
            while len(self._done) > self.size:
                self._done.popitem(last=False)
            self._running.pop(key, None)
        if entry[0]:
            fut.set_result(entry[1])
        else:
            fut.set_exception(entry[1])
        return _unwrap(entry)


def _unwrap(entry: tuple[bool, Any]) -> Any:
    ok, value = entry
    if not ok:
        raise value
    return value
