"""Fuzz every input surface through the command line: missions, worlds, fault plans (abstract
and simulated), rates, traces, counterexamples and arguments.

Each example runs the CLI's ``main()`` in-process in a fresh directory and must end in one of
the documented exit codes (0/1/2/3, or 130 never) with no traceback; an exit 2 must print one
line on stderr and write nothing. The default tier runs a few dozen examples per surface; the
slow tier (``make test``) runs the same properties with many more.
"""

from __future__ import annotations

import functools
import io
import os
import tempfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager, redirect_stderr, redirect_stdout
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from aprim.cli import main
from sim.world import World
from spec.errors import SpecError

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
TINY = (HERE / "data" / "tiny.yaml").read_text()
OFFICE = (ROOT / "sim" / "worlds" / "office.yaml").read_text()
PLAN = "kind: rates\ndefault: {ok: 0.7, fail: 0.3}\nprimitives: {MOVE_TO: {ok: 0.5, fail: 0.5}}\n"
SIM_PLAN = ("kind: sim-faults\nslip: {ratio: 0.05}\nnoise: {encoder: 0.005}\n"
            "obstacles:\n  - {name: cart, at: 5.0}\ncameras:\n  - camera: hand\n"
            "    occlusions: [{start: 1, end: 2}]\nforced: [{at: 3.0, outcome: fail}]\n")
RATES = ("kind: rates\ndefault: {ok: 0.8, fail: 0.2}\ndurations: {MOVE_TO: 4.0}\n"
         "rows: {1: {ok: 0.9, fail: 0.1}}\n")

FAST = settings(max_examples=40, deadline=None, database=None,
                suppress_health_check=[HealthCheck.too_slow])
BIG = settings(max_examples=120, deadline=None, database=None,
               suppress_health_check=[HealthCheck.too_slow])

# text edits: cut a span and insert something nasty in its place
_NASTY = st.sampled_from(["", "\x00", "{", "[", "]", ":", "- ", "\t", "\n", "'", '"', "&a",
                          "*a", "!!python/object:os.system", "9" * 80, "1e999", "-1", "nan",
                          "１２", "\u202e", "~", "null", "{a: [", "0x10", "1.0e+300", ",,"])


@st.composite
def _mutated(draw: st.DrawFn, text: str) -> str:
    out = text
    for _ in range(draw(st.integers(1, 3))):
        at = draw(st.integers(0, len(out)))
        cut = draw(st.integers(0, 12))
        ins = draw(st.one_of(_NASTY, st.text(max_size=6)))
        out = out[:at] + ins + out[at + cut:]
    return out


@contextmanager
def _fresh_dir() -> Iterator[Path]:
    old = os.getcwd()
    with tempfile.TemporaryDirectory() as d:
        os.chdir(d)
        try:
            yield Path(d)
        finally:
            os.chdir(old)


def _listing(d: Path) -> set[str]:
    return {str(p.relative_to(d)) for p in d.rglob("*")}


def _cli(argv: list[str], d: Path) -> tuple[int, str]:
    """Run ``aprim argv`` in ``d``; check the exit-code contract; return (code, stderr)."""
    before = _listing(d)
    out, err = io.StringIO(), io.StringIO()
    with redirect_stdout(out), redirect_stderr(err):
        try:
            code = main(argv)
        except SystemExit as exc:  # argparse
            code = int(exc.code or 0)
    text = err.getvalue()
    assert code in (0, 1, 2, 3), (argv, code, text)
    assert "Traceback" not in text, text
    if code == 2:
        assert text.count("\n") == 1 and text.strip(), (argv, text)
        assert _listing(d) == before, f"exit 2 wrote {_listing(d) - before}"
    return code, text


def _twice(body: Callable[..., None], strategy: st.SearchStrategy[object]
           ) -> tuple[Callable[[], None], Callable[[], None]]:
    fast = FAST(given(strategy)(body))
    big = pytest.mark.slow(BIG(given(strategy)(body)))
    return fast, big


# ------------------------------------------------------------------ missions


def _mission(text: str) -> None:
    with _fresh_dir() as d:
        (d / "m.yaml").write_text(text)
        _cli(["check", "m.yaml"], d)
        _cli(["run", "m.yaml", "--backend", "abstract", "--out", "r", "--step-limit", "20"], d)


test_fuzz_missions, test_fuzz_missions_big = _twice(_mission, _mutated(TINY))


# ------------------------------------------------------------------ abstract fault plans


def _plan(text: str) -> None:
    with _fresh_dir() as d:
        (d / "m.yaml").write_text(TINY)
        (d / "p.yaml").write_text(text)
        _cli(["run", "m.yaml", "--backend", "abstract", "--faults", "p.yaml", "--out", "r"], d)
        _cli(["campaign", "m.yaml", "--runs", "3", "--faults", "p.yaml"], d)


test_fuzz_fault_plans, test_fuzz_fault_plans_big = _twice(_plan, _mutated(PLAN))


