"""Keep freed image buffers in the process heap for the next stage to reuse.

Perception allocates and frees dozens of image-sized arrays (megabytes each) per plan. With
glibc's default settings the heap is trimmed back to the system as soon as a few of them are
freed, and the next array faults its pages in again from the kernel: on the ipa maps that
is about a tenth of perception's time. :func:`keep_heap` asks glibc's ``malloc`` to grow the
heap with a pad (``M_TOP_PAD``), so the top of the heap stays mapped between stages.

Process-wide and harmless elsewhere: at most the pad (64 MB by default) stays mapped beyond
what is in use. Set ``COGMAP_HEAP_PAD_MB=0`` to leave ``malloc`` alone; on a C library
without ``mallopt`` (not glibc) nothing happens.
"""

from __future__ import annotations

import ctypes
import os

__all__ = ["keep_heap"]

_M_TOP_PAD = -2          # glibc malloc.h
DEFAULT_PAD_MB = 64
_done: list[bool] = []


def keep_heap(pad_mb: float | None = None) -> bool:
    """Set glibc's heap pad to ``pad_mb`` megabytes (default ``COGMAP_HEAP_PAD_MB`` or 64),
    once per process; returns whether it was set. Never raises."""
    if _done:
        return _done[0]
    ok = False
    try:
        if pad_mb is None:
            pad_mb = float(os.environ.get("COGMAP_HEAP_PAD_MB", DEFAULT_PAD_MB))
        if pad_mb > 0:
            # the symbols already loaded into the process: the C library's among them
            mallopt = getattr(ctypes.CDLL(None), "mallopt", None)
            if mallopt is not None:
                ok = mallopt(_M_TOP_PAD, int(pad_mb * (1 << 20))) == 1
    except (OSError, ValueError, AttributeError):
        ok = False
    _done.append(ok)
    return ok
