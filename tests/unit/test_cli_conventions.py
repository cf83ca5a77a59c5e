"""The command line's conventions (issue 17): every sub-command has a description, every option
a help text and -q/-v; an unknown argument points to the sub-command's help; results print as
JSON where asked; witnesses are named as witnesses."""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

import pytest

from aprim.cli import build_parser

ROOT = Path(__file__).resolve().parents[2]


def _aprim(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    env = {"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin", "MUJOCO_GL": "egl"}
    return subprocess.run([sys.executable, "-m", "aprim", *args], capture_output=True, text=True,
                          cwd=cwd, env=env, timeout=300)


def _commands() -> dict[str, argparse.ArgumentParser]:
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return dict(sub.choices)


def test_every_sub_command_has_a_description_and_every_option_a_help() -> None:
    missing = []
    for name, p in _commands().items():
        if not p.description:
            missing.append(f"{name}: no description")
        for a in p._actions:
            if not a.help:
                missing.append(f"{name} {'/'.join(a.option_strings) or a.dest}: no help")
        options = {o for a in p._actions for o in a.option_strings}
        assert {"-q", "--quiet", "-v", "--verbose", "--help"} <= options, name
    assert missing == []


def test_campaign_description_names_both_backends() -> None:
    text = _commands()["campaign"].description or ""
    assert "abstract" in text and "MuJoCo" in text


@pytest.mark.parametrize("command", ["check", "run", "campaign", "replay", "analyze"])
def test_an_unknown_argument_points_to_the_sub_commands_help(command: str,
                                                              tmp_path: Path) -> None:
    r = _aprim(command, "--no-such-option", cwd=tmp_path)
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and f"(see 'aprim {command} --help')" in lines[0], r.stderr
    assert list(tmp_path.iterdir()) == []


def test_run_prints_json_and_quiet_keeps_stderr_empty(tmp_path: Path) -> None:
    r = _aprim("run", "--backend", "abstract", "--seed", "3", "--out", "a", "--json", "-q",
               cwd=tmp_path)
    assert r.returncode in (0, 1), r.stderr
    result = json.loads(r.stdout)
    assert result["status"] in ("goal", "giveup") and result["steps"] == len(result["records"])
    assert r.stderr == ""


def test_replay_prints_json(tmp_path: Path) -> None:
    assert _aprim("run", "--backend", "abstract", "--seed", "1", "--out", "a", "-q",
                  cwd=tmp_path).returncode in (0, 1)
    r = _aprim("replay", "a/trace.jsonl", "--json", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["status"] == "identical"


@pytest.mark.slow  # check --out writes every certificate and the SMT-LIB of book_fetch
def test_a_proved_missions_trace_is_written_as_a_witness(tmp_path: Path) -> None:
    r = _aprim("check", "book_fetch", "--out", "cert", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    names = sorted(p.name for p in (tmp_path / "cert").iterdir())
    assert any(n.startswith("witness-reachable") for n in names), names
    assert not any(n.startswith("counterexample-") for n in names), names
    r = _aprim("check", "book_fetch_table1", "--out", "t1", cwd=tmp_path)
    assert r.returncode == 1
    assert (tmp_path / "t1" / "counterexample-termination-1.json").is_file()
