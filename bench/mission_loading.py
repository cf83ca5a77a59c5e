"""Reading a large mission: libyaml's parser under aprim's composer vs the pure-Python parser.

A chain of N MOVE_TO rows (the table of issue 15's timeout case) is written to a temporary
file and read by ``spec.loader.load_mission`` with the loader aprim uses (libyaml's C scanner
and parser, PyYAML's composer refusing aliases) and, as the baseline in the same run, with
PyYAML's pure-Python safe loader under the same composer (what aprim used before). Prints
seconds for each and the ratio baseline / aprim, per size; then how long a ``--timeout 2``
check of the biggest table takes to return (the timeout covers reading).

Run: ``python bench/mission_loading.py [--sizes 1000 10000 40000]``.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import spec.yaml_source as ys  # noqa: E402
from spec.loader import load_mission  # noqa: E402


def _chain(n: int) -> str:
    rows = ["  - {id: 0, primitive: START, ok: 1}"]
    rows += [f"  - {{id: {i}, primitive: MOVE_TO, post: c != old(c), ok: {i + 1}, fail: {i}, "
             "retries: 2}" for i in range(1, n + 1)]
    rows += [f"  - {{id: {n + 1}, primitive: GOAL}}", f"  - {{id: {n + 2}, primitive: GIVEUP}}"]
    return "mission: chain\nvars:\n  c: {type: bool, init: false}\nrows:\n" + "\n".join(rows)


def _load_seconds(path: Path) -> float:
    t0 = time.perf_counter()
    load_mission(path)
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[1000, 10000, 40000])
    args = ap.parse_args()
    fast = ys._NoAliasLoader
    print(f"{'rows':>7} {'aprim s':>9} {'pure-Python s':>14} {'ratio':>7}")
    with tempfile.TemporaryDirectory() as d:
        for n in args.sizes:
            path = Path(d) / f"chain{n}.yaml"
            path.write_text(_chain(n))
            ys._NoAliasLoader = fast  # type: ignore[misc]
            ours = _load_seconds(path)
            ys._NoAliasLoader = ys._PureNoAliasLoader  # type: ignore[misc]
            base = _load_seconds(path)
            ys._NoAliasLoader = fast  # type: ignore[misc]
            print(f"{n:>7} {ours:>9.2f} {base:>14.2f} {base / ours:>6.1f}x", flush=True)
        t0 = time.perf_counter()
        got = subprocess.run([sys.executable, "-m", "aprim", "check", str(path), "--timeout", "2"],
                             capture_output=True, text=True, cwd=ROOT)
        print(f"check --timeout 2 of {args.sizes[-1]} rows: exit {got.returncode} after "
              f"{time.perf_counter() - t0:.1f} s (Python start-up included): "
              f"{got.stdout.strip().splitlines()[-1] if got.stdout.strip() else got.stderr}")


if __name__ == "__main__":
    main()
