"""Progress of a long command on stderr: a bar on a terminal, plain lines in a log.

On a terminal it is tqdm's bar (count, rate, elapsed and time left). When stderr is not a
terminal (a CI log, ``2> file``) it prints one plain line every ``every`` seconds while work
is going on, even when no run has finished yet, and one at the end:

    sim campaign: 2/4 runs (50%), 0.05 runs/s, 41 s elapsed, ~41 s left

``quiet`` prints nothing. The lines come from a daemon thread between runs, so a run that takes
minutes still shows that the command is alive.
"""

from __future__ import annotations

import sys
import threading
import time
from collections.abc import Callable
from typing import Any, TextIO

__all__ = ["PlainProgress", "progress_reporter"]

Report = Callable[[int, int], None]


def _clock(seconds: float) -> str:
    s = round(seconds)
    return f"{s} s" if s < 120 else f"{s // 60} min {s % 60:02d} s"


class PlainProgress:
    """Plain progress lines on ``stream`` every ``every`` seconds (and at the end)."""

    def __init__(self, total: int, what: str, stream: TextIO, every: float = 5.0,
                 clock: Callable[[], float] = time.monotonic) -> None:
        self.total, self.what, self.stream, self.every = total, what, stream, every
        self._clock = clock
        self._t0 = clock()
        self._done = 0
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._beat, name="aprim-progress", daemon=True)
        self._thread.start()

    def line(self) -> str:
        elapsed = self._clock() - self._t0
        done, total = self._done, self.total
        rate = done / elapsed if elapsed > 0 else 0.0
        left = f", ~{_clock((total - done) / rate)} left" if rate > 0 and done < total else ""
        return (f"{self.what}: {done}/{total} runs ({100 * done // max(total, 1)}%), "
                f"{rate:.2f} runs/s, {_clock(elapsed)} elapsed{left}")

    def _say(self) -> None:
        with self._lock:
            self.stream.write(self.line() + "\n")
            self.stream.flush()

    def _beat(self) -> None:
        while not self._stop.wait(self.every):
            self._say()

    def __call__(self, done: int, total: int) -> None:
        self._done = done
        if done >= self.total:
            self._stop.set()
            self._say()


def progress_reporter(total: int, what: str = "campaign", *, stream: TextIO | None = None,
                      quiet: bool = False, every: float = 5.0) -> Report | None:
    """A ``(done, total)`` callback that shows progress on ``stream`` (default stderr)."""
    out = stream if stream is not None else sys.stderr
    if quiet:
        return None
    if not out.isatty():
        return PlainProgress(total, what, out, every)
    from tqdm import tqdm

    bar: Any = tqdm(total=total, desc=what, unit="run", file=out, dynamic_ncols=True,
                    smoothing=0.1)

    def show(done: int, _total: int) -> None:
        bar.update(done - bar.n)
        if done >= total:
            bar.close()

    return show
