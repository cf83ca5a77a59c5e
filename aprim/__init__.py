"""aprim: verified action-primitive missions for mobile manipulators.

The public façade; the work is done in ``spec`` (mission files), ``proofs`` (z3 checking),
``planner`` (the decision program), ``primitives`` and ``sim`` (MuJoCo).

>>> import aprim
>>> mission = aprim.load("book_fetch")
>>> aprim.check(mission).all_proved
True
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from spec.errors import Location, MissionError, SpecError

if TYPE_CHECKING:
    from proofs.verdict import CheckReport
    from repair import RepairResult
    from spec.model import Mission

__all__ = ["Location", "MissionError", "SpecError", "__version__", "check", "load", "repair"]

__version__ = "0.1.0"


def load(path: str | Path) -> Mission:
    """Load a mission file (or a bundled mission by name); raises :class:`SpecError`."""
    from spec.bundled import resolve_mission_path
    from spec.loader import load_mission

    return load_mission(resolve_mission_path(str(path)))


def check(mission: Mission | str | Path, *, engine: str = "z3",
          timeout: float | None = None) -> CheckReport:
    """Prove a mission's obligations; returns a report whose verdicts carry a status."""
    from proofs import check as _check
    from spec.model import Mission as _Mission

    if not isinstance(mission, _Mission):
        mission = load(mission)
    return _check(mission, engine=engine, timeout=timeout)


def repair(mission: Mission | str | Path, *, max_edits: int = 10, contracts: bool = False,
           all_alternatives: bool = False) -> RepairResult:
    """A minimum-cost set of table edits after which every obligation proves (see
    docs/repair.md); the result carries a status, the edits and the check of the repaired text."""
    from repair import repair as _repair
    from spec.model import Mission as _Mission

    if not isinstance(mission, _Mission):
        mission = load(mission)
    return _repair(mission, max_edits=max_edits, contracts=contracts,
                   all_alternatives=all_alternatives)
