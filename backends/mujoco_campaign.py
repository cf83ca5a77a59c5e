"""The MuJoCo backend's campaign (``aprim campaign --backend sim``): the planner's campaign
machinery (:mod:`campaigns.world_campaign`) running :func:`backends.mujoco_run.run_in_sim` on the
random worlds and faults of :mod:`sim.campaign_faults`. Wiring only; see docs/mission.md."""

from __future__ import annotations

import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING

from backends.binding import Binding
from campaigns.calibration import estimate_rates, predicted_goal_rate
from campaigns.world_campaign import (
    CampaignInterrupted,
    Progress,
    RunsLost,
    ShrunkRun,
    WorldRun,
    failure_signature,
    run_world_runs,
    shrink_faults,
)
from campaigns.world_summary import WorldCampaignResult
from planner.executor import Executor
from planner.verification import Verification
from sim.campaign_faults import CampaignFaultRanges, draw_run, fault_item_json, faults_of
from sim.campaign_ranges_file import campaign_ranges_json
from sim.world import World
from spec.model import Mission

if TYPE_CHECKING:
    from backends.mujoco_mission import StepMeasure

__all__ = ["SimCampaignRun", "default_ranges", "replay_run", "run_sim_campaign"]


@dataclass(frozen=True, slots=True)
class SimCampaignRun:
    """One campaign run in MuJoCo (picklable: sent to worker processes and Ray tasks)."""

    mission: Mission
    world: World
    verification: Verification
    step_limit: int
    ranges: CampaignFaultRanges = CampaignFaultRanges()
    binding: Binding | None = None    # None: the binding beside the mission file
    #: where to keep each run (``OUT/runs/run-<index>/trace.jsonl``; with ``reports`` the whole
    #: run directory with its report.html and video); None keeps nothing. Shrinking re-runs
    #: (``keep`` given) are never written.
    out: str | None = None
    reports: bool = False
    #: write this one run's whole directory here, whatever ``keep`` (``--run-index --out``)
    single_out: str | None = None

    def run_dir(self, index: int) -> Path | None:
        return None if self.out is None else Path(self.out) / "runs" / f"run-{index:04d}"

    def __call__(self, index: int, seed: int, keep: tuple[int, ...] | None = None) -> WorldRun:
        from backends.mujoco_mission import RECORD_EVERY
        from backends.mujoco_run import run_in_sim

        world, items = draw_run(self.world, seed, self.ranges)
        used = items if keep is None else tuple(items[k] for k in keep)
        ex = Executor(self.mission, verification=self.verification, step_limit=self.step_limit)
        t0 = time.perf_counter()
        where = self.run_dir(index) if keep is None else None
        full = where if self.reports else None
        if self.single_out is not None:
            where = full = Path(self.single_out)
        trace = where / "trace.jsonl" if where is not None and not self.reports else None
        try:
            run = run_in_sim(self.mission, world, binding=self.binding, seed=seed,
                             faults=faults_of(used), executor=ex,
                             record_every=RECORD_EVERY if full is not None else None, out=full,
                             trace_out=trace)
        except Exception as exc:  # a crash of the simulation is a failed run, not a campaign
            return WorldRun(index, seed, "error", f"{type(exc).__name__}: {exc}", False, False,
                            0, 0.0, time.perf_counter() - t0,
                            tuple(fault_item_json(x) for x in items), keep, (), (), world.name)
        r = run.result
        outcomes = tuple((m.row, m.primitive, m.outcome, m.sim_seconds) for m in run.measures)
        restores = tuple(m.to_json() for m in run.measures if m.outcome == "fail")
        reason = r.reason if run.conformance.ok else run.conformance.summary()
        check = r.violation.check if r.violation is not None else ""
        return WorldRun(index, seed, r.status.value, reason, run.conformance.ok, run.delivered,
                        r.steps, run.sim_seconds, time.perf_counter() - t0,
                        tuple(fault_item_json(x) for x in items), keep, outcomes, restores,
                        world.name, check, sum(m.self_contacts for m in run.measures),
                        forced=run.forced, dropped=run.dropped,
                        target_searches=run.target_searches,
                        dynamics=_dynamics(run.measures))


