"""``aprim repair``: minimum cost against exhaustive enumeration, every repair proves, the
paper's table, unrepairable missions, the CLI."""

from __future__ import annotations

import json
import os
import random
import subprocess
import sys
from collections import Counter
from pathlib import Path

import pytest

from proofs import check
from repair import RepairStatus, repair
from repair.edits import Costs, edit_space
from spec.loader import load_mission, load_mission_text
from tests.unit.repair_oracle import cheapest_by_enumeration

ROOT = Path(__file__).resolve().parents[2]
MISSIONS = ROOT / "spec" / "missions"
HERE = Path(__file__).parent / "repair_missions"
MAX_EDITS = 2


_POOL = ("a", "not a", "b", "not b", "a and b", "a or b", "not a and not b")


def random_refuted_text(rng: random.Random, max_rows: int = 3) -> str:
    """A small mission in the book task's shape: a chain of action rows to GOAL with random
    Fail edges (self-loops, back edges, GIVEUP, open), some budgets, sometimes a recovery row
    without a pre, a decision row, a missing successor, contracts drawn from a small pool
    (so a post may contradict the next pre)."""
    n = rng.randint(1, max_rows)
    goal, giveup = n + 1, n + 2
    recovery = n + 3 if rng.random() < 0.5 else None
    lines = ["mission: random_refuted", "vars:",
             f"  a: {{type: bool, init: {rng.choice(['true', 'false'])}, physical: true}}",
             f"  b: {{type: bool, init: {rng.choice(['true', 'false'])}}}"]
    if rng.random() < 0.3:
        lines.append(f'goal: "{rng.choice(_POOL)}"')
    lines += ["rows:", "  - {id: 0, primitive: START, ok: 1}"]
    for rid in range(1, n + 1):
        decision = rng.random() < 0.2
        fields = [f"id: {rid}", f"primitive: {'CHANGE' if decision else 'MOVE_TO'}"]
        if decision:
            fields.append(f'ok_if: "{rng.choice(_POOL)}"')
        if rng.random() < 0.4:
            fields.append(f'pre: "{rng.choice(_POOL)}"')
        if rng.random() < 0.5:
            fields.append(f'post: "{rng.choice(_POOL)}"')
        if rng.random() < 0.9:
            fields.append(f"ok: {rid + 1 if rid < n else goal}")
        fail = rng.choice([rid, rid, max(1, rid - 1), giveup, recovery, None])
        if fail is not None:
            fields.append(f"fail: {fail}")
        if rng.random() < 0.25:
            fields.append(f"retries: {rng.randint(0, 2)}")
        lines.append("  - {" + ", ".join(fields) + "}")
    lines += [f"  - {{id: {goal}, primitive: GOAL}}", f"  - {{id: {giveup}, primitive: GIVEUP}}"]
    if recovery is not None:
        lines.append(f"  - {{id: {recovery}, primitive: MOVE_TO, param: HOME, post: not a, "
                     f"ok: {giveup}, fail: {giveup}}}")
    return "\n".join(lines) + "\n"


def _against_enumeration(count: int, seed: int, tmp: Path) -> Counter[str]:
    """Repair ``count`` refuted missions and check each against exhaustive enumeration."""
    rng = random.Random(seed)
    seen: Counter[str] = Counter()
    while sum(seen.values()) < count:
        text = random_refuted_text(rng)
        path = tmp / "random.yaml"
        path.write_text(text)
        mission = load_mission(path)
        if check(mission, validate=False).all_proved:
            continue
        result = repair(mission, max_edits=MAX_EDITS)
        space = edit_space(mission, Costs())
        seen[result.status.value] += 1
        if result.status is RepairStatus.REPAIRED:
            # the printed repair proves, from its own text, with both engines
            assert result.report is not None and result.report.all_proved, text
            assert result.text is not None
            assert check(load_mission_text(result.text, "r.yaml"), engine="explicit").all_proved
            # and nothing cheaper does (the explicit engine enumerates every cheaper set)
            assert cheapest_by_enumeration(space, MAX_EDITS, below=result.cost) is None, text
        else:
            assert result.status is RepairStatus.NONE, (text, result.reason)
            assert result.reason
            assert cheapest_by_enumeration(space, MAX_EDITS) is None, text
    return seen


def test_repair_is_minimal_against_enumeration(tmp_path: Path) -> None:
    seen = _against_enumeration(15, seed=19, tmp=tmp_path)
    assert seen["repaired"] >= 5 and seen["none"] >= 1, seen


@pytest.mark.slow
def test_repair_is_minimal_against_enumeration_200(tmp_path: Path) -> None:
    seen = _against_enumeration(200, seed=1919, tmp=tmp_path)
    assert seen["repaired"] >= 60 and seen["none"] >= 5, seen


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
    assert "no-stuck" in result.reason and "row 1 (APPROACH).post" in result.reason
    # a control: letting repair weaken a pre finds the contract edit, and says so
    weak = repair(load_mission(HERE / "post_contradicts_pre.yaml"), contracts=True)
    assert weak.status is RepairStatus.REPAIRED and weak.contracts_edited


def test_proved_mission_needs_nothing() -> None:
    import aprim

    result = aprim.repair("book_fetch")  # the façade, by bundled name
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
