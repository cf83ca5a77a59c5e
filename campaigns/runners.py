"""Where campaign chunks run: in this process, in local worker processes, or on Ray.

Every engine returns the same :class:`~campaigns.chunk_runs.ChunkResult` list for the same
chunks, since a chunk is a pure function of its spec and range. One worker runs in-process
(no start-up cost, memo tables shared by all chunks); K workers get one contiguous shard each,
split into a few chunks each for progress reporting. Ray (``aprim[ray]``) is imported only when
asked for; ``ray.init()`` without an address starts a local cluster.
"""

from __future__ import annotations

import multiprocessing
import os
from collections.abc import Callable
from dataclasses import dataclass
from functools import partial
from pathlib import Path
from typing import Any

from campaigns.chunk_runs import CampaignSpec, ChunkResult, make_executor, run_chunk
from campaigns.worker_pool import run_tasks

__all__ = ["ENGINES", "ChunkRun", "Progress", "chunk_ranges", "ray_available", "run_chunks",
           "run_chunks_checked"]

ENGINES = ("local", "ray")

#: ``progress(runs_done, runs_total)``
Progress = Callable[[int, int], None]


def chunk_ranges(runs: int, workers: int, per_worker: int = 4,
                 max_chunk: int = 25_000) -> list[tuple[int, int]]:
    """Split ``0..runs`` into contiguous chunks, about ``per_worker`` per worker."""
    if runs <= 0:
        return []
    count = max(1, min(runs, workers * per_worker))
    size = max(-(-runs // count), 1)
    size = min(size, max_chunk)
    return [(s, min(s + size, runs)) for s in range(0, runs, size)]


def ray_available() -> bool:
    try:
        import ray  # noqa: F401
    except ImportError:
        return False
    return True


@dataclass(frozen=True, slots=True)
class ChunkRun:
    """What came back: the finished chunks in order, the runs lost, whether it was cut short."""

    chunks: list[ChunkResult]
    lost: tuple[tuple[int, int], ...] = ()   # chunk ranges whose worker died twice / never ran
    interrupted: bool = False                # Ctrl-C: a partial campaign
    rerun: int = 0                           # runs re-run because their worker died


def run_chunks(spec: CampaignSpec, chunks: list[tuple[int, int]], *, workers: int = 1,
               engine: str = "local", progress: Progress | None = None) -> list[ChunkResult]:
    """Run every chunk; the list comes back in chunk order."""
    return run_chunks_checked(spec, chunks, workers=workers, engine=engine,
                              progress=progress).chunks


def run_chunks_checked(spec: CampaignSpec, chunks: list[tuple[int, int]], *, workers: int = 1,
                       engine: str = "local", progress: Progress | None = None) -> ChunkRun:
    """Run every chunk; a dead worker's chunks are re-run once, then reported lost; Ctrl-C
    stops every worker and returns what finished (see :mod:`campaigns.worker_pool`)."""
    total = sum(b - a for a, b in chunks)
    if engine == "ray":
        return ChunkRun(_run_ray(spec, chunks, workers, progress, total))
    if engine != "local":
        raise ValueError(f"unknown engine {engine!r} (expected one of {', '.join(ENGINES)})")
    if workers <= 1 or len(chunks) <= 1:
        ex = make_executor(spec)
        out: list[ChunkResult] = []
        done = 0
        for k, (a, b) in enumerate(chunks):
            try:
                out.append(run_chunk(spec, a, b, ex))
            except KeyboardInterrupt:
                return ChunkRun(out, tuple(chunks[k:]), True)
            done += b - a
            if progress:
                progress(done, total)
        return ChunkRun(out)
    return _run_processes(spec, chunks, workers, progress, total)


def _shard(spec: CampaignSpec, ranges: list[tuple[int, int]]) -> list[ChunkResult]:
    """One worker's contiguous share, with one executor (memo tables) for all its chunks."""
    ex = make_executor(spec)
    return [run_chunk(spec, a, b, ex) for a, b in ranges]


def _run_processes(spec: CampaignSpec, chunks: list[tuple[int, int]], workers: int,
                   progress: Progress | None, total: int) -> ChunkRun:
    method = "fork" if "fork" in multiprocessing.get_all_start_methods() else "spawn"
    ctx = multiprocessing.get_context(method)
    # Tasks of a few chunks each: long enough to amortise each worker's memo tables, short
    # enough for load balance and a moving progress bar.
    per_task = max(1, len(chunks) // (workers * 2))
    tasks = [chunks[i:i + per_task] for i in range(0, len(chunks), per_task)]
    done = 0

    def finished(k: int, _value: list[ChunkResult]) -> None:
        nonlocal done
        done += sum(b - a for a, b in tasks[k])
        if progress:
            progress(done, total)

    out = run_tasks(partial(_shard, spec), tasks, workers=workers, context=ctx,
                    on_done=finished)
    results = [r for k in sorted(out.results) for r in out.results[k]]
    lost = tuple(c for k in out.lost for c in tasks[k])
    rerun = sum(b - a for k in out.rerun for a, b in tasks[k])
    return ChunkRun(results, lost, out.interrupted, rerun)


def _run_ray(spec: CampaignSpec, chunks: list[tuple[int, int]], workers: int,
             progress: Progress | None, total: int) -> list[ChunkResult]:
    import ray

    if not ray.is_initialized():
        root = str(Path(__file__).resolve().parents[1])
        path = os.pathsep.join(p for p in (root, os.environ.get("PYTHONPATH", "")) if p)
        ray.init(num_cpus=max(workers, 1), include_dashboard=False, log_to_driver=False,
                 runtime_env={"env_vars": {"PYTHONPATH": path}})
    remote: Any = ray.remote(_shard)
    per_task = max(1, len(chunks) // (max(workers, 1) * 2))
    tasks = [chunks[i:i + per_task] for i in range(0, len(chunks), per_task)]
    spec_ref = ray.put(spec)
    refs = [remote.remote(spec_ref, t) for t in tasks]
    index = {ref: k for k, ref in enumerate(refs)}
    results: dict[int, list[ChunkResult]] = {}
    pending, done = list(refs), 0
    while pending:
        ready, pending = ray.wait(pending, num_returns=1, timeout=1.0)  # poll: see world_campaign
        for ref in ready:
            k = index[ref]
            results[k] = ray.get(ref)
            done += sum(b - a for a, b in tasks[k])
            if progress:
                progress(done, total)
    return [r for k in sorted(results) for r in results[k]]
