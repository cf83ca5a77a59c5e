"""Campaign work in local worker processes that a dead worker or a Ctrl-C cannot take down whole.

``concurrent.futures`` turns one killed worker into ``BrokenProcessPool`` for every pending task
(and the finished results were dropped with the traceback), and a SIGINT to the parent let the
workers run the whole campaign before anything was reported. Here:

- a task whose worker died is re-run once in a fresh pool; if it dies again it is *lost*, and
  the caller reports it (the campaign's exit code is then 1, its summary says so);
- workers ignore SIGINT; on KeyboardInterrupt the parent kills every worker at once and returns
  what finished, marked ``interrupted`` (the CLI prints the partial summary and exits 130);
- a worker whose parent is gone (killed with SIGKILL, say, so it could kill nobody) exits
  within half a second instead of running on as an orphan.

Example::

    out = run_tasks(work, [(0, 10), (10, 20)], workers=2, context=ctx)
    out.results   # {task index: value} for the tasks that finished
    out.lost      # task indices that never finished
"""

from __future__ import annotations

import os
import signal
import threading
import time
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from multiprocessing.context import BaseContext
from typing import Any, Generic, TypeVar

__all__ = ["PoolOutcome", "run_tasks"]

A = TypeVar("A")
T = TypeVar("T")


@dataclass(frozen=True, slots=True)
class PoolOutcome(Generic[T]):
    results: dict[int, T]
    lost: tuple[int, ...]      # tasks whose worker died twice (or that never ran: interrupted)
    interrupted: bool          # Ctrl-C: the results are a part of the work
    rerun: tuple[int, ...] = ()  # tasks run again because a worker died under them


def _watch_parent(parent: int) -> None:
    while os.getppid() == parent:
        time.sleep(0.5)
    os._exit(1)  # orphaned: nobody will read what this worker computes


def _start_worker() -> None:
    """Each worker's initializer: SIGINT is the parent's to handle (it kills us at once), and
    a worker dies with its parent."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    threading.Thread(target=_watch_parent, args=(os.getppid(),), daemon=True,
                     name="aprim-parent-watch").start()


def _kill(pool: ProcessPoolExecutor) -> None:
    procs: dict[int, Any] = getattr(pool, "_processes", None) or {}
    for p in list(procs.values()):
        try:
            p.kill()
        except (OSError, AttributeError):
            pass
    pool.shutdown(wait=False, cancel_futures=True)
    for p in list(procs.values()):
        try:
            p.join(timeout=1.0)
        except (OSError, AttributeError, AssertionError):
            pass


def _round(call: Callable[[A], T], args: Sequence[A], todo: list[int], workers: int,
           context: BaseContext, results: dict[int, T],
           on_done: Callable[[int, T], None] | None) -> tuple[list[int], bool]:
    """Run ``todo`` once; return (tasks not finished, interrupted)."""
    pool = ProcessPoolExecutor(max_workers=max(1, min(workers, len(todo))), mp_context=context,
                               initializer=_start_worker)
    futures: dict[Future[T], int] = {}
    try:
        futures = {pool.submit(call, args[k]): k for k in todo}
        pending = set(futures)
        while pending:
            # poll, so a SIGINT's KeyboardInterrupt is raised here within a fraction of a second
            finished, pending = wait(pending, timeout=0.2, return_when=FIRST_COMPLETED)
            for fut in finished:
                k = futures[fut]
                try:
                    value = fut.result()
                except BrokenProcessPool:
                    continue  # its worker died: the task is re-run or lost
                results[k] = value
                if on_done is not None:
                    on_done(k, value)
    except KeyboardInterrupt:
        _kill(pool)
        return [k for k in todo if k not in results], True
    except BrokenProcessPool:
        pass
    broken = any(f.done() and not f.cancelled() and isinstance(f.exception(), BrokenProcessPool)
                 for f in futures)
    if broken:
        _kill(pool)
    else:
        pool.shutdown(wait=True)
    return [k for k in todo if k not in results], False


def run_tasks(call: Callable[[A], T], args: Sequence[A], *, workers: int,
              context: BaseContext, on_done: Callable[[int, T], None] | None = None,
              retries: int = 1) -> PoolOutcome[T]:
    """``call(args[k])`` for every k in worker processes; see the module docstring.

    ``call`` and the arguments must be picklable (module-level functions, partials of them).
    """
    results: dict[int, T] = {}
    todo = list(range(len(args)))
    rerun: list[int] = []
    for attempt in range(retries + 1):
        if not todo:
            break
        if attempt:
            rerun += todo
        todo, interrupted = _round(call, args, todo, workers, context, results, on_done)
        if interrupted:
            return PoolOutcome(results, tuple(todo), True, tuple(rerun))
    return PoolOutcome(results, tuple(todo), False, tuple(rerun))
