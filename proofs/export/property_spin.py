"""SPIN on the temporal obligations of missions: the ``ltl`` claims of the Promela export.

One model and one compile per batch of missions; then ``./pan -a -N <claim>`` per claim (an
acceptance cycle, or an assertion-style violation, is a run that violates the formula). Used by
the agreement tests and ``bench/properties.py``; missing tools raise
:class:`proofs.export.crosscheck.ToolMissing`.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from proofs.export.crosscheck import ToolMissing, _pan, _run, spin_available
from proofs.export.promela import promela_batch
from spec.model import Mission

__all__ = ["SpinProperties", "spin_properties"]


@dataclass(frozen=True, slots=True)
class SpinProperties:
    """Per mission: obligation -> holds (True), violated (False), incomplete (None); seconds."""

    verdicts: tuple[dict[str, bool | None], ...]
    seconds: float


def spin_properties(missions: Sequence[Mission], workdir: Path, *, timeout: float = 300.0,
                    depth: int = 1_000_000, hash_bits: int = 22,
                    optimize: str = "-O1", local_budgets: bool = False) -> SpinProperties:
    """Check every exported temporal claim of ``missions`` with SPIN in ``workdir``.

    ``local_budgets`` keeps only SCC-local budget counters (the export's reduction, exact for
    claims that do not read ``spent(N)``).

    Raises:
        ToolMissing: ``spin`` or ``gcc`` is not installed.
        ToolFailed: a step failed or timed out, or pan's output could not be read.
    """
    if not spin_available():
        raise ToolMissing("SPIN needs the programs 'spin' and 'gcc' (Debian: apt-get install "
                          "spin gcc)")
    t0 = time.perf_counter()
    model = promela_batch(missions, local_budgets=local_budgets)
    (workdir / "model.pml").write_text(model.text)
    _run(["spin", "-a", "model.pml"], workdir, timeout)
    _run(["gcc", optimize, "-w", "-DVECTORSZ=65536", "-o", "pan", "pan.c"], workdir, timeout)
    out: list[dict[str, bool | None]] = []
    for claims in model.properties:
        got: dict[str, bool | None] = {}
        for obligation, claim in claims:
            violated, _ = _pan(workdir, claim, True, timeout, depth, hash_bits)
            got[obligation] = None if violated is None else not violated
        out.append(got)
    return SpinProperties(tuple(out), time.perf_counter() - t0)
