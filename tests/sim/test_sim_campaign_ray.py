"""`aprim campaign --backend sim --engine ray`: Ray runs the same simulated runs as the local
engine. Run ``i`` of campaign ``seed`` is a pure function of its seed, so the engine that ran
it must not show in what it left (only its wall time may differ)."""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator

import pytest

from backends.mujoco_campaign import run_sim_campaign
from campaigns.runners import ray_available
from campaigns.world_campaign import WorldRun
from campaigns.world_summary import WorldCampaignResult
from planner.verification import verify
from sim.world import World
from spec.bundled import resolve_mission_path
from spec.loader import load_mission

pytestmark = [
    pytest.mark.slow,
    pytest.mark.xdist_group("ray"),  # one Ray cluster at a time under `make test`'s two workers
    pytest.mark.skipif(not ray_available(), reason="ray is not installed (aprim[ray])"),
    # well under the global 1500 s: two 2-run campaigns take about 2 min on 2 cores
    pytest.mark.timeout(600),
]


@pytest.fixture
def no_ray_cluster() -> Iterator[None]:
    """Start the test without a Ray cluster, so the engine's own ``ray.init`` (the one the
    command line uses) starts it, and leave none behind."""
    import ray

    ray.shutdown()   # a cluster another test left would be reused, without this engine's env
    try:
        yield
    finally:
        ray.shutdown()


def _campaign(office: World, engine: str) -> WorldCampaignResult:
    mission = load_mission(resolve_mission_path("book_fetch"))
    # no shrinking: it re-runs a failing run in this process, whichever engine ran it
    return run_sim_campaign(mission, office, 2, seed=3, verification=verify(mission),
                            workers=2, engine=engine, shrink=False)


def _sim_only(r: WorldRun) -> WorldRun:
    """``r`` without its wall-clock times (the run's and each Fail measurement's)."""
    restores = tuple({k: v for k, v in m.items() if k != "wall_seconds"} for m in r.restores)
    return dataclasses.replace(r, wall_seconds=0.0, restores=restores)


def test_ray_engine_gives_the_local_engines_runs(office: World, no_ray_cluster: None) -> None:
    ray_result = _campaign(office, "ray")
    local = _campaign(office, "local")
    assert ray_result.engine == "ray" and local.engine == "local"
    assert [r.index for r in ray_result.runs] == [0, 1]
    for got, want in zip(ray_result.runs, local.runs, strict=True):
        assert got.status != "error", (got.index, got.reason)   # e.g. no renderer in a worker
        assert (got.index, got.seed, got.status, got.faults, got.outcomes, got.steps) == (
            want.index, want.seed, want.status, want.faults, want.outcomes, want.steps)
        # everything else too, sim time and restore measurements included (the same floats)
        assert _sim_only(got) == _sim_only(want)
    assert ray_result.predicted_goal == local.predicted_goal
