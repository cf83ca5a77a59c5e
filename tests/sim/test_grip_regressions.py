"""Issue 16: contract violations the sim campaigns found, replayed.

- Run 48: the guarded close left a weak grip (thumb 15 N, the fingers opposite 8 and 5 N) on
  a 0.26 m book; it slid out of the hand during the pull and PICK_OUT's restore left the book
  pushed 27 mm deeper into the shelf (``near`` false after a Fail). The grip is now firmed up to
  force floors after the close (``SqueezePlan``). Its control (the replay without the firm-up)
  stopped reproducing the weak grip after session 6's MOVE_TO changes and was a non-strict xfail
  that could not fail; it was removed in session 9 (docs/decisions.md).
- The fidelity campaign's run 64 (seed 8, ``examples/campaigns/fidelity.yaml``): an insertion
  stopped on the spine's edge, the grip held the corner, the book fell out of the shelf in the
  back-off and the hand-empty Fail claimed a restore. A replay is tied to the exact motions of
  the code it was found on (any change to planning draws other contacts), so the fix's lasting
  test, with its control, is a scene: ``tests/sim/test_pick_out.py``'s head-on stop.

Run 47 (the book knocked out of the grip on the desk's edge during RELEASE's tip-up) needs 126 s
of simulated mission before its RELEASE, too long for a test; its parts are covered by
``tests/unit/test_grasp_monitor_debounce.py`` (the one-tick unload it recorded) and by the
campaign itself (``tests/sim/test_mission_campaign.py``).
"""

from __future__ import annotations

from pathlib import Path

import pytest

from backends.binding import load_binding
from backends.bound import find_binding
from backends.mujoco_campaign import replay_run
from campaigns.world_campaign import WorldRun
from planner.verification import verify
from sim.campaign_ranges_file import load_campaign_ranges
from sim.world_loader import load_world, resolve_world_path
from spec.bundled import resolve_mission_path
from spec.loader import load_mission

FIDELITY = Path(__file__).resolve().parents[2] / "examples" / "campaigns" / "fidelity.yaml"


def _run_48_to_its_pick_out() -> WorldRun:
    mission = load_mission(resolve_mission_path("book_fetch"))
    binding = load_binding(find_binding(mission, None))
    world = load_world(resolve_world_path(binding.world_arg() or "office"))
    return replay_run(mission, world, 8, 48, None, verify(mission), step_limit=5,
                      binding=binding)


@pytest.mark.slow
def test_run_48_the_grip_holds_through_the_pull() -> None:
    """Campaign seed 8, run 48, replayed up to its PICK_OUT (wheel slip, the appearance gap):
    PICK_OUT succeeds and the run so far is a path of the proved model."""
    run = _run_48_to_its_pick_out()
    picks = [o for o in run.outcomes if o[1] == "PICK_OUT"]
    assert picks and picks[0][2] == "ok", run.outcomes
    assert run.conformant, run.reason


def _fidelity_run_64_to_its_pick_out() -> WorldRun:
    mission = load_mission(resolve_mission_path("book_fetch"))
    binding = load_binding(find_binding(mission, None))
    world = load_world(resolve_world_path(binding.world_arg() or "office"))
    ranges = load_campaign_ranges(FIDELITY)
    return replay_run(mission, world, 8, 64, None, verify(mission), step_limit=5,
                      binding=binding, ranges=ranges)


@pytest.mark.slow
def test_fidelity_run_64_a_shallow_insertion_is_not_pulled() -> None:
    """The fidelity campaign (seed 8), run 64, replayed to its first PICK_OUT (wheel slip, the
    appearance gap): a finger stops the insertion on the spine's edge. PICK_OUT fails before
    it closes and backs out; no book falls and the Fail is restored (the run stays a path of
    the model)."""
    run = _fidelity_run_64_to_its_pick_out()
    picks = [o for o in run.outcomes if o[1] == "PICK_OUT"]
    assert picks and picks[0][2] == "fail", run.outcomes
    assert run.conformant, run.reason
    assert run.restores and run.restored_ok, run.restores
    assert run.dropped == (), run.dropped
