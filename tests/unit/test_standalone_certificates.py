"""Stand-alone certificates (issue #20): the independent transition relation against the
reference semantics, and every engine proof on random missions re-checked on it.

* The relation of :mod:`proofs.model.transition_relation`, asked by z3 state by state, has exactly
  the successors ``Semantics.steps`` gives (no more, no fewer) and the same stuck states.
* Every certificate ``check`` writes for a random mission (value-graph and all-Spacer paths)
  is accepted by ``recheck_dir``; the slow tier adds cvc5, more missions and hard tables.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pytest
import z3
from hypothesis import HealthCheck, given, settings

from aprim.testing.strategies import format_missions as missions
from proofs import check
from proofs.evidence.certificate_files import certificate_files, recheck_dir
from proofs.export.crosscheck import cvc5_available
from proofs.model.transition_relation import TransitionRelation
from spec.model import Mission, Outcome, Row
from spec.semantics import Semantics, State

ROOT = Path(__file__).resolve().parents[2]
MAX_STATES = 60


def _eval(ctx: z3.Context, text: str) -> str:
    return str(z3.Z3_eval_smtlib2_string(ctx.ref(), text)).strip()


def _state(rel: TransitionRelation, state: State, nxt: bool = False) -> str:
    names = rel.nxt if nxt else rel.cur
    parts = [f"(= {n} {rel.value(i, v)})" for i, (n, v) in enumerate(zip(names, state.values))]
    if not nxt:
        parts += [f"(= {rel.spent[b.id]} {k})" for b, k in zip(rel.budgeted, state.spent)]
    return "(and true " + " ".join(parts) + ")"


def _agrees(mission: Mission) -> None:
    sem = Semantics(mission)
    rel = TransitionRelation(mission)
    ctx = z3.Context()
    _eval(ctx, "(set-logic ALL)\n" + rel.prelude()
          + "\n".join(rel.row_definitions(r.id) for r in mission.rows))
    seen = {sem.initial()}
    todo = [sem.initial()]
    while todo and len(seen) < MAX_STATES:
        s = todo.pop()
        steps = list(sem.steps(s))
        moves = rel.moves.get(s.row, ())
        for st in steps:  # every semantic step is a move to the same row, values and budget
            t = st.target
            ok = [m for m in moves if m.target == t.row and m.outcome is st.outcome
                  and (m.budget == "retry") == (t.spent != s.spent)]
            assert ok, (s, st)
            got = _eval(ctx, f"(push 1)(assert (and {_state(rel, s)} {_state(rel, t, True)} "
                        f"(or {' '.join(m.name for m in ok)} false)))(check-sat)(pop 1)")
            assert got == "sat", (s, st)
            if t not in seen:
                seen.add(t)
                todo.append(t)
        for m in moves:  # and every move's solution from s is a semantic step
            targets = [st.target for st in steps if st.outcome is m.outcome
                       and st.target.row == m.target
                       and (m.budget == "retry") == (st.target.spent != s.spent)]
            others = " ".join(_state(rel, t, True) for t in targets)
            got = _eval(ctx, f"(push 1)(assert (and {_state(rel, s)} {m.name} "
                        f"(not (or false {others}))))(check-sat)(pop 1)")
            assert got == "unsat", (s, m)
        stuck = _eval(ctx, f"(push 1)(assert (and {_state(rel, s)} "
                      f"{rel.stuck(mission.row(s.row))}))(check-sat)(pop 1)")
        assert (stuck == "sat") == (sem.stuck(s) is not None), (s, sem.stuck(s))


@settings(max_examples=30, derandomize=True, database=None, deadline=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(missions(max_rows=5))
def test_the_relation_has_exactly_the_semantics_steps(mission: Mission) -> None:
    _agrees(mission)


def _accepted(mission: Mission, tmp: Path, solvers: tuple[str, ...], symbolic: bool) -> None:
    import proofs.engines.z3_engine as engine

    saved = engine.MAX_VALUE_NODES
    if symbolic:
        engine.MAX_VALUE_NODES = 0
    try:
        report = check(mission)
    finally:
        engine.MAX_VALUE_NODES = saved
    files = certificate_files(report)
    tmp.mkdir(parents=True, exist_ok=True)
    for name, text in files.items():
        (tmp / name).write_text(text)
    if not any(n.endswith(".smt2") for n in files):
        return  # nothing proved with a certificate
    got = recheck_dir(tmp, mission, solvers=solvers)
    assert got.accepted, got.problems


_COUNT = iter(range(10**6))


@settings(max_examples=15, derandomize=True, database=None, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(missions(max_rows=5))
def test_random_missions_certificates_recheck(tmp_path: Path, mission: Mission) -> None:
    _accepted(mission, tmp_path / str(next(_COUNT)), ("z3",), symbolic=False)


@pytest.mark.slow
@settings(max_examples=30, derandomize=True, database=None, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(missions(max_rows=5, max_vars=0, min_vars=0))
def test_variable_free_missions_certificates_recheck(tmp_path: Path, mission: Mission) -> None:
    """No variables: every definition and claim is nullary (``(define-fun |inv 2| () Bool
    ...)``), on both paths."""
    _accepted(mission, tmp_path / str(next(_COUNT)), ("z3",), symbolic=False)
    _accepted(mission, tmp_path / str(next(_COUNT)), ("z3",), symbolic=True)


@pytest.mark.slow
@settings(max_examples=150, derandomize=True, database=None, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(missions(max_rows=5))
def test_random_missions_certificates_recheck_with_both_solvers(tmp_path: Path,
                                                                mission: Mission) -> None:
    solvers = ("z3", "cvc5") if cvc5_available() else ("z3",)
    _accepted(mission, tmp_path / str(next(_COUNT)), solvers, symbolic=False)


@pytest.mark.slow
@settings(max_examples=20, derandomize=True, database=None, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(missions(max_rows=4))
def test_symbolic_path_certificates_recheck(tmp_path: Path, mission: Mission) -> None:
    """Spacer's interpretation (exact SCC-local counters included) as the claim."""
    _accepted(mission, tmp_path / str(next(_COUNT)), ("z3",), symbolic=True)


