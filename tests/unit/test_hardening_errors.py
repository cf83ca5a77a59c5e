"""Errors that were unlocated, silent or wrong (issue 15), each now a located line or a fix.

Each test failed before the fix: typos in ``rates:``/``durations:`` and in a fault plan's
primitives were accepted, an empty schedule ran, ``ok,,fail`` pointed inside the string,
YAML nested 5,000 deep was reported at 1:1, ``--highlight`` was ignored by promela, ``analyze``
printed NaN, the campaign's replay command dropped ``--step-limit`` (and was refused), a file
named ``book_fetch`` in the working directory replaced the bundled mission, and ``aprim run``
without ``MUJOCO_GL`` and a display died in a traceback.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

from aprim.cli import main
from aprim.headless import choose_gl_backend

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
TINY = HERE / "data" / "tiny.yaml"


@pytest.fixture
def in_tmp(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Iterator[Path]:
    monkeypatch.chdir(tmp_path)
    yield tmp_path


def _err(argv: list[str], capsys: pytest.CaptureFixture[str]) -> str:
    try:
        code = main(argv)
    except SystemExit as exc:
        code = int(exc.code or 0)
    captured = capsys.readouterr()
    assert code == 2, captured
    assert captured.err.count("\n") == 1 and "Traceback" not in captured.err
    return captured.err.strip()


def test_mission_rates_and_durations_must_name_a_primitive(in_tmp: Path,
                                                           capsys: pytest.CaptureFixture[str]
                                                           ) -> None:
    base = TINY.read_text()
    (in_tmp / "m.yaml").write_text(base + "rates: {MOVE_T0: {ok: 0.5, fail: 0.5}}\n")
    err = _err(["check", "m.yaml"], capsys)
    assert err.startswith("m.yaml:11:9: rates.MOVE_T0: no row runs primitive 'MOVE_T0'"), err
    (in_tmp / "m.yaml").write_text(base + "durations: {MOVE_TO: 1.0, SERACH: 2.0}\n")
    assert "durations.SERACH" in _err(["check", "m.yaml"], capsys)
    (in_tmp / "m.yaml").write_text(base + "durations: {MOVE_TO: 1.0e+308}\n")
    assert "above 1e+09" in _err(["check", "m.yaml"], capsys)
    (in_tmp / "m.yaml").write_text(base + "durations: {MOVE_TO: 1.0}\n")  # the control
    assert main(["check", "m.yaml"]) == 0


def test_fault_plan_primitives_and_schedules(in_tmp: Path,
                                             capsys: pytest.CaptureFixture[str]) -> None:
    run = ["run", str(TINY), "--backend", "abstract", "--out", "o", "--faults", "p.yaml"]
    (in_tmp / "p.yaml").write_text("kind: rates\nprimitives: {MOVE_T0: {ok: 1.0}}\n")
    assert "p.yaml:2:14: primitives.MOVE_T0: the mission runs no primitive" in _err(run, capsys)
    (in_tmp / "p.yaml").write_text("kind: schedule\noutcomes: []\n")
    assert "empty schedule" in _err(run, capsys)
    (in_tmp / "p.yaml").write_text('kind: schedule\noutcomes: "ok,,fail"\n')
    assert _err(run, capsys).startswith("p.yaml:2:15: an empty outcome")
    (in_tmp / "p.yaml").write_text("kind: schedule\noutcomes: ok, fail,oops\n")
    assert _err(run, capsys).startswith("p.yaml:2:20: unknown outcome 'oops'")
    assert not (in_tmp / "o").exists()
    err = _err(["campaign", str(TINY), "--replay-schedule", ""], capsys)
    assert "empty schedule" in err


def test_deep_yaml_is_located_where_it_gets_too_deep(in_tmp: Path,
                                                      capsys: pytest.CaptureFixture[str]) -> None:
    (in_tmp / "m.yaml").write_text("mission: x\nvars: " + "[" * 5000 + "]" * 5000 + "\n")
    err = _err(["check", "m.yaml"], capsys)
    assert err.startswith("m.yaml:2:71: nesting deeper than 64 levels"), err


def test_highlight_is_refused_where_it_draws_nothing(capsys: pytest.CaptureFixture[str]) -> None:
    err = _err(["export", "book_fetch_table1", "--to", "promela", "--highlight"], capsys)
    assert "--highlight" in err and "promela" in err


def test_analyze_json_is_valid_json(in_tmp: Path, capsys: pytest.CaptureFixture[str]) -> None:
    rates = "kind: rates\ndefault: {ok: 0.5, fail: 0.5}\n"
    (in_tmp / "r.yaml").write_text(rates + "durations: {MOVE_TO: 1.0e+308}\n")
    assert "above 1e+09" in _err(["analyze", str(TINY), "--rates", "r.yaml"], capsys)
    (in_tmp / "r.yaml").write_text(rates + "durations: {MOVE_TO: 1.0e+9}\n")
    assert main(["analyze", str(TINY), "--rates", "r.yaml", "--json"]) == 0
    text = capsys.readouterr().out
    json.loads(text, parse_constant=lambda c: pytest.fail(f"{c} in --json output"))


def test_campaign_replay_command_keeps_the_step_limit_and_runs(in_tmp: Path,
                                                               capsys: pytest.CaptureFixture[str]
                                                               ) -> None:
    import shlex

    assert main(["campaign", str(TINY), "--runs", "5", "--step-limit", "1", "--json"]) == 1
    doc = json.loads(capsys.readouterr().out)
    command = doc["failures"][0]["command"]
    assert "--step-limit 1" in command
    argv = shlex.split(command)[1:]
    assert main(argv) == 1  # the same step-limit stop, not a usage error
    assert "step-limit" in capsys.readouterr().out


def test_a_file_named_like_a_bundled_mission_does_not_replace_it(
        in_tmp: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (in_tmp / "book_fetch").write_text(TINY.read_text())
    assert main(["check", "book_fetch"]) == 0
    assert "mission book_fetch" in capsys.readouterr().out
    assert main(["check", "./book_fetch"]) == 0
    assert "mission tiny" in capsys.readouterr().out


def test_headless_backend_is_chosen_only_when_nothing_is_set() -> None:
    have = {"EGL": "libEGL.so.1", "OSMesa": "libOSMesa.so.8"}
    env: dict[str, str] = {}
    assert choose_gl_backend(env, have.get) == "egl" and env["MUJOCO_GL"] == "egl"
    env = {}
    assert choose_gl_backend(env, {"OSMesa": "x"}.get) == "osmesa"
    for kept in ({"MUJOCO_GL": "glfw"}, {"DISPLAY": ":0"}, {"WAYLAND_DISPLAY": "w"}):
        env = dict(kept)
        assert choose_gl_backend(env, have.get) is None and env == kept
    env = {}
    assert choose_gl_backend(env, lambda _name: None) is None and env == {}


@pytest.mark.slow
def test_aprim_run_without_mujoco_gl_or_display(tmp_path: Path) -> None:
    env = {k: v for k, v in os.environ.items()
           if k not in ("MUJOCO_GL", "PYOPENGL_PLATFORM", "DISPLAY", "WAYLAND_DISPLAY")}
    env["PYTHONPATH"] = str(ROOT)
    done = subprocess.run([sys.executable, "-m", "aprim", "view", "office", "--out",
                           str(tmp_path / "v")], capture_output=True, text=True, env=env,
                          timeout=600, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert "Traceback" not in done.stderr
    assert (tmp_path / "v" / "overview.png").exists()
