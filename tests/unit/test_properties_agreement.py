"""Agreement on temporal properties (issue 14): the z3 engine (product search + certificate
re-checked by a fresh z3 solver), the explicit engine and SPIN (``ltl`` claims of
the Promela export) give the same verdict on random mission x random formula pairs and on
every shipped property. Default tier: 40 pairs, no SPIN, and fixed fair-only pairs (judged on
fair runs, their certificates fairness rankings); slow tier: 300 pairs with SPIN
(tests/unit/test_fair_certificates.py: 300 random pairs on fair runs)."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from aprim.testing.strategies import format_missions as missions
from proofs.engines.ltl_lasso import holds_on_trace
from proofs.engines.property_check import check_properties
from proofs.evidence.certificates import recheck
from proofs.evidence.traces import replay
from proofs.export.crosscheck import spin_available
from proofs.export.promela_ltl import exportable
from proofs.export.property_spin import spin_properties
from proofs.verdict import VerdictStatus
from spec.loader import load_mission_text
from spec.model import Mission
from tests.unit.property_helpers import (
    FAIR_ROW,
    RESPONSE,
    book,
    formulas,
    table1_with,
    with_property,
)

_SETTINGS = dict(deadline=None, derandomize=True,
                 suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                        HealthCheck.filter_too_much])


def _engines_agree(m: Mission) -> VerdictStatus:
    (z,) = check_properties(m, engine="z3")
    (e,) = check_properties(m, engine="explicit")
    assert z.status is e.status, (m.properties[0].text, z.message, e.message)
    assert z.status is not VerdictStatus.UNKNOWN, z.message
    if z.status is VerdictStatus.PROVED:
        assert z.certificate is not None and recheck(z.certificate), z.message
    else:
        for v in (z, e):
            (trace,) = v.traces
            assert replay(m, trace) is None
            assert not holds_on_trace(m, m.properties[0].formula, trace)
    return z.status


@settings(max_examples=40, **_SETTINGS)  # type: ignore[arg-type]
@given(st.data())
def test_z3_and_explicit_agree_on_random_pairs(data: st.DataObject) -> None:
    m = data.draw(missions(max_rows=4))
    text = data.draw(formulas(m))
    _engines_agree(with_property(m, text))


def test_both_verdicts_occur_among_fixed_pairs() -> None:
    """Control for the random test: the generator's kind of formula gives both answers."""
    t1 = table1_with({"r": RESPONSE, "a": "absence(primitive == SEARCH and holding)"})
    got = {_engines_agree(with_property(t1, p.text)) for p in t1.properties}
    assert got == {VerdictStatus.PROVED, VerdictStatus.REFUTED}


#: Rows 1 and 2 fail to each other forever (an unfair loop: row 2's Success is always possible)
PING = """mission: ping
vars:
  x: {type: bool, init: false}
rows:
  - {id: 0, primitive: START, ok: 1}
  - {id: 1, primitive: MOVE_TO, param: A, post: x, ok: 2, fail: 2}
  - {id: 2, primitive: SEARCH, param: B, ok: 3, fail: 1}
  - {id: 3, primitive: GOAL}
  - {id: 4, primitive: GIVEUP}
"""
FAIR_ONLY = [(FAIR_ROW.replace("POST", "x").split("properties:")[0],
              "eventually (primitive == GOAL or primitive == GIVEUP)"),
             (FAIR_ROW.replace("POST", "x").split("properties:")[0],
              "response(outcome == fail, outcome == ok or primitive == GIVEUP)"),
             (PING, "eventually (primitive == GOAL or primitive == GIVEUP)"),
             (PING, "always (row == 2 implies eventually (row == 3 or primitive == GIVEUP))")]


def test_engines_agree_on_fair_only_pairs() -> None:
    """Properties that hold on fair runs only: both engines PROVE them on fair runs (the
    z3 engine's certificate, a fairness ranking, re-checked) and refute them on all runs."""
    for text, formula in FAIR_ONLY:
        m = load_mission_text(text, "fair_only.yaml")
        assert _engines_agree(with_property(m, formula, fair=True)) is VerdictStatus.PROVED, formula
        assert _engines_agree(with_property(m, formula)) is VerdictStatus.REFUTED, formula


def _spin_batch(pairs: list[Mission], workdir: Path) -> int:
    run = spin_properties(pairs, workdir, depth=200_000, hash_bits=18, optimize="-O0")
    compared = 0
    for m, spin in zip(pairs, run.verdicts):
        ours = {v.obligation: v for v in check_properties(m, engine="z3")}
        for obligation, holds in spin.items():
            v = ours[obligation]
            assert holds is not None, (m.name, obligation)
            assert holds == (v.status is VerdictStatus.PROVED), (m.properties, obligation, v.message)
            compared += 1
    return compared


needs_spin = pytest.mark.skipif(not spin_available(),
                                reason="SPIN needs 'spin' and 'gcc' (apt-get install spin gcc)")


@pytest.mark.slow
@needs_spin
@settings(max_examples=6, **_SETTINGS)  # type: ignore[arg-type]
@given(st.data())
def test_spin_agrees_on_300_random_pairs(tmp_path_factory: pytest.TempPathFactory,
                                         data: st.DataObject) -> None:
    pairs = []
    for _ in range(50):
        m = data.draw(missions(max_rows=4))
        text = data.draw(formulas(m, with_next=False))
        pairs.append(with_property(m, text))
        _engines_agree(pairs[-1])
    assert _spin_batch(pairs, tmp_path_factory.mktemp("spin")) == 50


@pytest.mark.slow
@needs_spin
def test_spin_agrees_on_every_shipped_property(tmp_path: Path) -> None:
    b = book()
    t1 = table1_with({"hold_until_release": RESPONSE,
                      "search_never_holding": "absence(primitive == SEARCH and holding)"})
    exported = [p for p in b.properties if exportable(p.formula)]
    assert len(exported) >= 4
    assert _spin_batch([b, t1], tmp_path) == len(exported) + 1 + 2
    for v in check_properties(b, engine="z3"):  # every shipped proof certified, re-checked
        assert v.status is VerdictStatus.PROVED and v.certificate is not None, v.message
        assert recheck(v.certificate), v.obligation
