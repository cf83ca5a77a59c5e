"""aprim: verified action-primitive missions for mobile manipulators.

The public façade; the work is done in ``spec`` (mission files), ``proofs`` (z3 checking),
``planner`` (the decision program), ``primitives`` and ``sim`` (MuJoCo).

>>> import aprim
>>> mission = aprim.load("book_fetch")
>>> aprim.check(mission).all_proved
True

``aprim.run(mission)`` executes it once in MuJoCo through its binding (the file
``NAME.binding.yaml`` beside it) and ``aprim.campaign(mission, runs=20)`` runs a seeded sim
campaign with random faults; both return result objects with a ``status``.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from spec.errors import Location, MissionError, SpecError

if TYPE_CHECKING:
    from backends.binding import Binding
    from backends.mujoco_run import SimRun
    from campaigns.world_summary import WorldCampaignResult
    from proofs.verdict import CheckReport
    from repair import RepairResult
    from sim.world import World
    from spec.model import Mission

__all__ = ["Location", "MissionError", "SpecError", "__version__", "campaign", "check", "load",
           "repair", "run"]

__version__ = "0.1.0"


def load(path: str | Path) -> Mission:
    """Load a mission file (or a bundled mission by name); raises :class:`SpecError`."""
    from spec.bundled import resolve_mission_path
    from spec.loader import load_mission

    return load_mission(resolve_mission_path(str(path)))


def check(mission: Mission | str | Path, *, engine: str = "z3",
          timeout: float | None = None) -> CheckReport:
    """Prove a mission's obligations; returns a report whose verdicts carry a status.

    ``timeout`` is seconds for the whole call: given a path, reading the file counts too, and
    a file not read by then raises :class:`~spec.yaml_source.LoadTimedOut` (a
    ``TimeoutError``)."""
    import time

    from proofs import check as _check
    from spec.bundled import resolve_mission_path
    from spec.loader import load_mission
    from spec.model import Mission as _Mission

    t0 = time.perf_counter()
    if not isinstance(mission, _Mission):
        deadline = None if timeout is None else t0 + timeout
        mission = load_mission(resolve_mission_path(str(mission)), deadline)
    left = None if timeout is None else max(0.001, timeout - (time.perf_counter() - t0))
    return _check(mission, engine=engine, timeout=left)


def _mission_and_world(mission: Mission | str | Path, world: str | Path | None,
                       binding: str | Path | None) -> tuple[Mission, World, Binding]:
    from backends.binding import load_binding
    from backends.bound import find_binding
    from sim.world_loader import load_world, resolve_world_path
    from spec.model import Mission as _Mission

    m = mission if isinstance(mission, _Mission) else load(mission)
    b = load_binding(find_binding(m, binding))
    w = load_world(resolve_world_path(world or b.world_arg() or "office"))
    return m, w, b


def run(mission: Mission | str | Path, *, world: str | Path | None = None,
        binding: str | Path | None = None, seed: int = 0, out: str | Path | None = None,
        unverified: bool = False, step_limit: int | None = None) -> SimRun:
    """Check ``mission``, then execute it once in MuJoCo through its binding.

    ``world``: a world file or shipped name (default: the binding's, else ``office``);
    ``binding``: a binding file (default: ``NAME.binding.yaml`` beside the mission); with
    ``out``, the run directory (trace, report.html, ...) is written there. The result's
    ``status`` is ``goal``, ``giveup``, ``refused``, ... or ``violation``. Raises
    :class:`SpecError` for bad input (nothing run or written).
    """
    from backends.bound import bind
    from backends.mujoco_run import run_in_sim

    m, w, b = _mission_and_world(mission, world, binding)
    bound = bind(m, w, b)
    return run_in_sim(m, w, binding=bound, seed=seed, unverified=unverified,
                      step_limit=step_limit, out=None if out is None else Path(out))


def campaign(mission: Mission | str | Path, *, runs: int = 20, seed: int = 0,
             world: str | Path | None = None, binding: str | Path | None = None,
             workers: int = 1, unverified: bool = False) -> WorldCampaignResult:
    """A seeded MuJoCo campaign of ``runs`` runs with random worlds and faults: outcomes,
    restores, contract violations (read through the binding's predicates) and the GOAL rate
    with its interval next to the Markov prediction (``summary_text()``)."""
    from backends.bound import bind
    from backends.mujoco_campaign import run_sim_campaign
    from planner.verification import verify

    m, w, b = _mission_and_world(mission, world, binding)
    bind(m, w, b)
    return run_sim_campaign(m, w, runs, seed, verification=verify(m, unverified=unverified),
                            workers=workers, binding=b)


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
