"""Contracts over wide domains and a timeout for the whole check (issue #20, fixes 4 and #15).

A post over an int with 10^6 + 1 values (or 30 free bools, or two wide ints) used to crash
both engines with ``ValueError: a contract leaves N candidate states`` (exit 1, "refuted"):
the symbolic path was taken, then a trace was replayed by enumerating the same post. Now the
z3 engine decides them symbolically (traces are checked step by step, never enumerated), the
explicit engine says UNKNOWN naming the contract (exit 3), and ``export --to prism`` gives a
located one-line error (exit 2) and writes nothing.
"""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

import pytest

from proofs import VerdictStatus, check, to_smtlib
from proofs.evidence.traces import replay
from proofs.export.smtlib import ExportTimedOut
from spec.loader import load_mission, load_mission_text
from spec.model import Mission
from spec.yaml_source import LoadTimedOut

ROOT = Path(__file__).resolve().parents[2]


def _wide_int() -> str:
    return """\
mission: wide_int
vars:
  x: {type: int, min: 0, max: 1000000, init: 0}
goal: x >= 5
rows:
  - {id: 0, primitive: START, ok: 1}
  - {id: 1, primitive: MOVE_TO, post: x >= 5, ok: 2, fail: 1, retries: 2}
  - {id: 2, primitive: GOAL}
  - {id: 3, primitive: GIVEUP}
"""


def _free_bools(n: int = 30) -> str:
    decl = "\n".join(f"  b{i}: {{type: bool, init: false}}" for i in range(n))
    post = " and ".join(f"(b{i} or not b{i})" for i in range(n))
    return f"""mission: free_bools
vars:
{decl}
rows:
  - {{id: 0, primitive: START, ok: 1}}
  - {{id: 1, primitive: SEARCH, post: "{post}", ok: 2, fail: 3}}
  - {{id: 2, primitive: GOAL}}
  - {{id: 3, primitive: GIVEUP}}
"""


def _two_ints() -> str:
    return """\
mission: two_ints
vars:
  x: {type: int, min: 0, max: 3000, init: 0}
  y: {type: int, min: 0, max: 3000, init: 0}
invariants:
  small: x + y <= 5
rows:
  - {id: 0, primitive: START, ok: 1}
  - {id: 1, primitive: MOVE_TO, post: x + y == 6, ok: 2, fail: 3}
  - {id: 2, primitive: GOAL}
  - {id: 3, primitive: GIVEUP}
"""


def _unused_ints(n: int = 40) -> str:
    decl = "\n".join(f"  u{i}: {{type: int, min: 0, max: 1000000, init: 0}}" for i in range(n))
    return f"""mission: unused_ints
vars:
{decl}
rows:
  - {{id: 0, primitive: START, ok: 1}}
  - {{id: 1, primitive: MOVE_TO, ok: 2, fail: 1, retries: 2}}
  - {{id: 2, primitive: GOAL}}
  - {{id: 3, primitive: GIVEUP}}
"""


def _load(text: str) -> Mission:
    return load_mission_text(text, "wide.yaml")


@pytest.mark.parametrize("text", [_wide_int(), _free_bools(), _unused_ints()],
                         ids=["int-1e6", "30-bools", "40-unused-ints"])
def test_z3_decides_wide_posts(text: str) -> None:
    mission = _load(text)
    report = check(mission, timeout=60)
    assert {v.status for v in report.verdicts} == {VerdictStatus.PROVED}, \
        [(v.obligation, v.message) for v in report.verdicts]
    for v in report.verdicts:
        for t in v.traces:
            assert replay(mission, t) is None


def test_z3_refutes_on_two_wide_ints_with_a_real_trace() -> None:
    """The control: a wide post that breaks an invariant is REFUTED with a replayed trace."""
    mission = _load(_two_ints())
    report = check(mission, timeout=60)
    inv = next(v for v in report.verdicts if v.obligation == "invariant:small")
    assert inv.status is VerdictStatus.REFUTED
    (trace,) = inv.traces
    assert replay(mission, trace) is None
    last = dict(trace.steps[-1].values)
    assert int(last["x"]) + int(last["y"]) == 6
    assert report.exit_code() == 1


