"""Where campaign chunks run: in this process, in local worker processes, or on Ray.

Every engine returns the same :class:`~planner.campaign_runs.ChunkResult` list for the same
chunks, since a chunk is a pure function of its spec and range. One worker runs in-process
(no start-up cost, memo tables shared by all chunks); K workers get one contiguous shard each,
split into a few chunks each for progress reporting. Ray (``aprim[ray]``) is imported only when
asked for; ``ray.init()`` without an address starts a local cluster.
"""

from __future__ import annotations

import multiprocessing
import os
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from pathlib import Path
from typing import Any

from planner.campaign_runs import CampaignSpec, ChunkResult, make_executor, run_chunk

__all__ = ["ENGINES", "Progress", "chunk_ranges", "ray_available", "run_chunks"]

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


def run_chunks(spec: CampaignSpec, chunks: list[tuple[int, int]], *, workers: int = 1,
               engine: str = "local", progress: Progress | None = None) -> list[ChunkResult]:
    """Run every chunk; the list comes back in chunk order."""
    total = sum(b - a for a, b in chunks)
    if engine == "ray":
        return _run_ray(spec, chunks, workers, progress, total)
    if engine != "local":
        raise ValueError(f"unknown engine {engine!r} (expected one of {', '.join(ENGINES)})")
    if workers <= 1 or len(chunks) <= 1:
        ex = make_executor(spec)
        out, done = [], 0
        for a, b in chunks:
            out.append(run_chunk(spec, a, b, ex))
            done += b - a
            if progress:
                progress(done, total)
        return out
    return _run_processes(spec, chunks, workers, progress, total)


def _shard(spec: CampaignSpec, ranges: list[tuple[int, int]]) -> list[ChunkResult]:
    """One worker's contiguous share, with one executor (memo tables) for all its chunks."""
    ex = make_executor(spec)
    return [run_chunk(spec, a, b, ex) for a, b in ranges]


def _run_processes(spec: CampaignSpec, chunks: list[tuple[int, int]], workers: int,
                   progress: Progress | None, total: int) -> list[ChunkResult]:
    method = "fork" if "fork" in multiprocessing.get_all_start_methods() else "spawn"
    ctx = multiprocessing.get_context(method)
    # Tasks of a few chunks each: long enough to amortise each worker's memo tables, short
    # enough for load balance and a moving progress bar.
    per_task = max(1, len(chunks) // (workers * 2))
    tasks = [chunks[i:i + per_task] for i in range(0, len(chunks), per_task)]
    results: dict[int, list[ChunkResult]] = {}
    done = 0
    with ProcessPoolExecutor(max_workers=workers, mp_context=ctx) as pool:
        futures: dict[Future[list[ChunkResult]], int] = {
            pool.submit(_shard, spec, t): k for k, t in enumerate(tasks)}
        pending = set(futures)
        while pending:
            finished, pending = wait(pending, return_when=FIRST_COMPLETED)
            for fut in finished:
                k = futures[fut]
                results[k] = fut.result()
                done += sum(b - a for a, b in tasks[k])
                if progress:
                    progress(done, total)
    return [r for k in sorted(results) for r in results[k]]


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