@pytest.mark.slow
@pytest.mark.parametrize("case", ["proved", "stuck", "livelock"])
def test_hard_table_certificates_recheck(tmp_path: Path, case: str) -> None:
    sys.path.insert(0, str(ROOT / "bench"))
    from hard_tables import hard_mission_text

    from spec.loader import load_mission_text

    mission = load_mission_text(hard_mission_text(60, 1, case), "hard.yaml")
    solvers = ("z3", "cvc5") if cvc5_available() else ("z3",)
    _accepted(mission, tmp_path, solvers, symbolic=False)


_GUARDED = """mission: guarded
vars:
  at: {type: enum, values: [base, shelf], init: base, physical: true}
  seen: {type: bool, init: false}
rows:
  - {id: 0, primitive: START, ok: 1}
  - {id: 1, primitive: MOVE_TO, param: SHELF, post: "at == shelf", on_fail: "seen", fail: 2, retries: 1, exhausted: 2, ok: 2}
  - {id: 2, primitive: SEARCH, pre: "at == shelf", post: "seen", ok: 3, fail: 1}
  - {id: 3, primitive: GOAL}
  - {id: 4, primitive: GIVEUP}
"""


def test_a_planted_relation_bug_is_caught(monkeypatch: pytest.MonkeyPatch) -> None:
    """Control: the relation agrees with the semantics on a row whose ``pre`` is false in a
    reachable state (stuck, no successors). Planted: a relation that forgets ``pre``."""
    from dataclasses import replace

    from spec.loader import load_mission_text

    mission = load_mission_text(_GUARDED, "guarded.yaml")
    _agrees(mission)
    original = TransitionRelation.guard

    def careless(self: TransitionRelation, row: Row, outcome: Outcome) -> str:
        return original(self, replace(row, pre=None), outcome)

    monkeypatch.setattr(TransitionRelation, "guard", careless)
    with pytest.raises(AssertionError):
        _agrees(mission)
