"""Campaigns over an expensive backend (MuJoCo): one run per task, seeded, shrinkable by faults.

The abstract campaign (:mod:`campaigns.summary`) runs thousands of cheap runs per chunk. A run
in simulation costs tens of seconds, so here every run is its own task, and what a run is comes
from a picklable ``run(index, seed, keep)`` callable the caller provides (the composition root
builds it; the planner never imports the simulator). ``keep`` is None for the run as drawn, or
the indices of the drawn fault list to keep — which is how a failure is shrunk: delta debugging
over the fault list until no fault can be dropped without the failure changing.

Run ``i`` gets its seed exactly as in abstract campaigns (:func:`campaigns.chunk_runs.run_seeds`),
so 1 worker, K workers and Ray give the same runs. A run *fails* the campaign when it did not
end in GOAL or GIVEUP, when its trace is not a path of the model, when it claimed GOAL without
the task done in the world, or when a Fail did not restore the start state within tolerance.
"""

from __future__ import annotations

import multiprocessing
import os
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from functools import partial
from pathlib import Path
from typing import Any, Protocol

from campaigns.chunk_runs import run_seeds
from campaigns.shrink import ddmin
from campaigns.worker_pool import run_tasks

__all__ = ["CampaignInterrupted", "RunFn", "RunsLost", "WorldRun", "failure_signature",
           "run_world_runs", "shrink_faults"]


@dataclass(frozen=True, slots=True)
class WorldRun:
    """What one simulated run left: enough to summarise, calibrate and shrink."""

    index: int
    seed: int
    status: str                         # goal / giveup / violation / step-limit / error / ...
    reason: str
    conformant: bool
    delivered: bool
    steps: int
    sim_seconds: float
    wall_seconds: float
    faults: tuple[dict[str, Any], ...]  # the drawn fault list (JSON), before any keep
    kept: tuple[int, ...] | None
    outcomes: tuple[tuple[int, str, str, float], ...]   # (row, primitive, outcome, sim s) per run
    restores: tuple[dict[str, Any], ...]         # one per Fail: the simulator's measurement
    world: str = ""
    check: str = ""                     # the failed monitor check, if a violation
    self_contacts: int = 0              # physics steps with an arm–robot contact (sim only)
    #: forced outcomes that happened, (primitive run, "fail"/"giveup", simulated time)
    forced: tuple[tuple[int, str, float], ...] = ()
    dropped: tuple[str, ...] = ()       # books on no support at the end of the run
    #: primitive runs that were a SEARCH at the shelf holding the target (ground truth)
    target_searches: tuple[int, ...] = ()
    #: peak lift speed (m/s), base acceleration and base acceleration with a payload (m/s²)
    dynamics: tuple[float, float, float] = (0.0, 0.0, 0.0)

    @property
    def restored_ok(self) -> bool:
        return all(bool(r.get("restored")) for r in self.restores)

    @property
    def goal_possible(self) -> bool:
        """Whether the table still had a way to GOAL after the faults: the target did not
        vanish, no forced Give up fired, and no forced Fail hit the SEARCH of the shelf
        holding the target (a Fail of SEARCH says "not on this shelf" and the table never
        searches a shelf again). Each of those must end the run in GIVEUP, whatever the
        primitives do."""
        used = self.faults if self.kept is None else tuple(self.faults[k] for k in self.kept)
        vanished = any(f.get("fault") == "TargetFault" and f.get("kind") == "absent"
                       for f in used)
        gave_up = any(o == "giveup" for _, o, _ in self.forced)
        lost = any(o == "fail" and k in self.target_searches for k, o, _ in self.forced)
        return not (vanished or gave_up or lost)

    @property
    def clean(self) -> bool:
        return (self.status in ("goal", "giveup") and self.conformant and self.restored_ok
                and (self.status != "goal" or self.delivered) and not self.self_contacts)


class RunFn(Protocol):
    def __call__(self, index: int, seed: int, keep: tuple[int, ...] | None = None
                 ) -> WorldRun: ...


Progress = Callable[[int, int], None]


def failure_signature(r: WorldRun) -> tuple[str, str]:
    if r.status not in ("goal", "giveup"):
        return (r.status, r.check)
    if not r.conformant:
        return ("nonconformant", "")
    if r.status == "goal" and not r.delivered:
        return ("not-delivered", "")
    if r.self_contacts:
        return ("self-collision", "")
    return ("restore", "")


def _one(fn: RunFn, index: int, seed: int) -> WorldRun:
    return fn(index, seed)


