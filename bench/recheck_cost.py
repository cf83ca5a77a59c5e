"""Re-check cost of stand-alone certificates against the search that found them (issue #20).

For the shipped book mission (11 rows) and the tables of ``bench/check_scaling.py`` (the
"chain") and ``bench/hard_tables.py`` (the "proved" hard case) at ~100 / ~1,000 / 10,000
rows: the search (``check`` without its internal re-check), writing the certificates
(assembly), and ``recheck_dir`` with z3 and with cvc5, each measured in the same run; the
ratio is re-check seconds over search seconds. Wall-clock figures on a shared machine are
pessimistic; the ratio is what to compare.

    python bench/recheck_cost.py [--sizes 100,1000] [--solvers z3,cvc5] [--cases chain,proved]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

from check_scaling import mission_text  # noqa: E402
from hard_tables import hard_mission_text  # noqa: E402

from proofs import check  # noqa: E402
from proofs.evidence.certificate_files import certificate_files, recheck_dir  # noqa: E402
from spec.loader import load_mission, load_mission_text  # noqa: E402
from spec.model import Mission  # noqa: E402


def _mission(case: str, rows: int) -> Mission:
    if case == "book":
        return load_mission(ROOT / "spec" / "missions" / "book_fetch.yaml")
    text = mission_text(rows, 1) if case == "chain" else hard_mission_text(rows, 1, case)
    return load_mission_text(text, f"{case}-{rows}.yaml")


def measure(case: str, rows: int, solvers: list[str]) -> str:
    mission = _mission(case, rows)
    t0 = time.perf_counter()
    report = check(mission, validate=False)
    search = time.perf_counter() - t0
    t0 = time.perf_counter()
    files = certificate_files(report)
    assemble = time.perf_counter() - t0
    cells = []
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp)
        for name, text in files.items():
            (out / name).write_text(text)
        for solver in solvers:
            t0 = time.perf_counter()
            got = recheck_dir(out, mission, solvers=(solver,))
            spent = time.perf_counter() - t0
            verdict = "ok" if got.accepted else "REJECTED"
            cells.append(f"{solver} {spent:7.2f} s ({spent / search:5.1f}x, {verdict})")
    size = sum(len(t) for n, t in files.items() if n.endswith(".smt2")) / 1e6
    scripts = sum(1 for n in files if n.endswith(".smt2"))
    return (f"{case:7} {len(mission.rows):6} rows  search {search:7.2f} s  assemble "
            f"{assemble:6.2f} s  {scripts} scripts {size:6.1f} MB  " + "  ".join(cells))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sizes", default="100,1000", help="table sizes (default 100,1000)")
    ap.add_argument("--solvers", default="z3,cvc5", help="solvers (default z3,cvc5)")
    ap.add_argument("--cases", default="book,chain,proved",
                    help="book, chain (check_scaling), proved (hard_tables)")
    args = ap.parse_args()
    solvers = args.solvers.split(",")
    for case in args.cases.split(","):
        for rows in ([11] if case == "book" else [int(s) for s in args.sizes.split(",")]):
            print(measure(case, rows, solvers), flush=True)


if __name__ == "__main__":
    main()
