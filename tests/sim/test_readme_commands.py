"""Every command of the README's "Using it" block, verbatim, from a fresh directory (issue 17):
exit code and the files it writes. Long ones run with smaller counts (``--runs``, one worker);
nothing else is changed. ``aprim run my_mission.yaml --binding my.binding.yaml`` names files
the reader writes, so it must fail cleanly (exit 2, one line). Slow tier: seven MuJoCo runs and
two one-run sim campaigns.
"""

from __future__ import annotations

import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
pytestmark = pytest.mark.slow

#: smaller counts for the long commands (the only edits made to the README's text)
SMALLER = {"10000": "300", "2000": "200", "100": "1", "50": "1", "20": "1"}

#: per command (its first words): the exit code it must give and the files it must write
EXPECT: list[tuple[str, tuple[int, ...], tuple[str, ...]]] = [
    ("aprim run --backend abstract", (0, 1), ("runs/a/trace.jsonl",)),
    ("aprim run my_mission.yaml", (2,), ()),  # a template: the README's own placeholder names
    ("aprim run examples/", (0,), ("runs/latest/report.html",)),
    ("aprim run dock_charge", (0,), ("runs/latest/report.html",)),
    ("aprim run deliver_through_door", (0,), ("runs/latest/report.html",)),
    ("aprim run fetch_two", (0,), ("runs/latest/report.html",)),
    ("aprim run book_return", (0,), ("runs/latest/report.html",)),
    ("aprim run --replay", (1,), ("runs/lasso/report.html", "runs/lasso/run.mp4")),
    ("aprim run", (0,), ("runs/latest/report.html", "runs/latest/run.mp4",
                         "runs/latest/trace.jsonl", "runs/latest/map.png")),
    ("aprim check spec/missions/book_fetch.yaml", (0,), ()),
    ("aprim check book_fetch_table1 --out", (1,), ("out/t1/counterexample-termination-1.json",)),
    ("aprim check book_fetch_table1", (1,), ()),
    ("aprim check book_fetch --json", (0,), ("out/cert/report.json",)),
    ("aprim recheck out/cert", (0,), ()),
    ("aprim repair book_fetch_table1", (0,), ("fixed.yaml",)),
    ("aprim campaign --backend sim --runs 1 --workers 1 --out", (0, 1),
     ("runs/campaign/campaign.html", "runs/campaign/campaign.json",
      "runs/campaign/runs/run-0000/trace.jsonl")),
    ("aprim campaign --backend sim --runs 1 --rates-out", (0, 1), ("measured.yaml",)),
    ("aprim campaign --backend sim --faults examples/campaigns/fidelity.yaml", (0, 1),
     ("runs/fidelity/campaign.json",)),
    ("aprim campaign book_fetch --runs 200 --out", (0,), ("runs/c/campaign.html",)),
    ("aprim campaign", (0,), ()),
    ("aprim replay", (0,), ()),
    ("aprim view", (0,), ("out/view/overview.png",)),
    ("aprim plan-path", (0,), ("map.png",)),
    ("aprim export book_fetch_table1", (0,), ("t1.png",)),
    ("aprim export", (0,), ()),
    ("aprim analyze", (0,), ()),
]


def readme_commands() -> list[str]:
    """The ``aprim`` commands of the "Using it" block, in order, comments stripped."""
    text = (ROOT / "README.md").read_text()
    block = text.split("## Using it", 1)[1].split("```sh", 1)[1].split("```", 1)[0]
    out = []
    for line in block.splitlines():
        code = line.split("#", 1)[0].strip()
        out += [c.strip() for c in code.split(";") if c.strip()]
    return out


def _smaller(command: str) -> str:
    command = re.sub(r"--runs (\d+)", lambda m: f"--runs {SMALLER.get(m[1], m[1])}", command)
    return command.replace("--workers 2", "--workers 1")


def _expect(command: str) -> tuple[tuple[int, ...], tuple[str, ...]]:
    for head, codes, files in EXPECT:
        if command.startswith(head):
            return codes, files
    raise AssertionError(f"no expectation for a README command: {command}")


def test_the_readme_block_is_what_this_test_knows() -> None:
    commands = readme_commands()
    assert len(commands) >= 15 and all(c.startswith("aprim ") for c in commands)
    for c in commands:
        _expect(_smaller(c))


@pytest.mark.skipif(shutil.which("dot") is None,
                    reason="the README's `aprim export --to png` needs Graphviz 'dot' "
                    "(Debian: apt-get install graphviz)")
def test_every_readme_command_runs_verbatim(tmp_path: Path) -> None:
    env = {"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin", "MUJOCO_GL": "egl"}
    for name in ("spec", "examples"):  # the README names files of the checkout
        if (ROOT / name).exists():
            (tmp_path / name).symlink_to(ROOT / name)
    done = []
    for command in readme_commands():
        cmd = _smaller(command)
        codes, files = _expect(cmd)
        args = shlex.split(cmd)
        r = subprocess.run([sys.executable, "-m", "aprim", *args[1:]], capture_output=True,
                           text=True, cwd=tmp_path, env=env, timeout=900)
        assert r.returncode in codes, (cmd, r.returncode, r.stderr[-1500:])
        assert "Traceback" not in r.stderr, (cmd, r.stderr[-1500:])
        for f in files:
            assert (tmp_path / f).is_file() and (tmp_path / f).stat().st_size > 0, (cmd, f)
        if "--backend sim" in cmd:  # progress lines reach a log that is not a terminal
            assert "sim campaign: " in r.stderr and " runs/s" in r.stderr, (cmd, r.stderr)
            assert "\r" not in r.stderr
        done.append(cmd)
    assert len(done) == len(readme_commands())
