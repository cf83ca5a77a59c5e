"""Campaign throughput on the book mission: 1 worker, 2 workers, Ray — in one run.

Prints missions per second (wall clock, pool start-up included) and the ratios against the
one-worker baseline measured in the same run. Targets (issue 3): >= 5,000 abstract missions/s
per core, 2 workers >= 1.7x one worker.

    python bench/campaign_throughput.py [--runs 40000] [--seed 1] [--no-ray]
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from backends.abstract_campaign import run_campaign  # noqa: E402
from campaigns.fault_plans import Rates  # noqa: E402
from campaigns.runners import ray_available  # noqa: E402
from planner.verification import Verification  # noqa: E402
from spec.loader import load_mission  # noqa: E402

BOOK = Path(__file__).resolve().parents[1] / "spec" / "missions" / "book_fetch.yaml"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=40_000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--no-ray", action="store_true")
    args = ap.parse_args()
    mission = load_mission(BOOK)
    trusted = Verification.trusted("benchmark: the book mission is proved by `aprim check`")
    plan = Rates.failure(0.3)
    step_limit = 32  # the book mission's proved bound (planner.executor.default_step_limit)
    # warm-up: imports, first-touch memory
    run_campaign(mission, 500, seed=0, verification=trusted, fault_plan=plan,
                 step_limit=step_limit)
    rows: list[tuple[str, float]] = []
    baseline = None
    configs = [("local, 1 worker", 1, "local"), ("local, 2 workers", 2, "local")]
    if not args.no_ray and ray_available():
        configs.append(("ray, 2 workers", 2, "ray"))
    results = {}
    for label, workers, engine in configs:
        if engine == "ray":  # the cluster start-up is not part of a campaign's throughput
            run_campaign(mission, 2000, seed=0, workers=workers, engine="ray",
                         verification=trusted, fault_plan=plan, step_limit=step_limit)
        t0, c0 = time.perf_counter(), time.process_time()
        r = run_campaign(mission, args.runs, seed=args.seed, workers=workers, engine=engine,
                         verification=trusted, fault_plan=plan, step_limit=step_limit)
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        rate = args.runs / wall
        results[label] = r.to_dict()["outcomes"]
        if baseline is None:
            baseline = rate
            rows.append((label, rate))
            print(f"{label:18s} {rate:9.0f} missions/s  (wall {wall:.2f} s, "
                  f"{args.runs / cpu:.0f} missions per CPU-second in this process)")
        else:
            rows.append((label, rate))
            print(f"{label:18s} {rate:9.0f} missions/s  (wall {wall:.2f} s)  "
                  f"ratio {rate / baseline:.2f}x")
    same = len({str(v) for v in results.values()}) == 1
    print(f"identical outcomes across engines: {same}")
    print(f"cores: {os.cpu_count()}, load average: {os.getloadavg()[0]:.2f}")
    if "ray, 2 workers" in results:
        import ray

        ray.shutdown()
    return 0 if same else 1


if __name__ == "__main__":
    raise SystemExit(main())
