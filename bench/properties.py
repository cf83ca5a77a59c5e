"""Temporal-property check time: aprim vs SPIN, end to end, on the same models.

Missions: the paper's Table 1 (11 rows) and ``bench/check_scaling.py``'s seeded fetch-segment
missions of about 100 and 1,000 rows (the 1,000-row one without cross edges, ``1000c``, so that
SPIN's state space stays finite in memory). Each gets the same four properties (absence,
response, precedence, existence — Dwyer patterns, all exported as ``ltl`` claims).

* ``aprim``: :func:`proofs.engines.property_check.check_properties` with the z3 engine — automaton
  translation, the product, the emptiness check, the certificates
  (:mod:`proofs.evidence.property_certificates`) and their re-check;
* ``spin``: Promela with the ``ltl`` claims, ``spin -a``, ``gcc -O0``, one ``pan -a -N`` per
  claim. Both verdict sets must agree (the script says so when they do not).

The ratio is SPIN's time over aprim's, measured in the same run.
SPIN's model keeps only SCC-local budget counters (exact here: no claim reads ``spent``).
Run: ``python bench/properties.py [--sizes 11 100 1000c] [--cap 300]``.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from bench.check_scaling import mission_text  # noqa: E402
from proofs.engines.property_check import check_properties  # noqa: E402
from proofs.evidence.certificates import recheck  # noqa: E402
from proofs.export.property_spin import spin_properties  # noqa: E402
from proofs.export.tools import ToolFailed  # noqa: E402
from proofs.verdict import VerdictStatus  # noqa: E402
from spec.loader import load_mission_text  # noqa: E402
from spec.model import Mission  # noqa: E402

PROPERTIES = """properties:
  search_never_holding: absence(primitive == SEARCH and holding)
  hold_until_release: response(holding, not holding or outcome == giveup)
  pick_after_located: precedence(located, primitive == PICK_OUT)
  ends: existence(primitive == GOAL or primitive == GIVEUP)
"""


def _mission(size: str) -> Mission:
    if size == "11":
        text = (ROOT / "spec/missions/book_fetch_table1.yaml").read_text()
        return load_mission_text(text + PROPERTIES, "table1.yaml")
    n = int(size.rstrip("c"))
    text = mission_text(n, 7 + n, cross_edges=not size.endswith("c"))
    return load_mission_text(text + PROPERTIES, f"scaling_{size}.yaml")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", nargs="+", default=["11", "100", "1000c"])
    ap.add_argument("--cap", type=float, default=300.0, help="seconds per SPIN step")
    args = ap.parse_args()
    print(f"{'size':>6} {'rows':>5} {'aprim s':>9} {'spin s':>9} {'spin/aprim':>10}  verdicts")
    for size in args.sizes:
        m = _mission(size)
        t0 = time.perf_counter()
        verdicts = check_properties(m, engine="z3")
        ok = all(recheck(v.certificate) for v in verdicts if v.certificate is not None)
        t_aprim = time.perf_counter() - t0
        with tempfile.TemporaryDirectory() as tmp:
            t1 = time.perf_counter()
            try:
                spin = spin_properties([replace(m, _index={})], Path(tmp), optimize="-O0",
                                       hash_bits=24, local_budgets=True, timeout=args.cap)
                got: dict[str, bool | None] | None = spin.verdicts[0]
            except ToolFailed as exc:
                got = None
                print(f"{size:>6} spin did not finish: {exc}", flush=True)
            t_spin = time.perf_counter() - t1
        ours = {v.obligation: v.status is VerdictStatus.PROVED for v in verdicts}
        agree = got is not None and all(ours[k] == v for k, v in got.items())
        shown = ", ".join(f"{k.split(':')[-1]}={'P' if ours[k] else 'R'}" for k in ours)
        certs = sum(1 for v in verdicts if v.certificate is not None)
        print(f"{size:>6} {len(m.rows):>5} {t_aprim:>9.2f} {t_spin:>9.2f} "
              f"{t_spin / t_aprim:>10.2f}  {shown}; {certs} certificates "
              f"{'re-checked' if ok else 'FAILED'}; SPIN {'agrees' if agree else 'DISAGREES'}",
              flush=True)


if __name__ == "__main__":
    main()