@pytest.mark.parametrize("text", [_wide_int(), _free_bools(), _two_ints()],
                         ids=["int-1e6", "30-bools", "two-ints"])
def test_explicit_engine_says_unknown_naming_the_contract(text: str) -> None:
    report = check(_load(text), engine="explicit")
    unknown = [v for v in report.verdicts if v.status is VerdictStatus.UNKNOWN]
    assert unknown and all("rows[1].post leaves" in v.message for v in unknown)
    assert report.exit_code() == 3


def _aprim(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "aprim", *args], capture_output=True,
                          text=True, cwd=cwd, env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin"},
                          timeout=300)


def test_cli_exit_codes(tmp_path: Path) -> None:
    (tmp_path / "wide.yaml").write_text(_two_ints())
    got = _aprim("check", "--engine", "explicit", "wide.yaml", cwd=tmp_path)
    assert got.returncode == 3 and "Traceback" not in got.stderr
    got = _aprim("export", "--to", "prism", "wide.yaml", "--out", "m.prism", cwd=tmp_path)
    assert got.returncode == 2, got.stderr
    (line,) = got.stderr.strip().splitlines()
    assert line.startswith("wide.yaml:9:39: ") and "rows[1].post:" in line, line
    assert not (tmp_path / "m.prism").exists()


def _long_chain(n: int) -> str:
    rows = ["  - {id: 0, primitive: START, ok: 1}"]
    rows += [f"  - {{id: {i}, primitive: MOVE_TO, post: c != old(c), ok: {i + 1}, fail: {i}, "
             "retries: 2}" for i in range(1, n + 1)]
    rows += [f"  - {{id: {n + 1}, primitive: GOAL}}", f"  - {{id: {n + 2}, primitive: GIVEUP}}"]
    return "mission: chain\nvars:\n  c: {type: bool, init: false}\nrows:\n" + "\n".join(rows)


def test_timeout_bounds_the_whole_check() -> None:
    """Past ``timeout`` every obligation not yet decided is UNKNOWN (exit 3); the control
    without a timeout proves all of them. (No timing assertion: only the statuses.)"""
    mission = _load(_long_chain(600))
    short = check(mission, timeout=0.001)
    assert short.exit_code() == 3
    assert any("timeout" in v.message for v in short.verdicts if v.status is VerdictStatus.UNKNOWN)
    assert check(mission).exit_code() == 0


def test_loading_watches_the_deadline(tmp_path: Path) -> None:
    """Reading a mission stops at a deadline already past (issue 15: ``--timeout`` covers
    loading); the control without a deadline loads the same file."""
    path = tmp_path / "chain.yaml"
    path.write_text(_long_chain(300))
    with pytest.raises(LoadTimedOut):
        load_mission(path, time.perf_counter() - 1.0)
    assert len(load_mission(path).rows) == 303


def test_cli_timeout_covers_reading_the_mission(tmp_path: Path) -> None:
    """``check --timeout`` on a table too big to read in time: UNKNOWN (exit 3), one line
    saying where the reading stopped, nothing written to ``--out``; the control proves it."""
    (tmp_path / "chain.yaml").write_text(_long_chain(2000))
    got = _aprim("check", "chain.yaml", "--timeout", "0.001", "--out", "d", cwd=tmp_path)
    assert got.returncode == 3, got.stdout + got.stderr
    assert "ran out while reading the mission" in got.stdout and "Traceback" not in got.stderr
    assert not (tmp_path / "d").exists()
    small = tmp_path / "small.yaml"
    small.write_text(_long_chain(40))
    assert _aprim("check", "small.yaml", "--timeout", "600", cwd=tmp_path).returncode == 0


def test_cli_timeout_covers_writing_the_obligation_scripts(tmp_path: Path) -> None:
    """``check --out --timeout`` watches the deadline while the HORN scripts are written
    (the CLI then leaves them out with a warning and writes the rest); the control without a
    deadline writes them. Driven with a deadline already past: nothing depends on speed."""
    mission = _load(_long_chain(40))
    with pytest.raises(ExportTimedOut):
        to_smtlib(mission, time.perf_counter() - 1.0)
    assert set(to_smtlib(mission)) >= {"reachable", "no-stuck"}
