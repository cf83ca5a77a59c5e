"""cvc5 re-checks z3's certificates (``forall`` scripts included) and is not a rubber stamp."""

from __future__ import annotations

import pytest

from proofs import Certificate, check
from proofs.export.crosscheck import cvc5_available, cvc5_check_script, cvc5_recheck
from tests.unit.crosscheck_helpers import shipped

# an external tool: `make test` runs these, `make test-fast` skips them
pytestmark = [pytest.mark.crosscheck,
              pytest.mark.skipif(not cvc5_available(),
                                 reason="the cvc5 Python package is not installed (pip install cvc5)")]


def test_every_certificate_of_the_shipped_missions_is_unsat() -> None:
    scripts = 0
    certificates = 0
    for m in shipped():
        for v in check(m).verdicts:
            if v.certificate is None:
                # a temporal obligation (issue 14) proved on a product too large to certify
                # says so in its verdict; every other proof carries a certificate
                uncertified = (v.obligation == "giveup" or v.obligation.startswith("property:")) \
                    and "no certificate" in v.message
                assert v.obligation in ("well-formed", "reachable") or uncertified \
                    or v.status.value != "proved", v
                continue
            answers = cvc5_recheck(v.certificate)
            assert answers and all(a.answer == "unsat" for a in answers), (m.name, answers)
            certificates += 1
            scripts += len(answers)
    # book_fetch: reachable has a witness, four proved obligations carry certificates;
    # table1: goal. Each certificate has at least one verification condition.
    assert certificates >= 5 and scripts >= certificates


def test_a_broken_certificate_is_not_unsat() -> None:
    (m,) = [m for m in shipped() if m.name == "book_fetch"]
    (v,) = [v for v in check(m).verdicts if v.obligation == "goal"]
    assert v.certificate is not None
    # keep the declarations and check-sat only (assertions span lines): each must be sat
    broken = tuple("\n".join(ln for ln in s.splitlines()
                             if ln.startswith(("(set-logic", "(declare-fun", "(check-sat"))
                             ) + "\n" for s in v.certificate.smtlib[:3])
    answers = cvc5_recheck(Certificate(v.certificate.kind, broken))
    assert [a.answer for a in answers] == ["sat"] * len(broken)


def test_answers_sat_unsat_and_errors() -> None:
    assert cvc5_check_script("(set-logic QF_LIA)(declare-fun x () Int)"
                             "(assert (> x 0))(check-sat)") == "sat"
    assert cvc5_check_script("(set-logic QF_LIA)(declare-fun x () Int)"
                             "(assert (and (> x 0) (< x 1)))(check-sat)") == "unsat"
    assert cvc5_check_script("(set-logic LIA)(assert (forall ((y Int)) (> y 0)))"
                             "(check-sat)") == "unsat"
    assert cvc5_check_script("(set-logic QF_LIA)(assert (> x 0))(check-sat)").startswith(
        "error:")
