"""Campaign workers: a dead worker's runs are re-run or reported lost; Ctrl-C stops them all.

Before issue 15, killing one worker was a ``BrokenProcessPool`` traceback with every finished
run lost, and SIGINT to the parent let the workers finish the whole campaign. The pool tests
use real worker processes that really die (``os._exit``); the CLI tests send real signals.
"""

from __future__ import annotations

import multiprocessing
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from campaigns.worker_pool import run_tasks
from tests.unit.child_signals import sigint_default

ROOT = Path(__file__).resolve().parents[2]
TINY = Path(__file__).resolve().parent / "data" / "tiny.yaml"
CTX = multiprocessing.get_context("fork")


def _square_or_die(x: int) -> int:
    if x < 0:
        os._exit(9)  # the worker process dies, as under the OOM killer
    return x * x


def _die_once(arg: tuple[str, int]) -> int:
    marker, x = arg
    if x == 3 and not os.path.exists(marker):
        Path(marker).write_text("died")
        os._exit(9)
    return x * x


def test_a_task_that_kills_its_worker_is_lost_the_others_kept() -> None:
    out = run_tasks(_square_or_die, [1, 2, -1, 4, 5], workers=2, context=CTX)
    assert not out.interrupted
    assert out.lost == (2,) and 2 in out.rerun
    assert {k: v for k, v in out.results.items()} == {0: 1, 1: 4, 3: 16, 4: 25}


def test_a_worker_that_died_once_has_its_task_rerun(tmp_path: Path) -> None:
    marker = str(tmp_path / "died")
    out = run_tasks(_die_once, [(marker, x) for x in range(6)], workers=2, context=CTX)
    assert Path(marker).exists()  # the worker really died
    assert out.lost == () and out.results == {x: x * x for x in range(6)}
    assert 3 in out.rerun


def test_lost_runs_make_the_campaign_exit_1_with_its_summary() -> None:
    from backends.abstract_campaign import run_campaign
    from spec.loader import load_mission

    ok = run_campaign(load_mission(TINY), 40, seed=1)
    assert ok.exit_code() == 0 and ok.lost == 0 and not ok.partial
    lost = type(ok)(**{**{f: getattr(ok, f) for f in ok.__dataclass_fields__}, "lost": 10,
                       "requested": 50})
    assert lost.exit_code() == 1
    assert "LOST 10 of 50 runs" in lost.summary_text()
    assert lost.to_dict()["lost"] == 10


def _campaign(*args: str) -> subprocess.Popen[str]:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.Popen([sys.executable, "-m", "aprim", "campaign", *args], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=sigint_default)


def _children(pid: int, want: int, timeout: float = 120.0) -> list[int]:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        out = subprocess.run(["pgrep", "-P", str(pid)], capture_output=True, text=True).stdout
        kids = [int(k) for k in out.split()]
        if len(kids) >= want:
            return kids
        time.sleep(0.1)
    raise AssertionError("the campaign's workers never started")


@pytest.mark.slow
def test_sigint_stops_every_worker_and_prints_a_partial_summary() -> None:
    _interrupt_stops_every_worker(signal.SIGINT)


def _interrupt_stops_every_worker(signum: int) -> None:
    p = _campaign("book_fetch", "--runs", "2000000", "--workers", "2")
    kids = _children(p.pid, 2)
    time.sleep(0.5)
    p.send_signal(signum)
    out, err = p.communicate(timeout=60)  # a hang guard, not a measurement
    assert p.returncode == 130, err
    done = re.match(r"PARTIAL \(interrupted\): (\d+) of 2000000 runs", out)
    assert done, out
    # the workers stopped rather than finishing the campaign first (what #15 found)
    assert int(done.group(1)) < 2_000_000
    assert "Traceback" not in err
    for k in kids:
        assert not Path(f"/proc/{k}").exists() or "Z" in Path(f"/proc/{k}/stat").read_text(
        ).split()[2]


@pytest.mark.slow
def test_killing_a_worker_reruns_its_runs_and_counts_all() -> None:
    p = _campaign("book_fetch", "--runs", "3000", "--workers", "2", "--seed", "5")
    kids = _children(p.pid, 2)
    time.sleep(0.5)
    os.kill(kids[0], signal.SIGKILL)
    out, err = p.communicate(timeout=600)
    assert p.returncode == 0, err
    assert "Traceback" not in err
    assert "3000 runs" in out and "LOST" not in out
    assert "a worker process died: " in out  # it says so


@pytest.mark.slow
def test_sigterm_is_an_interrupt_too() -> None:
    """``kill PID`` (a CI timeout, a container stopping): the same partial summary as Ctrl-C,
    and no worker left running; before, the parent died at once and its workers ran on."""
    _interrupt_stops_every_worker(signal.SIGTERM)


def _gone(pid: int, timeout: float) -> bool:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        stat = Path(f"/proc/{pid}/stat")
        if not stat.exists() or "Z" in stat.read_text().split()[2]:
            return True
        time.sleep(0.1)
    return False


@pytest.mark.slow
def test_workers_of_a_killed_campaign_do_not_run_on() -> None:
    """SIGKILL leaves the parent no chance to kill its workers: they notice it is gone."""
    p = _campaign("book_fetch", "--runs", "2000000", "--workers", "2")
    kids = _children(p.pid, 2)
    time.sleep(0.5)
    p.kill()
    p.communicate(timeout=60)
    assert all(_gone(k, 10.0) for k in kids), kids  # a hang guard: they exit within ~0.5 s
