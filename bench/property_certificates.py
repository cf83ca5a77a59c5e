"""Temporal-property certificates: size and re-check cost, against the product search.

Per mission and obligation: the product's states, the certificate's claims (one per
(row, outcome, automaton node) triple), its size in bytes, and the time
z3 (in-process, a fresh solver per script: what ``aprim check`` pays) and cvc5 (the stand-alone
file, as ``aprim recheck --solver cvc5`` runs it) take to re-check it. The baseline, measured
in the same run, is the explicit engine's product search for the same obligations (the proof
without a certificate; building the certificates is the z3 engine's time over it); the ratio printed is re-check time over search time.

Missions: the shipped book mission (its nine obligations), ``book-fair`` (the book mission
with every budget removed, each Fail retried forever, and its eight properties judged on fair
runs: the fairness rankings; the baseline is then the fair product search) and
``bench/check_scaling.py``'s seeded fetch-segment mission of about 100 rows (seed 107, 95 rows)
with ``bench/properties.py``'s four properties.
Run: ``python bench/property_certificates.py [--missions book book-fair 100] [--no-cvc5]``.
"""

from __future__ import annotations

import argparse
import re
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from bench.check_scaling import mission_text  # noqa: E402
from bench.properties import PROPERTIES  # noqa: E402
from proofs.engines.property_check import check_properties  # noqa: E402
from proofs.evidence.certificate_assembly import CHECK_MARK  # noqa: E402
from proofs.evidence.certificate_solvers import Job, run_batch  # noqa: E402
from proofs.evidence.certificates import recheck  # noqa: E402
from proofs.evidence.property_certificates import standalone_file  # noqa: E402
from proofs.export.crosscheck import cvc5_available  # noqa: E402
from proofs.model.transition_relation import TransitionRelation  # noqa: E402
from proofs.verdict import VerdictStatus  # noqa: E402
from spec.loader import load_mission, load_mission_text  # noqa: E402
from spec.model import Mission  # noqa: E402


def _mission(name: str) -> Mission:
    if name == "book":
        return load_mission(ROOT / "spec/missions/book_fetch.yaml")
    if name == "book-fair":
        text = re.sub(r", retries: \d+(, exhausted: \d+)?", "",
                      (ROOT / "spec/missions/book_fetch.yaml").read_text())
        head, props = text.split("\nproperties:\n", 1)
        fair = [f"  {m.group(1)}: {{formula: '{m.group(2)}', fair: true}}"
                for m in re.finditer(r"^  (\w+): (.+)$", props, re.M)]
        return load_mission_text(head + "\nproperties:\n" + "\n".join(fair) + "\n",
                                 "book_fair.yaml")
    n = int(name)
    return load_mission_text(mission_text(n, 7 + n) + PROPERTIES, f"scaling_{n}.yaml")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--missions", nargs="+", default=["book", "book-fair", "100"])
    ap.add_argument("--no-cvc5", action="store_true")
    args = ap.parse_args()
    use_cvc5 = cvc5_available() and not args.no_cvc5
    print(f"{'mission':>8} {'obligation':<34} {'states':>7} {'claims':>6} {'KB':>7} "
          f"{'z3 s':>6} {'cvc5 s':>7}")
    for name in args.missions:
        m = _mission(name)
        t0 = time.perf_counter()
        check_properties(m, engine="explicit")
        search = time.perf_counter() - t0
        t0 = time.perf_counter()
        verdicts = check_properties(m, engine="z3")
        with_cert = time.perf_counter() - t0
        prelude = "(set-logic ALL)\n" + TransitionRelation(m).prelude()
        z3_total = cvc5_total = 0.0
        ok = True
        for v in verdicts:
            c = v.certificate
            if v.status is not VerdictStatus.PROVED or c is None:
                why = "(no certificate)" if v.status is VerdictStatus.PROVED else "(no proof)"
                print(f"{name:>8} {v.obligation:<34} {v.status.value} {why}")
                continue
            states = v.message.split(" product states")[0].rsplit("(", 1)[1]
            claims = c.notes[0].split(" claimed by ")[1].split(" ")[0]
            size = sum(len(s) for s in c.smtlib) / 1000
            t1 = time.perf_counter()
            good = recheck(c)
            t_z3 = time.perf_counter() - t1
            z3_total += t_z3
            t_cvc5 = float("nan")
            if use_cvc5:
                got = standalone_file(m, v.obligation, c, "; bench")
                assert got is not None
                text, labels = got
                body = CHECK_MARK + text.split(CHECK_MARK, 1)[1]
                t1 = time.perf_counter()
                bad = run_batch("cvc5", prelude, [Job("f", body, labels)], 120.0)
                t_cvc5 = time.perf_counter() - t1
                cvc5_total += t_cvc5
                good = good and not bad
            ok = ok and good
            print(f"{name:>8} {v.obligation:<34} {states:>7} {claims:>6} {size:>7.0f} "
                  f"{t_z3:>6.2f} {t_cvc5:>7.2f}{'' if good else '  FAILED'}",
                  flush=True)
        print(f"{name:>8} product search (baseline) {search:.2f} s; search + certificates "
              f"{with_cert:.2f} s (building them {with_cert - search:.2f} s); z3 re-check {z3_total:.2f} s = {z3_total / search:.2f}x the "
              f"search; cvc5 {cvc5_total:.2f} s = {cvc5_total / search:.2f}x; "
              f"{'all re-checked' if ok else 'SOME FAILED'}", flush=True)


if __name__ == "__main__":
    main()