# ------------------------------------------------------------------ rates


def _rates(text: str) -> None:
    with _fresh_dir() as d:
        (d / "m.yaml").write_text(TINY)
        (d / "r.yaml").write_text(text)
        _cli(["analyze", "m.yaml", "--rates", "r.yaml", "--json"], d)


test_fuzz_rates, test_fuzz_rates_big = _twice(_rates, _mutated(RATES))


# ------------------------------------------------------------------ traces


def _trace_text() -> str:
    with _fresh_dir() as d:
        assert main(["run", str(HERE / "data" / "tiny.yaml"), "--backend", "abstract",
                     "--seed", "2", "--out", "r"]) == 0
        return (d / "r" / "trace.jsonl").read_text()


TRACE = _trace_text()


def _trace(text: str) -> None:
    with _fresh_dir() as d:
        (d / "t.jsonl").write_text(text)
        _cli(["replay", "t.jsonl"], d)


test_fuzz_traces, test_fuzz_traces_big = _twice(_trace, _mutated(TRACE))


# ------------------------------------------------------------------ counterexamples


def _cex_text() -> str:
    import json

    from proofs import check
    from proofs.report import trace_json
    from spec.bundled import resolve_mission_path
    from spec.loader import load_mission

    report = check(load_mission(resolve_mission_path("book_fetch_table1")))
    v = next(v for v in report.verdicts if v.traces)
    return json.dumps({"mission": "book_fetch_table1", "source": report.mission.source,
                       "obligation": v.obligation, "trace": trace_json(v.traces[0])}, indent=2)


CEX = _cex_text()


def _cex(text: str) -> None:
    from planner.counterexample import load_counterexample
    from spec.bundled import resolve_mission_path
    from spec.loader import load_mission

    m = load_mission(resolve_mission_path("book_fetch_table1"))
    with _fresh_dir() as d:
        (d / "c.json").write_text(text)
        try:
            load_counterexample(d / "c.json", m)
        except SpecError as exc:
            line = exc.one_line()
            assert "\n" not in line and line.startswith(str(d / "c.json")), line


test_fuzz_counterexamples, test_fuzz_counterexamples_big = _twice(_cex, _mutated(CEX))


# ------------------------------------------------------------------ worlds and sim fault plans


def _world(text: str) -> None:
    from sim.fault_file import check_against_world, parse_sim_faults
    from sim.world_loader import load_world

    with _fresh_dir() as d:
        (d / "w.yaml").write_text(text)
        try:
            world = load_world(d / "w.yaml")
        except SpecError as exc:
            assert "\n" not in exc.one_line() and exc.location.line > 0, exc.one_line()
            return
        check_against_world(parse_sim_faults(SIM_PLAN, "f.yaml"), world)


test_fuzz_worlds, test_fuzz_worlds_big = _twice(_world, _mutated(OFFICE))


@functools.lru_cache(maxsize=1)
def _office() -> World:
    from sim.world_loader import load_world

    return load_world(ROOT / "sim" / "worlds" / "office.yaml")


def _sim_plan(text: str) -> None:
    from sim.fault_file import check_against_world, parse_sim_faults

    world = _office()
    try:
        check_against_world(parse_sim_faults(text, "f.yaml"), world)
    except SpecError as exc:
        line = exc.one_line()
        assert "\n" not in line and line.startswith("f.yaml:"), line


test_fuzz_sim_fault_plans, test_fuzz_sim_fault_plans_big = _twice(_sim_plan, _mutated(SIM_PLAN))


# ------------------------------------------------------------------ command-line arguments

_WORDS = ["check", "run", "campaign", "replay", "export", "analyze", "--backend", "abstract",
          "--out", "o", ".", "", "--json", "--runs", "0", "1", "3", "-1", "99999999999999999999",
          "--seed", "--workers", "65", "--to", "promela", "prism", "dot", "mdp", "smtlib",
          "--highlight", "--step-limit", "--timeout", "0.5", "nan", "--engine", "explicit",
          "--faults", "--replay-schedule", "ok,,fail", "ok", "--trace", "t.jsonl", "--junit",
          "m.yaml", "book_fetch_table1", "--force", "--unverified", "--rates", "x", "/dev/zero",
          "１"]


def _argv(words: list[str]) -> None:
    if not words or words[0] not in ("check", "campaign", "replay", "export", "analyze", "run"):
        words = ["check", *words]
    if words[0] == "run" and "abstract" not in words:
        words = [*words, "--backend", "abstract"]  # the sim backend is exercised by tests/sim
    if words[0] == "campaign":  # a few runs: the campaign itself is tested elsewhere
        words = [w for w in words if w not in ("99999999999999999999", "--runs")]
        words = [*words, "--runs", "3"]
    with _fresh_dir() as d:
        (d / "m.yaml").write_text(TINY)
        _cli(words, d)


test_fuzz_arguments, test_fuzz_arguments_big = _twice(
    _argv, st.lists(st.sampled_from(_WORDS), max_size=7))
