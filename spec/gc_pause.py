"""Python's cyclic garbage collector paused while large acyclic data is built.

A check (or the reading) of a 10,000-row table allocates a few million small tuples, lists and dicts (value
graph nodes, edges, memo tables) that all stay alive until it returns. The cyclic collector
cannot free any of them, yet it re-scans the growing heap again and again: a third of the
check's CPU on the hard tables (``docs/performance.md``, issue #20 session 6). Those
structures hold no reference cycles, and what little cyclic garbage the check makes (tens of
objects, measured) is collected once the collector runs again. Reference counting frees
everything else as usual.
"""

from __future__ import annotations

import gc
from collections.abc import Iterator
from contextlib import contextmanager

__all__ = ["gc_paused"]


@contextmanager
def gc_paused() -> Iterator[None]:
    """Disable the cyclic collector inside the block and restore its previous state after
    (nested or concurrent uses leave it disabled only while some block that disabled it is
    running; a collector already disabled by the caller stays disabled)."""
    was = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was:
            gc.enable()
