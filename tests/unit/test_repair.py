"""``aprim repair``: minimum cost against exhaustive enumeration, every repair proves, the
paper's table, unrepairable missions, the CLI."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import HealthCheck, assume, given, settings

from proofs import check
from repair import RepairStatus, repair
from repair.edits import Costs, edit_space
from spec.loader import load_mission, load_mission_text
from spec.strategies import mission_texts
from tests.unit.repair_oracle import cheapest_by_enumeration

ROOT = Path(__file__).resolve().parents[2]
MISSIONS = ROOT / "spec" / "missions"
HERE = Path(__file__).parent / "repair_missions"
MAX_EDITS = 2


def _against_enumeration(text: str, tmp: Path) -> None:
    path = tmp / "random.yaml"
    path.write_text(text)
    mission = load_mission(path)
    assume(not check(mission, validate=False).all_proved)
    result = repair(mission, max_edits=MAX_EDITS)
    space = edit_space(mission, Costs())
    if result.status is RepairStatus.REPAIRED:
        # the printed repair proves, from its own text, with both engines
        assert result.report is not None and result.report.all_proved
        assert result.text is not None
        assert check(load_mission_text(result.text, "r.yaml"), engine="explicit").all_proved
        # and nothing cheaper does
        assert cheapest_by_enumeration(space, MAX_EDITS, below=result.cost) is None
    else:
        assert result.status is RepairStatus.NONE, result.reason
        assert result.reason
        assert cheapest_by_enumeration(space, MAX_EDITS) is None


@settings(max_examples=15, derandomize=True, database=None, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow,
                                 HealthCheck.filter_too_much])
@given(mission_texts(max_rows=2, max_vars=2))
def test_repair_is_minimal_against_enumeration(tmp_path: Path, text: str) -> None:
    _against_enumeration(text, tmp_path)


@pytest.mark.slow
@settings(max_examples=200, derandomize=True, database=None, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow,
                                 HealthCheck.filter_too_much])
@given(mission_texts(max_rows=2, max_vars=2))
def test_repair_is_minimal_against_enumeration_200(tmp_path: Path, text: str) -> None:
    _against_enumeration(text, tmp_path)


def test_table1_repair_proves_and_is_no_larger_than_the_hand_repair() -> None:
    result = repair(load_mission(MISSIONS / "book_fetch_table1.yaml"))
    assert result.status is RepairStatus.REPAIRED
    assert result.report is not None and result.report.all_proved
    assert result.cost == 5 and len(result.edits) == 5
    assert "unsat" in result.minimality
    fields = {(e.row, e.field) for e in result.edits}
    assert {(1, "retries"), (3, "retries"), (4, "retries"), (5, "retries")} <= fields
    closes = {r.edit.row: r.closes for r in result.reasons}
    assert any("lasso [5 -fail-> 5]" in c for c in closes[5])
    # the hand repair in book_fetch.yaml touches rows 1, 3, 4, 5 and 10 (8 fields, a variable)
    assert result.text is not None and "# The paper's Table 1" in result.text


def test_unrepairable_mission_says_which_obligation_and_why() -> None:
    result = repair(load_mission(HERE / "post_contradicts_pre.yaml"))
    assert result.status is RepairStatus.NONE and result.exit_code() == 1
    assert "no-stuck" in result.reason and "rows[1].post" in result.reason
    # a control: letting repair weaken a pre finds the contract edit, and says so
    weak = repair(load_mission(HERE / "post_contradicts_pre.yaml"), contracts=True)
    assert weak.status is RepairStatus.REPAIRED and weak.contracts_edited


def test_proved_mission_needs_nothing() -> None:
    result = repair(load_mission(MISSIONS / "book_fetch.yaml"))
    assert result.status is RepairStatus.NOTHING and not result.edits and result.exit_code() == 0


def _cli(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.run([sys.executable, "-m", "aprim", "repair", *args], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=120)


def test_cli_repair_writes_out_atomically_and_exits(tmp_path: Path) -> None:
    out = tmp_path / "fixed.yaml"
    r = _cli("book_fetch_table1", "--out", str(out), "--json", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    data = json.loads(r.stdout)
    assert data["status"] == "repaired" and data["cost"] == 5
    assert out.read_text() == data["repaired_yaml"]
    assert [p.name for p in tmp_path.iterdir()] == ["fixed.yaml"]
    assert check(load_mission(out)).all_proved
    none = _cli(str(HERE / "post_contradicts_pre.yaml"), "--out", str(tmp_path / "n.yaml"),
                cwd=tmp_path)
    assert none.returncode == 1 and "NO REPAIR" in none.stdout
    assert not (tmp_path / "n.yaml").exists()
    bad = _cli(str(tmp_path / "missing.yaml"), cwd=tmp_path)
    assert bad.returncode == 2 and "Traceback" not in bad.stderr
    same = _cli(str(out), "--out", str(out), cwd=tmp_path)
    assert same.returncode == 2 and "--out" in same.stderr
