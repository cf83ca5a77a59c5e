"""Bad input ends in one located line and exit 2, never a traceback, never unbounded work.

Each test is a defect of issue 15's hostile-input run (each failed before the fix): huge or
deeply nested JSON in traces and counterexamples, ``replay /dev/zero``, a 500-term sum, a
1,000 m room, unlocated fault-plan and counterexample errors, silently accepted typos.
"""

from __future__ import annotations

import json
import re
from collections.abc import Iterator
from pathlib import Path

import pytest

from aprim.cli import main
from spec.errors import SpecError

ROOT = Path(__file__).resolve().parents[2]
OFFICE = ROOT / "sim" / "worlds" / "office.yaml"
TINY = Path(__file__).resolve().parent / "data" / "tiny.yaml"
LOCATED = re.compile(r"^\S+:\d+:\d+: .+$")


@pytest.fixture
def in_tmp(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Iterator[Path]:
    monkeypatch.chdir(tmp_path)
    yield tmp_path


def _bad(argv: list[str], capsys: pytest.CaptureFixture[str], *, located: bool = True) -> str:
    """Run the CLI in-process: exit 2 with one (located) line on stderr."""
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse's usage errors
        code = int(exc.code or 0)
    assert code == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and err.count("\n") == 1, err
    if located:
        assert LOCATED.match(err.strip()), err
    return err.strip()


def _trace(tmp: Path) -> Path:
    assert main(["run", str(TINY), "--backend", "abstract", "--out", str(tmp / "run")]) == 0
    return tmp / "run" / "trace.jsonl"


def test_trace_with_a_5000_digit_int_or_deep_nesting(in_tmp: Path,
                                                     capsys: pytest.CaptureFixture[str]) -> None:
    lines = _trace(in_tmp).read_text().splitlines()
    big = in_tmp / "big.jsonl"
    big.write_text("\n".join([lines[0].replace('"seed": 0', '"seed": ' + "9" * 5000),
                              *lines[1:]]) + "\n")
    assert "more than 64 digits" in _bad(["replay", str(big)], capsys)
    deep = in_tmp / "deep.jsonl"
    deep.write_text("[" * 100_000 + "]" * 100_000 + "\n")
    assert "nesting deeper" in _bad(["replay", str(deep)], capsys)
    nan = in_tmp / "nan.jsonl"
    nan.write_text(lines[0].replace('"seed": 0', '"seed": NaN') + "\n")
    assert "NaN" in _bad(["replay", str(nan)], capsys)


def test_replay_of_a_device_is_refused_without_reading_it(capsys: pytest.CaptureFixture[str]
                                                          ) -> None:
    assert "device" in _bad(["replay", "/dev/zero"], capsys, located=False)


def _cex(tmp: Path) -> dict[str, object]:
    """The paper's table's stuck-row counterexample, as ``check --out`` writes it (without
    the SMT-LIB2 files, which take seconds and do not matter here)."""
    from proofs import check
    from proofs.report import write_out_dir
    from spec.bundled import resolve_mission_path
    from spec.loader import load_mission

    write_out_dir(check(load_mission(resolve_mission_path("book_fetch_table1"))), tmp / "t1", {})
    return dict(json.loads((tmp / "t1" / "counterexample-no-stuck-0.json").read_text()))


def test_counterexample_bad_json_and_fields_are_located(in_tmp: Path,
                                                         capsys: pytest.CaptureFixture[str]
                                                         ) -> None:
    doc = _cex(in_tmp)
    capsys.readouterr()
    cex = in_tmp / "c.json"
    cex.write_text("[" * 100_000 + "]" * 100_000)
    _bad(["run", "--replay", str(cex), "--unverified"], capsys)
    text = json.dumps(doc, indent=2)
    cex.write_text(text.replace('"obligation"', '"n": ' + "7" * 5000 + ', "obligation"', 1))
    assert "digits" in _bad(["run", "--replay", str(cex), "--unverified"], capsys)
    steps = doc["trace"]["steps"]  # type: ignore[index]
    steps[1]["row"] = "x"
    cex.write_text(json.dumps(doc, indent=2))
    err = _bad(["run", "--replay", str(cex), "--unverified"], capsys)
    line = next(i for i, t in enumerate(cex.read_text().splitlines(), 1) if '"row": "x"' in t)
    assert err.startswith(f"{cex}:{line}:") and "trace.steps[1].row" in err


def test_a_500_term_sum_is_a_located_error(in_tmp: Path,
                                           capsys: pytest.CaptureFixture[str]) -> None:
    text = TINY.read_text().replace("goal: done", "goal: done and 0 < " + "+".join(["1"] * 500))
    m = in_tmp / "m.yaml"
    m.write_text(text)
    assert "depth limit" in _bad(["check", str(m)], capsys)
    m.write_text(TINY.read_text().replace("goal: done", "goal: done and 0 < １"))
    assert "unexpected character" in _bad(["check", str(m)], capsys)  # fullwidth digit


def _world(tmp: Path, old: str, new: str) -> Path:
    text = OFFICE.read_text()
    assert old in text
    w = tmp / "w.yaml"
    w.write_text(text.replace(old, new, 1))
    return w


def test_room_size_cap_and_duplicate_obstacles(in_tmp: Path,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    w = _world(in_tmp, "xmax: 8.0", "xmax: 1000.0")
    assert "larger than the 40 m" in _bad(["plan-path", str(w), "--out", "m.png"], capsys)
    w = _world(in_tmp, "{name: cabinet,", "{name: table,")
    assert "second obstacle" in _bad(["plan-path", str(w), "--out", "m.png"], capsys)
    assert list(in_tmp.iterdir()) == [w]


def test_plan_path_out_must_be_a_png_file(in_tmp: Path,
                                          capsys: pytest.CaptureFixture[str]) -> None:
    (in_tmp / "d.png").mkdir()
    assert "directory" in _bad(["plan-path", "--out", "d.png"], capsys, located=False)
    assert ".png" in _bad(["plan-path", "--out", "map.jpg"], capsys, located=False)
    assert [p.name for p in in_tmp.iterdir()] == ["d.png"]


def _faults(tmp: Path, text: str) -> Path:
    f = tmp / "plan.yaml"
    f.write_text("kind: sim-faults\n" + text)
    return f


def test_sim_fault_plan_errors_are_located(in_tmp: Path) -> None:
    from aprim.sim_run import prepare_sim_run

    def prep(text: str) -> str:
        with pytest.raises(SpecError) as exc:
            prepare_sim_run(None, world=None, seed=0, faults=str(_faults(in_tmp, text)),
                            replay=None, unverified=False, step_limit=None,
                            out=in_tmp / "out")
        return exc.value.one_line()

    err = prep("obstacles:\n  - {name: sofa, at: 1.0}\n")
    assert err.startswith(f"{in_tmp / 'plan.yaml'}:3:12: obstacles[0].name:"), err
    err = prep("pushes:\n  - {at: 1, duration: 1, force: [0, 0, 1], book: zz}\n")
    assert re.match(r".*plan.yaml:3:\d+: pushes\[0\].book: no book", err), err
    assert "<= 1" in prep("noise: {encoder: 1.0e+300}\n")
    assert "before" in prep("cameras:\n  - camera: hand\n    occlusions: "
                            "[{start: 5, end: 1}]\n")
    assert "before" in prep("cameras:\n  - camera: hand\n    occlusions: "
                            "[{start: 0, end: 1, x0: 0.8, x1: 0.2}]\n")
    assert not (in_tmp / "out").exists()


def test_campaign_file_arguments_are_checked_before_the_runs(in_tmp: Path,
                                                              capsys: pytest.CaptureFixture[str]
                                                              ) -> None:
    (in_tmp / "d").mkdir()
    err = _bad(["campaign", str(TINY), "--runs", "5", "--junit", "d"], capsys, located=False)
    assert err.startswith("<arguments>: --junit: d is a directory")
    assert capsys.readouterr().out == ""  # no campaign ran
    _bad(["campaign", str(TINY), "--runs", "5", "--workers", "200"], capsys, located=False)


def test_sim_fault_obstacle_outside_the_room_and_fullwidth_places(
        in_tmp: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from aprim.sim_run import prepare_sim_run

    plan = _faults(in_tmp, "obstacles:\n  - {name: cart, at: 1.0, x: 60.0, y: 2.0}\n")
    with pytest.raises(SpecError, match=r"plan.yaml:3:12: obstacles\[0\]: \(60, 2\) is outside"):
        prepare_sim_run(None, world=None, seed=0, faults=str(plan), replay=None,
                        unverified=False, step_limit=None, out=in_tmp / "out")
    plan = _faults(in_tmp, "obstacles:\n  - {name: cart, at: 1.0, x: 6.0, y: 2.0}\n")
    prepare_sim_run(None, world=None, seed=0, faults=str(plan), replay=None,  # the control
                    unverified=False, step_limit=None, out=in_tmp / "out")
    err = _bad(["plan-path", "--to", "１,２", "--out", "m.png"], capsys, located=False)
    assert "unknown place" in err
