"""Every shipped bound mission in MuJoCo, timed: wall time, simulated seconds per wall and per
CPU second, time per primitive, rendering included (the overview recording and the pictures).

    MUJOCO_GL=egl python bench/mission.py [MISSION ...] [--seed S] [--no-record]

Default missions: every bundled mission that proves and every ``examples/*/*.yaml``, each with
a binding beside it (issue 13); each runs through its binding, exactly as ``aprim run`` does.

Baseline in the same run: the physics alone — the same number of simulated seconds of
``MujocoRobot.step`` with the robot standing (books asleep) — so the ratio says what the
primitives, vision, planning and rendering cost on top of the simulation. Target: ≥ 5× real
time on one core with rendering (docs/performance.md, "Mission (issue 8)").
"""

from __future__ import annotations

import argparse
import os
import resource
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from backends.binding import load_binding  # noqa: E402
from backends.bound import bind, find_binding  # noqa: E402
from backends.mujoco_mission import RECORD_EVERY  # noqa: E402
from backends.mujoco_run import run_in_sim  # noqa: E402
from planner.executor import Executor  # noqa: E402
from sim.mujoco_robot import MujocoRobot  # noqa: E402
from sim.world_loader import load_world, resolve_world_path  # noqa: E402
from spec.bundled import resolve_mission_path  # noqa: E402
from spec.loader import load_mission  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def _cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def shipped() -> list[str]:
    """Every bundled mission that proves and every example, each with a binding beside it."""
    from proofs import check
    from spec.bundled import bundled_missions

    found = [name for name, path in sorted(bundled_missions().items())
             if path.with_name(f"{name}.binding.yaml").exists()
             and check(load_mission(path)).all_proved]
    for p in sorted((ROOT / "examples").glob("*/*.yaml")):
        if not p.name.endswith(".binding.yaml") and p.with_name(
                p.name[:-5] + ".binding.yaml").exists():
            found.append(str(p))
    return found


def bench_one(name: str, seed: int, record: bool) -> tuple[str, float]:
    """Run ``name`` once, print its figures; returns (status, simulated s per CPU-second)."""
    mission = load_mission(resolve_mission_path(name))
    b = load_binding(find_binding(mission))
    world = load_world(resolve_world_path(b.world_arg() or "office"))
    bound = bind(mission, world, b)
    ex = Executor(mission)  # the check happens here, outside the timed part
    with tempfile.TemporaryDirectory() as tmp:
        w0, c0 = time.perf_counter(), _cpu()
        run = run_in_sim(mission, world, binding=bound, seed=seed, executor=ex,
                         out=Path(tmp) / "run" if record else None,
                         record_every=RECORD_EVERY if record else None)
        wall, cpu = time.perf_counter() - w0, _cpu() - c0
    sim = run.sim_seconds
    per: dict[str, list[float]] = defaultdict(lambda: [0.0, 0.0, 0.0])
    for m in run.measures:
        label = f"{m.primitive}({m.param})"
        per[label][0] += 1
        per[label][1] += m.sim_seconds
        per[label][2] += m.wall_seconds
    robot = MujocoRobot(world, seed=seed)
    b0, bc0 = time.perf_counter(), _cpu()
    while robot.time < sim:
        robot.step(0.02)
    base, base_cpu = time.perf_counter() - b0, _cpu() - bc0
    robot.close()
    print(f"== {mission.name}: {run.status}, {run.result.steps} steps, {sim:.1f} s simulated")
    print(f"wall {wall:.1f} s (CPU {cpu:.1f} s): {sim / wall:.2f}x real time wall, "
          f"{sim / cpu:.2f}x per CPU-second; recording {'on' if record else 'off'}")
    print(f"{'primitive':<22}{'runs':>5}{'sim s':>9}{'wall s':>9}{'x real':>8}")
    for label, (n, s_, w) in sorted(per.items(), key=lambda kv: -kv[1][2]):
        print(f"{label:<22}{int(n):>5}{s_:>9.1f}{w:>9.2f}{s_ / w if w else 0:>8.1f}")
    other = wall - sum(v[2] for v in per.values())
    print(f"{'(check, plan, pictures, report)':<36}{other:>9.2f}")
    print(f"baseline, physics only for {sim:.0f} s: {base:.1f} s wall, {base_cpu:.1f} s CPU "
          f"({sim / max(base_cpu, 1e-9):.1f}x per CPU-second); mission / physics-only CPU: "
          f"{cpu / max(base_cpu, 1e-9):.2f}x")
    return run.status, sim / cpu


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("missions", nargs="*", help="default: every shipped bound mission")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--no-record", action="store_true")
    args = ap.parse_args()
    results = [(n, *bench_one(n, args.seed, not args.no_record))
               for n in (args.missions or shipped())]
    print("== summary: simulated seconds per CPU-second, rendering "
          f"{'off' if args.no_record else 'included'} (target >= 5x)")
    for name, status, speed in results:
        print(f"{Path(name).stem:<24}{status:<10}{speed:>7.2f}x  "
              f"{'ok' if speed >= 5 else 'BELOW 5x'}")
    return 0 if all(st == "goal" for _, st, _ in results) else 1


if __name__ == "__main__":
    raise SystemExit(main())
