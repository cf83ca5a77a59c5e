"""What every ``aprim`` sub-command shares: exit codes, the parser class, argument types, output.

Kept apart from :mod:`aprim.cli` so the command modules can use it without importing the
parser that imports them. Light on purpose: nothing here imports z3, MuJoCo or numpy.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path
from typing import NoReturn, TypeAlias

__all__ = [
    "EXIT_OK",
    "EXIT_REFUTED",
    "EXIT_UNKNOWN",
    "EXIT_USAGE",
    "Parser",
    "Subparsers",
    "int_at_least",
    "keep_list",
    "positive_float",
    "positive_int",
    "progress_bar",
    "seed",
    "workers_count",
    "write_atomic_bytes",
]

EXIT_OK, EXIT_REFUTED, EXIT_USAGE, EXIT_UNKNOWN = 0, 1, 2, 3


class Parser(argparse.ArgumentParser):
    """argparse that reports usage errors on one line, as SpecError does for files."""

    def error(self, message: str) -> NoReturn:
        sys.stderr.write(f"{self.prog}: error: {message} (see '{self.prog} --help')\n")
        raise SystemExit(EXIT_USAGE)


Subparsers: TypeAlias = "argparse._SubParsersAction[Parser]"
"""What ``add_subparsers`` returns; each command module's ``add_*`` registers on it."""


def positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not value > 0:
        raise argparse.ArgumentTypeError(f"must be positive: {text!r}")
    return value


def int_at_least(low: int, what: str) -> Callable[[str], int]:
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"not a whole number: {text!r}") from None
        if value < low:
            raise argparse.ArgumentTypeError(f"{what}: {text!r}")
        return value

    return parse


positive_int = int_at_least(1, "must be at least 1")
MAX_WORKERS = 64  # more processes than this only thrash a machine (each holds a mission)


def workers_count(text: str) -> int:
    value = positive_int(text)
    if value > MAX_WORKERS:
        raise argparse.ArgumentTypeError(f"at most {MAX_WORKERS} worker processes: {text!r}")
    return value


seed = int_at_least(0, "a seed is not negative")


def keep_list(text: str) -> tuple[int, ...]:
    if text == "none":
        return ()
    try:
        out = tuple(int(x) for x in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected fault indices like 0,2 or 'none': {text!r}"
                                         ) from None
    if any(x < 0 for x in out):
        raise argparse.ArgumentTypeError(f"fault indices are not negative: {text!r}")
    return out


def progress_bar(total: int) -> Callable[[int, int], None] | None:
    if not sys.stderr.isatty():
        return None

    def show(done: int, _total: int) -> None:
        width = 40
        filled = int(width * done / max(total, 1))
        sys.stderr.write(f"\r[{'#' * filled}{'.' * (width - filled)}] {done}/{total}")
        if done >= total:
            sys.stderr.write("\n")
        sys.stderr.flush()

    return show


def write_atomic_bytes(path: Path, data: bytes, *, flag: str = "--out") -> None:
    """Write ``data`` to ``path`` through a temporary sibling and a rename (mode by umask);
    a directory, or a folder that cannot be written, is a located SpecError naming ``path``."""
    from aprim.output_dir import claim_output_file, staged_file

    with staged_file(claim_output_file(path, flag=flag)) as tmp:
        tmp.write_bytes(data)
