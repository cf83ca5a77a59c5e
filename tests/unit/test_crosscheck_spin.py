"""SPIN on our Promela exports agrees with ``proofs.check`` (z3 engine) on termination and
reachability, on the shipped missions and on 100 random ones (4 batches of 25 missions, one
compile per batch); every z3 certificate of those missions re-checks in cvc5."""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from aprim.testing.strategies import format_missions as missions
from proofs import check
from proofs.export.crosscheck import cvc5_available, cvc5_recheck, spin_available, spin_check_batch
from proofs.export.promela import DSTEP_LIMIT, promela_batch
from spec.model import Mission
from tests.unit.crosscheck_helpers import proved, shipped

# an external tool: `make test` runs these, `make test-fast` skips them
pytestmark = [pytest.mark.crosscheck,
              pytest.mark.skipif(not spin_available(),
                                 reason="SPIN needs 'spin' and 'gcc' (apt-get install spin gcc)")]

_FAST = {"depth": 200_000, "hash_bits": 18, "optimize": "-O0"}


def _compare(batch: list[Mission], workdir: Path, seen: Counter[tuple[bool, bool]],
             dstep_limit: int = DSTEP_LIMIT) -> None:
    run = spin_check_batch(batch, workdir, dstep_limit=dstep_limit,
                           **_FAST)  # type: ignore[arg-type]
    for mission, spin in zip(batch, run.verdicts):
        report = check(mission)
        want = (proved(report, "reachable"), proved(report, "termination"))
        assert (spin.reachable, spin.terminates) == want, (mission.name, spin)
        seen[want] += 1
        if cvc5_available():
            for v in report.verdicts:
                if v.certificate is not None:
                    answers = cvc5_recheck(v.certificate)
                    assert all(a.answer == "unsat" for a in answers), (v.obligation, answers)


def test_shipped_missions_agree(tmp_path: Path) -> None:
    seen: Counter[tuple[bool, bool]] = Counter()
    _compare(shipped(), tmp_path, seen)
    # book_fetch_table1 does not terminate; every other shipped mission proves both
    assert seen == Counter({(True, True): len(shipped()) - 1, (True, False): 1})


def test_one_mission_model_with_local_budgets(tmp_path: Path) -> None:
    for m in shipped():
        report = check(m)
        run = spin_check_batch([m], tmp_path, local_budgets=True, **_FAST)  # type: ignore[arg-type]
        (v,) = run.verdicts
        assert (v.reachable, v.terminates) == (proved(report, "reachable"),
                                               proved(report, "termination"))


def test_atomic_transitions_agree_with_d_step(tmp_path: Path) -> None:
    """A model over the d_step limit is written with atomic sequences (SPIN 6 refuses more
    than ~2,000 d_steps): with the limit forced to 0, SPIN's verdicts stay those of check."""
    seen: Counter[tuple[bool, bool]] = Counter()
    model = promela_batch(shipped(), dstep_limit=0)
    assert "atomic {" in model.text
    location = ""
    for line in model.text.splitlines():   # only self-loops stay d_steps
        if line.endswith("*/") and ":  /*" in line:
            location = line.split(":")[0]
        elif "d_step {" in line:
            assert line.split("goto ")[1].split()[0] == location, line
    assert "d_step {" in promela_batch(shipped()).text
    _compare(shipped(), tmp_path, seen, dstep_limit=0)
    # book_fetch_table1 does not terminate; every other shipped mission proves both
    assert seen == Counter({(True, True): len(shipped()) - 1, (True, False): 1})


@pytest.mark.slow  # long: make test runs it, make test-fast skips it
def test_random_missions_agree(tmp_path: Path) -> None:
    seen: Counter[tuple[bool, bool]] = Counter()
    batches = 0

    @settings(max_examples=4, derandomize=True, database=None, deadline=None,
              suppress_health_check=list(HealthCheck))
    @given(st.lists(missions(max_rows=5), min_size=25, max_size=25))
    def one(batch: list[Mission]) -> None:
        nonlocal batches
        batches += 1
        workdir = tmp_path / f"batch{batches}"
        workdir.mkdir()
        _compare(batch, workdir, seen)

    one()
    assert sum(seen.values()) == 100
    assert {(True, True), (True, False), (False, False)} <= set(seen), seen
