"""Repair speed: time to a minimum-cost repair at about 11, 100 and 1,000 rows, against the
exhaustive baseline (every edit set in order of cost, each checked) where that finishes.

The missions are bench/check_scaling.py's seeded fetch-segment chains with the retry budget
taken off ``k`` randomly chosen rows (so ``k`` Fail cycles can repeat forever); the table of
11 rows are the paper's Table 1 as printed (cost 5) and, first, ``book_fetch.yaml`` with row
5's budget taken off (cost 1), where the baseline finishes. Prints, per size: rows, candidate edits, the
repair's cost, its checks and seconds (search + the from-scratch check of the patched text),
the exhaustive baseline's seconds (or ``>cap`` with the number of edit sets it checked) and
the ratio baseline / repair.
Run: ``python bench/repair_speed.py [--cap 60] [--sizes 11 100 1000]``.
"""

from __future__ import annotations

import argparse
import random
import re
import sys
import tempfile
import time
from itertools import combinations
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

from check_scaling import mission_text  # noqa: E402

from proofs import check  # noqa: E402
from repair import repair  # noqa: E402
from repair.edits import Costs, apply_edits, edit_space  # noqa: E402
from spec.loader import load_mission  # noqa: E402
from spec.model import Mission  # noqa: E402


def broken_text(rows: int, seed: int, k: int) -> str:
    """A fetch-chain mission with the budget taken off ``k`` rows without ``exhausted``."""
    lines = mission_text(rows, seed, cross_edges=False).splitlines()
    rng = random.Random(seed)
    candidates = [i for i, line in enumerate(lines)
                  if "retries:" in line and "exhausted" not in line]
    for i in rng.sample(candidates, min(k, len(candidates))):
        lines[i] = re.sub(r", retries: \d+", "", lines[i])
    return "\n".join(lines) + "\n"


def exhaustive(mission: Mission, cap: float) -> tuple[float | None, int, int | None]:
    """Seconds to the cheapest proving edit set by enumeration (None past ``cap``)."""
    space = edit_space(mission, Costs())
    edits = space.edits()
    t0 = time.perf_counter()
    checked = 0
    # enumerate by total cost: sizes grow with cost (every cost >= 1)
    for cost in range(0, 4 * len(edits) + 1):
        for size in range(cost + 1):
            for combo in combinations(edits, size):
                if time.perf_counter() - t0 > cap:
                    return None, checked, None
                if sum(e.cost for e in combo) != cost or not space.valid(combo):
                    continue
                checked += 1
                if check(apply_edits(mission, combo), validate=False).all_proved:
                    return time.perf_counter() - t0, checked, cost
    return time.perf_counter() - t0, checked, None


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--cap", type=float, default=60.0, help="exhaustive baseline cap, s")
    parser.add_argument("--sizes", type=int, nargs="*", default=[11, 100, 1000])
    parser.add_argument("--seed", type=int, default=7)
    args = parser.parse_args()
    print(f"{'mission':<14} {'rows':>6} {'edits':>6} {'cost':>5} {'checks':>6} {'repair s':>9} "
          f"{'exhaustive s':>13} {'sets':>7} {'ratio':>8}")
    with tempfile.TemporaryDirectory(prefix="aprim-bench-repair-") as where:
        _run(args, Path(where))


def _run(args: argparse.Namespace, tmp: Path) -> None:
    cases: list[tuple[str, int]] = [("one", 11)] if 11 in args.sizes else []
    cases += [("size", size) for size in args.sizes]
    for case, size in cases:
        if case == "one":  # book_fetch.yaml with row 5's budget taken off: cost 1
            text = (ROOT / "spec" / "missions" / "book_fetch.yaml").read_text()
            path = tmp / "book_fetch_one.yaml"
            path.write_text(text.replace("fail: 5, retries: 3, exhausted: 9", "fail: 5"))
        elif size <= 11:
            path = ROOT / "spec" / "missions" / "book_fetch_table1.yaml"
        else:
            path = tmp / f"broken_{size}.yaml"
            path.write_text(broken_text(size, args.seed + size, k=max(2, size // 100)))
        mission = load_mission(path)
        n_edits = len(edit_space(mission, Costs()).edits())
        t0 = time.perf_counter()
        result = repair(mission)
        seconds = time.perf_counter() - t0
        base, sets, base_cost = exhaustive(mission, args.cap)
        if base is not None:
            assert base_cost == result.cost, (base_cost, result.cost)
        cell = f">{args.cap:g}" if base is None else f"{base:.2f}"
        ratio = (f">{args.cap / seconds:.1f}x" if base is None else f"{base / seconds:.1f}x")
        label = ("book_fetch-r5" if case == "one" else "table1" if size <= 11 else "chain")
        print(f"{label:<14} {len(mission.rows):>6} {n_edits:>6} {result.cost:>5} {result.checks:>6} "
              f"{seconds:>9.2f} {cell:>13} {sets:>7} {ratio:>8}", flush=True)


if __name__ == "__main__":
    main()
