"""Traces and replay; bad input (truncated or edited traces, bad fault plan files)."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest
from planner_helpers import BOOK

from backends.abstract_backend import AbstractPrimitive, abstract_backend
from backends.abstract_run import replay, run_abstract
from campaigns.fault_plans import (
    RandomSchedules,
    Rates,
    Schedule,
    fault_plan_from_json,
    fault_plan_to_json,
    load_fault_plan,
    parse_schedule,
)
from planner.replay import ReplayStatus
from planner.trace import read_trace
from planner.verification import Verification
from spec.errors import Location, SpecError
from spec.loader import load_mission
from spec.model import Outcome, OutcomeRates

TRUSTED = Verification.trusted()


@pytest.fixture()
def mission_copy(tmp_path: Path):  # type: ignore[no-untyped-def]
    path = tmp_path / "book.yaml"
    shutil.copy(BOOK, path)
    return load_mission(path)


def record(mission, tmp_path: Path, seed: int = 5, **kw) -> Path:  # type: ignore[no-untyped-def]
    path = tmp_path / "run.jsonl"
    run_abstract(mission, seed=seed, fault_plan=kw.pop("plan", Rates.failure(0.3)),
                 verification=kw.pop("verification", TRUSTED), trace_path=path, **kw)
    return path


def test_trace_has_header_steps_end(mission_copy, tmp_path: Path) -> None:  # type: ignore
    path = record(mission_copy, tmp_path)
    t = read_trace(path)
    assert t.header["mission"] == "book_fetch" and t.header["seed"] == 5
    assert t.header["verified"] is True and t.header["mission_sha256"]
    assert t.end["status"] in ("goal", "giveup")
    first = t.steps[0]
    for key in ("row", "primitive", "param", "outcome", "before", "after", "monitor",
                "sim_time", "seed"):
        assert key in first
    assert first["before"]["at"] == "start"


def test_replay_is_identical(mission_copy, tmp_path: Path) -> None:  # type: ignore
    for seed in (1, 2, 3):
        path = record(mission_copy, tmp_path, seed=seed)
        r = replay(path)
        assert r.status is ReplayStatus.IDENTICAL, r.summary_text()
        assert r.exit_code() == 0


class LyingSearch(AbstractPrimitive):
    def learned(self):  # type: ignore[no-untyped-def]
        return {}


def test_replay_reports_first_divergence(mission_copy, tmp_path: Path) -> None:  # type: ignore
    path = record(mission_copy, tmp_path, plan=Schedule((Outcome.OK,)))
    r = replay(path, backend=abstract_backend(SEARCH=LyingSearch))
    assert r.status is ReplayStatus.DIVERGED and r.step == 2 and r.field == "after"
    assert r.location is not None and r.location.line == 4
    assert "diverged at step 2" in r.summary_text() and r.exit_code() == 1


def test_unverified_run_is_marked(mission_copy, tmp_path: Path) -> None:  # type: ignore
    path = record(mission_copy, tmp_path,
                  verification=Verification(True, False, "run with --unverified"))
    h = read_trace(path).header
    assert h["verified"] is False and h["unverified"] is True


def _lines(path: Path) -> list[str]:
    return path.read_text().splitlines()


def test_truncated_trace_mid_line(mission_copy, tmp_path: Path) -> None:  # type: ignore
    path = record(mission_copy, tmp_path)
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    with pytest.raises(SpecError, match="truncated") as err:
        replay(path)
    assert str(path) in err.value.one_line()


def test_truncated_trace_whole_lines(mission_copy, tmp_path: Path) -> None:  # type: ignore
    path = record(mission_copy, tmp_path)
    path.write_text("\n".join(_lines(path)[:3]) + "\n")
    with pytest.raises(SpecError, match="no end record"):
        read_trace(path)


def test_edited_trace(mission_copy, tmp_path: Path) -> None:  # type: ignore
    path = record(mission_copy, tmp_path)
    lines = _lines(path)
    rec = json.loads(lines[2])
    rec["outcome"] = "fail" if rec["outcome"] == "ok" else "ok"
    lines[2] = json.dumps(rec)
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(SpecError, match="edited") as err:
        read_trace(path)
    assert err.value.location.line == 3 and "\n" not in err.value.one_line()


def test_dropped_line_breaks_the_chain(mission_copy, tmp_path: Path) -> None:  # type: ignore
    path = record(mission_copy, tmp_path)
    lines = _lines(path)
    del lines[2]
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(SpecError, match="digest"):
        read_trace(path)


def test_not_json_and_not_a_trace(tmp_path: Path) -> None:
    bad = tmp_path / "bad.jsonl"
    bad.write_text('{"record": "header", \n')
    with pytest.raises(SpecError, match="not JSON"):
        read_trace(bad)
    with pytest.raises(SpecError, match="cannot read"):
        read_trace(tmp_path / "missing.jsonl")


def test_mission_changed_since_recording(mission_copy, tmp_path: Path) -> None:  # type: ignore
    path = record(mission_copy, tmp_path)
    src = Path(mission_copy.source)
    src.write_text(src.read_text() + "\n# edited\n")
    with pytest.raises(SpecError, match="changed since"):
        replay(path)


def test_atomic_write_leaves_nothing_on_failure(tmp_path: Path) -> None:
    from spec.atomic_file import write_text_atomic

    target = tmp_path / "out.jsonl"

    with pytest.raises(TypeError):
        write_text_atomic(target, 42)  # type: ignore[arg-type]
    assert list(tmp_path.iterdir()) == []
    write_text_atomic(target, "x\n")
    assert target.read_text() == "x\n" and len(list(tmp_path.iterdir())) == 1


# ---------------------------------------------------------------- fault plan files


@pytest.mark.parametrize("plan", [
    Schedule((Outcome.OK, Outcome.FAIL), cycle=False),
    Rates(OutcomeRates(0.7, 0.3, 0.0), (("MOVE_TO", OutcomeRates(0.5, 0.4, 0.1)),)),
    RandomSchedules(4, (Outcome.FAIL,)),
])
def test_fault_plan_json_round_trip(plan, tmp_path: Path) -> None:  # type: ignore
    data = fault_plan_to_json(plan)
    assert fault_plan_from_json(data, Location("x"), "plan") == plan
    f = tmp_path / "plan.json"
    f.write_text(json.dumps(data))
    assert load_fault_plan(f) == plan


@pytest.mark.parametrize("text, match, line", [
    ("kind: schedule\noutcomes: [ok, boom]\n", "expected ok, fail or giveup", 2),
    ("kind: rates\ndefault: {ok: 0.5, fail: 0.2}\n", "sum to 0.7", 2),
    ("kind: nope\n", "unknown fault plan kind", 1),
    ("kind: schedule\n", "missing required field", 1),
    ("kind: schedule\noutcomes: [ok]\nextra: 1\n", "unknown field", 3),
    ("kind: random-schedules\nmax_length: 0\n", "1..10000", 2),
    ("- ok\n", "mapping", 1),
])
def test_bad_fault_plan_file(text: str, match: str, line: int, tmp_path: Path) -> None:
    f = tmp_path / "plan.yaml"
    f.write_text(text)
    with pytest.raises(SpecError, match=match) as err:
        load_fault_plan(f)
    assert err.value.location.line == line and str(f) in err.value.one_line()


def test_parse_schedule() -> None:
    assert parse_schedule("ok, fail,giveup").outcomes == (Outcome.OK, Outcome.FAIL,
                                                          Outcome.GIVEUP)
    with pytest.raises(SpecError, match="unknown outcome 'oops'") as err:
        parse_schedule("ok,oops")
    assert err.value.location.col == 4
