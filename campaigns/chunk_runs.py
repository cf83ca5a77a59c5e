"""The worker side of a campaign: run a block of seeds, return a compact summary.

Everything here is a pure function of (:class:`CampaignSpec`, start, stop), so any split of
the runs over processes or Ray tasks gives the same merged result. Run ``i`` gets its seed from
the campaign seed by NumPy's ``SeedSequence`` (block ``i // 1024``, word ``i % 1024``),
independent of how the runs are chunked.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from campaigns.fault_plans import FaultPlan, Memo, Rates
from campaigns.shrink import Signature, signature
from planner.compiled import CompiledMission, Edge
from planner.executor import Executor, RunStatus
from planner.registry import Backend
from planner.search import Planner
from planner.verification import Verification
from spec.model import Mission, Outcome, RowKind

__all__ = [
    "CampaignSpec",
    "ChunkResult",
    "FailedRun",
    "ResettableBackend",
    "WorldFactory",
    "merge_chunks",
    "run_chunk",
    "run_seeds",
]

SEED_BLOCK = 1024


def run_seeds(seed: int, start: int, stop: int) -> list[int]:
    """The seeds of runs ``start..stop-1`` of a campaign with ``seed``."""
    out: list[int] = []
    block = start // SEED_BLOCK
    while block * SEED_BLOCK < stop:
        words = np.random.SeedSequence(seed, spawn_key=(block,)).generate_state(
            SEED_BLOCK, np.uint64)
        lo = max(start, block * SEED_BLOCK) - block * SEED_BLOCK
        hi = min(stop, (block + 1) * SEED_BLOCK) - block * SEED_BLOCK
        out.extend(int(w) for w in words[lo:hi])
        block += 1
    return out


class ResettableBackend(Backend, Protocol):
    """A backend a chunk reuses run after run: ``reset`` starts a new run, ``choices`` are the
    fault plan's outcomes of the current one (what a failing run's schedule is made of)."""

    choices: list[Outcome]

    def reset(self, fault_plan: FaultPlan, seed: int) -> None: ...


class WorldFactory(Protocol):
    """Builds a chunk's backend (picklable; the abstract backend's is
    :class:`backends.abstract_backend.BackendFactory`)."""

    def __call__(self, compiled: CompiledMission, plan: FaultPlan, seed: int,
                 memo: Memo | None = None) -> ResettableBackend: ...


@dataclass(frozen=True, slots=True)
class CampaignSpec:
    """What every worker needs (picklable)."""

    mission: Mission
    fault_plan: FaultPlan
    seed: int
    step_limit: int
    verification: Verification
    backend: WorldFactory
    keep: int = 3   # failing runs kept per failure signature per chunk


@dataclass(frozen=True, slots=True)
class FailedRun:
    index: int
    seed: int
    signature: Signature
    reason: str
    steps: int
    choices: tuple[Outcome, ...]


@dataclass(frozen=True, slots=True)
class ChunkResult:
    start: int
    stop: int
    statuses: tuple[tuple[str, int], ...]
    edges: tuple[tuple[Edge, int], ...]
    total_steps: int
    longest: tuple[int, int, int]          # steps, run index, seed
    failures: tuple[FailedRun, ...]
    signatures: tuple[tuple[Signature, int], ...]


def planner_rates(mission: Mission, plan: FaultPlan) -> Rates | None:
    return plan if isinstance(plan, Rates) else None


def make_executor(spec: CampaignSpec) -> Executor:
    compiled = CompiledMission(spec.mission)
    rates = planner_rates(spec.mission, spec.fault_plan)
    names = sorted({r.primitive for r in spec.mission.rows if r.kind is RowKind.ACTION})
    planner = Planner(compiled, rates=rates.as_mapping(names) if rates else None)
    return Executor(compiled, verification=spec.verification, step_limit=spec.step_limit,
                    planner=planner)


def run_chunk(spec: CampaignSpec, start: int, stop: int,
              executor: Executor | None = None) -> ChunkResult:
    """Run campaign runs ``start..stop-1``."""
    ex = executor or make_executor(spec)
    plan = spec.fault_plan
    world = spec.backend(ex.compiled, plan, 0, {})
    statuses: Counter[str] = Counter()
    edges: Counter[Edge] = Counter()
    sigs: Counter[Signature] = Counter()
    failures: list[FailedRun] = []
    total = 0
    longest = (-1, -1, 0)
    ok = (RunStatus.GOAL, RunStatus.GIVEUP)
    for index, seed in zip(range(start, stop), run_seeds(spec.seed, start, stop)):
        world.reset(plan, seed)
        result = ex.run(world, seed=seed, record=False)
        statuses[result.status.value] += 1
        edges.update(result.edges)
        total += result.steps
        if result.steps > longest[0]:
            longest = (result.steps, index, seed)
        if result.status not in ok:
            sig = signature(result)
            sigs[sig] += 1
            if sigs[sig] <= spec.keep:
                failures.append(FailedRun(index, seed, sig, result.reason, result.steps,
                                          tuple(world.choices)))
    return ChunkResult(start, stop, tuple(sorted(statuses.items())), tuple(sorted(edges.items())),
                       total, longest, tuple(failures), tuple(sorted(sigs.items())))


@dataclass(frozen=True, slots=True)
class Merged:
    runs: int
    statuses: dict[str, int]
    edges: dict[Edge, int]
    total_steps: int
    longest: tuple[int, int, int]
    failures: tuple[FailedRun, ...]      # first failing run of each signature, by run index
    signatures: dict[Signature, int]


def merge_chunks(chunks: list[ChunkResult]) -> Merged:
    """Combine chunk results (order-independent: the outcome depends only on the runs)."""
    chunks = sorted(chunks, key=lambda c: c.start)
    statuses: Counter[str] = Counter()
    edges: Counter[Edge] = Counter()
    sigs: Counter[Signature] = Counter()
    first: dict[Signature, FailedRun] = {}
    total, longest, runs = 0, (-1, -1, 0), 0
    for ch in chunks:
        runs += ch.stop - ch.start
        statuses.update(dict(ch.statuses))
        edges.update(dict(ch.edges))
        sigs.update(dict(ch.signatures))
        total += ch.total_steps
        if ch.longest[0] > longest[0]:
            longest = ch.longest
        for f in ch.failures:
            if f.signature not in first or f.index < first[f.signature].index:
                first[f.signature] = f
    return Merged(runs, dict(statuses), dict(edges), total, longest,
                  tuple(sorted(first.values(), key=lambda f: f.index)), dict(sigs))