def _dynamics(measures: tuple[StepMeasure, ...]) -> tuple[float, float, float]:
    """The run's fastest lift and largest base accelerations (without / with a payload)."""
    return (max((m.peak_lift_speed for m in measures), default=0.0),
            max((m.peak_base_accel for m in measures), default=0.0),
            max((m.peak_base_accel_loaded for m in measures), default=0.0))


def default_ranges(binding: Binding | None) -> CampaignFaultRanges:
    """The built-in fault ranges, with fault times over the binding's ``campaign.horizon`` if
    it has one (a 5 s mission must not have its faults drawn over a book mission's 90 s); a
    ranges file's omitted fields take these (``--faults``, :mod:`sim.campaign_ranges_file`)."""
    r = CampaignFaultRanges()
    if binding is not None and binding.horizon is not None:
        r = replace(r, horizon=binding.horizon)
    return r


def _ranges(ranges: CampaignFaultRanges | None, binding: Binding | None) -> CampaignFaultRanges:
    return default_ranges(binding) if ranges is None else ranges


def run_sim_campaign(mission: Mission, world: World, runs: int, seed: int, *,
                     verification: Verification, workers: int = 1, engine: str = "local",
                     step_limit: int | None = None, shrink: bool = True,
                     progress: Progress | None = None,
                     ranges: CampaignFaultRanges | None = None,
                     replay_hint: str = "", binding: Binding | None = None,
                     out: Path | None = None, reports: bool = False,
                     ranges_file: str | None = None) -> WorldCampaignResult:
    """Run ``runs`` simulated missions with random worlds and faults and summarise them; with
    ``out``, keep every run's trace (and with ``reports`` its whole run directory) there.
    ``ranges`` (None: :func:`default_ranges`) and the file they came from, ``ranges_file``,
    are in the summary."""
    limit = step_limit or Executor(mission, verification=verification).step_limit
    fn = SimCampaignRun(mission, world, verification, limit, _ranges(ranges, binding), binding,
                        out=None if out is None else str(out), reports=reports)
    t0 = time.perf_counter()
    lost: tuple[int, ...] = ()
    partial = False
    try:
        results = run_world_runs(fn, runs, seed, workers=workers, engine=engine,
                                 progress=progress)
    except CampaignInterrupted as stop:  # Ctrl-C: the workers are gone; report what finished
        results, partial, shrink = stop.finished, True, False
    except RunsLost as gone:
        results, lost = gone.finished, tuple(gone.lost)
    seconds = time.perf_counter() - t0
    rates = estimate_rates(o for r in results for o in r.outcomes)
    predicted = predicted_goal_rate(mission, rates)
    shrunk: list[ShrunkRun] = []
    if shrink:
        seen: set[tuple[str, str]] = set()
        for r in results:
            if r.clean or failure_signature(r) in seen:
                continue
            seen.add(failure_signature(r))
            shrunk.append(shrink_faults(fn, r))
    return WorldCampaignResult(mission.name, "sim", tuple(results), seed, workers, engine,
                               seconds, rates, predicted, tuple(shrunk), replay_hint,
                               requested=runs, lost=lost, partial=partial,
                               fault_ranges=campaign_ranges_json(fn.ranges),
                               fault_ranges_file=ranges_file)


def replay_run(mission: Mission, world: World, seed: int, index: int,
               keep: tuple[int, ...] | None, verification: Verification,
               step_limit: int | None = None, binding: Binding | None = None,
               out: Path | None = None, ranges: CampaignFaultRanges | None = None) -> WorldRun:
    """Campaign run ``index`` of campaign ``seed`` again (optionally with only ``keep``);
    with ``out``, write its whole run directory (trace, recording, report.html) there.
    ``ranges`` must be the campaign's (None: :func:`default_ranges`)."""
    from campaigns.chunk_runs import run_seeds

    limit = step_limit or Executor(mission, verification=verification).step_limit
    fn = SimCampaignRun(mission, world, verification, limit, _ranges(ranges, binding), binding,
                        single_out=None if out is None else str(out))
    return fn(index, run_seeds(seed, index, index + 1)[0], keep)