def run_world_runs(fn: RunFn, runs: int, seed: int, *, workers: int = 1,
                   engine: str = "local", progress: Progress | None = None) -> list[WorldRun]:
    """Every run of the campaign, in index order."""
    seeds = run_seeds(seed, 0, runs)
    jobs = list(enumerate(seeds))
    out: dict[int, WorldRun] = {}

    def done(r: WorldRun) -> None:
        out[r.index] = r
        if progress:
            progress(len(out), runs)

    if engine == "ray":
        _ray(fn, jobs, workers, done)
    elif engine != "local":
        raise ValueError(f"unknown engine {engine!r} (expected local or ray)")
    elif workers <= 1:
        try:
            for i, s in jobs:
                done(fn(i, s))
        except KeyboardInterrupt:
            raise CampaignInterrupted([out[i] for i in sorted(out)], runs) from None
    else:
        # "spawn", never "fork": a simulated run renders through EGL, and a child forked from
        # a process that already holds an EGL context hangs when it makes its own renderer.
        # A dead worker's run is re-run once, then lost; Ctrl-C kills every worker at once
        # (campaigns.worker_pool). What did not finish is left out: the caller reports it.
        outcome = run_tasks(partial(_one_job, fn), jobs, workers=workers,
                            context=multiprocessing.get_context("spawn"),
                            on_done=lambda _k, r: done(r))
        if outcome.interrupted:
            raise CampaignInterrupted([out[i] for i in sorted(out)], runs)
        if outcome.lost:
            raise RunsLost([out[i] for i in sorted(out)], [jobs[k][0] for k in outcome.lost])
    return [out[i] for i in range(runs)]


class CampaignInterrupted(KeyboardInterrupt):
    """Ctrl-C during a multi-worker campaign: ``finished`` holds the runs that completed."""

    def __init__(self, finished: list[WorldRun], requested: int) -> None:
        super().__init__("interrupted")
        self.finished, self.requested = finished, requested


class RunsLost(Exception):
    """Some runs' worker process died twice; ``finished`` holds the others."""

    def __init__(self, finished: list[WorldRun], lost: list[int]) -> None:
        super().__init__(f"{len(lost)} runs lost")
        self.finished, self.lost = finished, lost


def _one_job(fn: RunFn, job: tuple[int, int]) -> WorldRun:
    return fn(job[0], job[1])


def _ray(fn: RunFn, jobs: Sequence[tuple[int, int]], workers: int,
         done: Callable[[WorldRun], None]) -> None:
    import ray

    if not ray.is_initialized():
        root = str(Path(__file__).resolve().parents[1])
        path = os.pathsep.join(p for p in (root, os.environ.get("PYTHONPATH", "")) if p)
        env = {"PYTHONPATH": path, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
        ray.init(num_cpus=max(workers, 1), include_dashboard=False, log_to_driver=False,
                 runtime_env={"env_vars": env})
    remote: Any = ray.remote(_one)
    ref = ray.put(fn)
    pending = [remote.remote(ref, i, s) for i, s in jobs]
    while pending:
        # Poll: a ray.wait with no timeout never runs Python signal handlers but SIGINT's, so
        # a hung run would outlast pytest-timeout (SIGALRM) and any alarm (docs/decisions.md).
        ready, pending = ray.wait(pending, num_returns=1, timeout=1.0)
        for r in ready:
            done(ray.get(r))


@dataclass(frozen=True, slots=True)
class ShrunkRun:
    signature: tuple[str, str]
    run: WorldRun
    keep: tuple[int, ...]
    tests: int
    seconds: float
    count: int = 1
    reruns: tuple[WorldRun, ...] = field(default_factory=tuple)


def shrink_faults(fn: RunFn, failing: WorldRun, *, budget: int = 8) -> ShrunkRun:
    """Drop faults from ``failing``'s list while the run still fails the same way
    (:func:`campaigns.shrink.ddmin`, at most ``budget`` re-runs: each one is a whole simulation)."""
    want = failure_signature(failing)
    t0 = time.perf_counter()
    tests = 0
    best = failing
    current = tuple(range(len(failing.faults)))

    def fails(keep: tuple[int, ...]) -> bool:
        nonlocal tests, best
        if tests >= budget:
            return False
        tests += 1
        r = fn(failing.index, failing.seed, keep)
        if not r.clean and failure_signature(r) == want:
            best = r
            return True
        return False

    current = ddmin(current, fails)
    return ShrunkRun(want, best, current, tests, time.perf_counter() - t0)
