"""Independent cross-checks: SPIN, Storm and cvc5 run on our exports, and their answers parsed.

Each tool gets a model written by ``proofs/export/`` straight from the mission file (not from
``spec/semantics.py``), and its answer is turned into the same two verdicts the checker gives:
*termination* (every run ends in GOAL or GIVEUP, nothing stuck) and *reachable* (some run
reaches GOAL). cvc5 re-checks the SMT-LIB2 scripts of z3's certificates.

External programs run in a directory the caller owns, with a timeout and captured output; a
missing tool is :class:`ToolMissing` (tests turn it into a skip), a tool that fails or gives
an answer we cannot read is :class:`ToolFailed` with the tail of its output.
"""

from __future__ import annotations

import re
import shutil
import subprocess
import tempfile
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from proofs.analysis.rates import Rates
from proofs.export.prism import PROPERTIES_DTMC, PROPERTIES_MDP, to_prism
from proofs.export.promela import DSTEP_LIMIT, promela_batch
from proofs.export.tools import ToolFailed, ToolMissing
from proofs.verdict import Certificate
from spec.model import Mission

__all__ = [
    "Cvc5Answer",
    "SpinRun",
    "SpinVerdicts",
    "StormVerdicts",
    "ToolFailed",
    "ToolMissing",
    "cvc5_available",
    "cvc5_check_script",
    "cvc5_recheck",
    "spin_available",
    "spin_check",
    "spin_check_batch",
    "storm_analysis",
    "storm_available",
    "storm_longest_run",
    "storm_verdicts",
]


@dataclass(frozen=True, slots=True)
class SpinVerdicts:
    """SPIN's answers for one mission: None where the search was incomplete."""

    mission: str
    terminates: bool | None
    reachable: bool | None
    states: int  # stored states of the two searches together


@dataclass(frozen=True, slots=True)
class SpinRun:
    """A batch run: per-mission verdicts and where the time went (seconds)."""

    verdicts: tuple[SpinVerdicts, ...]
    generate: float
    compile: float
    search: float

    @property
    def total(self) -> float:
        return self.generate + self.compile + self.search


def spin_available() -> bool:
    return shutil.which("spin") is not None and shutil.which("gcc") is not None


def _run(cmd: Sequence[str], cwd: Path, timeout: float) -> str:
    try:
        proc = subprocess.run(list(cmd), cwd=cwd, capture_output=True, text=True,
                              timeout=timeout, check=False)
    except subprocess.TimeoutExpired as e:
        raise ToolFailed(f"{cmd[0]} timed out after {timeout:g} s") from e
    except FileNotFoundError as e:
        raise ToolMissing(f"{cmd[0]} is not installed") from e
    out = proc.stdout + proc.stderr
    if proc.returncode != 0:
        tail = " | ".join(out.strip().splitlines()[-3:])
        raise ToolFailed(f"{' '.join(cmd[:2])} exited with {proc.returncode}: {tail}")
    return out


_ERRORS = re.compile(r"errors: (\d+)")
_STORED = re.compile(r"(\d+) states, stored")


def _pan(workdir: Path, claim: str, accept: bool, timeout: float, depth: int,
         hash_bits: int) -> tuple[bool | None, int]:
    """Run one claim; True = the claim was violated, None = incomplete search."""
    cmd = ["./pan", "-N", claim, f"-m{depth}", f"-w{hash_bits}"]
    if accept:
        cmd.insert(1, "-a")
    out = _run(cmd, workdir, timeout)
    errors = _ERRORS.search(out)
    stored = _STORED.search(out)
    if errors is None or stored is None:
        raise ToolFailed(f"pan -N {claim}: no 'errors:' line in its output")
    violated = int(errors.group(1)) > 0
    if not violated and ("max search depth too small" in out or "out of memory" in out
                         or "MEMLIM" in out):
        return None, int(stored.group(1))
    return violated, int(stored.group(1))


def spin_check_batch(missions: Sequence[Mission], workdir: Path, *, timeout: float = 300.0,
                     local_budgets: bool = False, depth: int = 1_000_000,
                     hash_bits: int = 22, optimize: str = "-O1",
                     memlim_mb: int | None = None, collapse: bool = False,
                     dstep_limit: int = DSTEP_LIMIT) -> SpinRun:
    """Generate one Promela model for ``missions``, compile it once, search every claim.

    ``workdir`` must exist and belong to the caller (the model, ``pan.c``, ``pan`` and trails
    are written there). ``timeout`` bounds each subprocess. ``memlim_mb`` compiles ``pan`` with
    ``-DMEMLIM`` so that a search too big for the machine stops there (its verdict is then
    None: incomplete) instead of exhausting memory; ``collapse`` compiles it with
    ``-DCOLLAPSE`` (SPIN's state-vector compression: about half the memory per state on
    models of many budget counters). ``dstep_limit``: see
    :func:`proofs.export.promela.promela_batch`.

    Raises:
        ToolMissing: ``spin`` or ``gcc`` is not installed.
        ToolFailed: a step failed or timed out, or pan's output could not be read.
    """
    if not spin_available():
        raise ToolMissing("SPIN needs the programs 'spin' and 'gcc' (Debian: apt-get install "
                          "spin gcc)")
    t0 = time.perf_counter()
    model = promela_batch(missions, local_budgets=local_budgets, dstep_limit=dstep_limit)
    (workdir / "model.pml").write_text(model.text)
    t1 = time.perf_counter()
    _run(["spin", "-a", "model.pml"], workdir, timeout)
    defines = ([] if memlim_mb is None else [f"-DMEMLIM={memlim_mb}"]) \
        + (["-DCOLLAPSE"] if collapse else [])
    _run(["gcc", optimize, "-w", "-DVECTORSZ=65536", *defines, "-o", "pan", "pan.c"], workdir,
         timeout)
    t2 = time.perf_counter()
    verdicts = []
    for m, term, goal in zip(missions, model.terminates, model.goal_never):
        cycle, s1 = _pan(workdir, term, True, timeout, depth, hash_bits)
        reached, s2 = _pan(workdir, goal, False, timeout, depth, hash_bits)
        verdicts.append(SpinVerdicts(m.name, None if cycle is None else not cycle, reached,
                                     s1 + s2))
    t3 = time.perf_counter()
    return SpinRun(tuple(verdicts), t1 - t0, t2 - t1, t3 - t2)


def spin_check(mission: Mission, workdir: Path, **options: object) -> SpinVerdicts:
    """:func:`spin_check_batch` for one mission."""
    run = spin_check_batch([mission], workdir, **options)  # type: ignore[arg-type]
    return run.verdicts[0]


# ------------------------------------------------------------------ Storm

@dataclass(frozen=True, slots=True)
class StormVerdicts:
    """Storm's min/max reachability on the adversarial MDP, and the verdicts they give."""

    mission: str
    pmax_goal: float
    pmin_goal: float
    pmin_terminal: float
    pmax_stuck: float
    states: int

    @property
    def reachable(self) -> bool:
        return self.pmax_goal > 0

    @property
    def terminates(self) -> bool:
        return self.pmin_terminal == 1 and self.pmax_stuck == 0


def _stormpy() -> Any:
    try:
        import stormpy
    except ImportError as e:
        raise ToolMissing("Storm needs the Python package 'stormpy' (pip install stormpy)"
                          ) from e
    return stormpy


def storm_available() -> bool:
    try:
        _stormpy()
    except ToolMissing:
        return False
    return True


def _storm_values(text: str, properties: Mapping[str, str], exact: bool,
                  engine: str = "sparse") -> tuple[dict[str, float], int]:
    if engine == "dd":
        return _storm_values_dd(text, properties)
    sp = _stormpy()
    try:
        program = sp.parse_prism_program_from_string(text) \
            if hasattr(sp, "parse_prism_program_from_string") else None
    except Exception as e:  # noqa: BLE001 - stormpy raises its own C++ exception types
        raise ToolFailed(f"Storm could not parse the model: {e}") from e
    if program is None:
        program = _parse_via_file(sp, text)
    props = sp.parse_properties(";".join(properties.values()), program)
    try:
        model = sp.build_model[sp.Rational](program, props) if exact \
            else sp.build_model(program, props)
    except Exception as e:  # noqa: BLE001
        raise ToolFailed(f"Storm could not build the model: {e}") from e
    env = sp.environments.default(model)
    if not exact:
        env.solver().set_linear_equation_solver_type(sp.environments.EquationSolverType.EIGEN)
        mm = env.solver().min_max()
        mm.method = sp.environments.MinMaxMethod.POLICY_ITERATION
    init = model.initial_states[0]
    out: dict[str, float] = {}
    for name, prop in zip(properties, props):
        res = sp.model_checking(model, prop, environment=env)
        out[name] = float(res.get_value(init))
    return out, int(model.nr_states)


def _storm_values_dd(text: str, properties: Mapping[str, str]) -> tuple[dict[str, float], int]:
    """Storm's symbolic engine: the model built as decision diagrams (Sylvan BDDs/MTBDDs) and
    checked on them, in doubles. Formulas are substituted first (the DD builder cannot
    translate labels defined through them)."""
    sp = _stormpy()
    program = _parse_via_file(sp, text).substitute_formulas()
    props = sp.parse_properties(";".join(properties.values()), program)
    try:
        model = sp.build_symbolic_model(program, props)
    except Exception as e:  # noqa: BLE001
        raise ToolFailed(f"Storm could not build the symbolic model: {e}") from e
    initial = sp.create_filter_initial_states(model)
    out: dict[str, float] = {}
    for name, prop in zip(properties, props):
        res = sp.model_checking(model, prop, only_initial_states=True)
        res.filter(initial)  # one initial state: its value is the filtered min (= max)
        out[name] = float(res.get_min())
    return out, int(model.nr_states)


def _parse_via_file(sp: Any, text: str) -> Any:
    with tempfile.TemporaryDirectory(prefix="aprim-storm-") as d:
        path = Path(d) / "model.prism"
        path.write_text(text)
        try:
            return sp.parse_prism_program(str(path))
        except Exception as e:  # noqa: BLE001
            raise ToolFailed(f"Storm could not parse the model: {e}") from e


def storm_verdicts(mission: Mission, *, exact: bool = True, local_budgets: bool = False,
                   engine: str = "sparse") -> StormVerdicts:
    """Build the adversarial MDP in Storm and ask :data:`PROPERTIES_MDP`.

    ``engine``: ``"sparse"`` (explicit state, exact rationals when ``exact``) or ``"dd"``
    (Storm's symbolic engine, doubles; ``exact`` is ignored).

    Raises:
        ToolMissing: stormpy is not installed.
        ToolFailed: Storm rejected the model.
    """
    text = to_prism(mission, local_budgets=local_budgets)
    v, states = _storm_values(text, PROPERTIES_MDP, exact, engine)
    return StormVerdicts(mission.name, v["pmax_goal"], v["pmin_goal"], v["pmin_terminal"],
                         v["pmax_stuck"], states)


def storm_longest_run(mission: Mission, *, exact: bool = True,
                      local_budgets: bool = False) -> float:
    """``Rmax=? [F "done"]`` over reward ``runs`` with stuck states absorbing: the longest run
    (``inf`` when a run can go on forever)."""
    text = to_prism(mission, absorbing_stuck=True, local_budgets=local_budgets)
    v, _ = _storm_values(text, {"longest": 'Rmax=? [F "done"]'}, exact)
    return v["longest"]


def storm_analysis(mission: Mission, rates: Rates, *, exact: bool = True,
                   local_budgets: bool = False, with_time: bool = True,
                   engine: str = "sparse") -> tuple[dict[str, float], int]:
    """Storm's numbers for the DTMC of ``mission`` under ``rates``: :data:`PROPERTIES_DTMC`
    (``time`` only when ``with_time``) and the number of states. ``engine`` as for
    :func:`storm_verdicts`."""
    text = to_prism(mission, rates, local_budgets=local_budgets)
    props = dict(PROPERTIES_DTMC)
    if not with_time:
        del props["time"]
    return _storm_values(text, props, exact, engine)


# ------------------------------------------------------------------ cvc5

@dataclass(frozen=True, slots=True)
class Cvc5Answer:
    """cvc5's answer to one certificate script (``unsat`` is the expected one)."""

    title: str
    answer: str  # unsat | sat | unknown | error: ...
    quantified: bool


def cvc5_available() -> bool:
    try:
        import cvc5  # noqa: F401
    except ImportError:
        return False
    return True


def cvc5_check_script(text: str, *, timeout: float = 60.0) -> str:
    """cvc5's answer to one SMT-LIB2 script: ``unsat``, ``sat``, ``unknown`` or ``error: ...``.

    A fresh solver per script; ``timeout`` becomes cvc5's ``tlimit-per`` (milliseconds).

    Raises:
        ToolMissing: the cvc5 Python package is not installed.
    """
    try:
        import cvc5
    except ImportError as e:
        raise ToolMissing("cvc5 needs the Python package 'cvc5' (pip install cvc5)") from e
    tm = cvc5.TermManager()
    solver = cvc5.Solver(tm)
    solver.setOption("tlimit-per", str(int(timeout * 1000)))
    parser = cvc5.InputParser(solver)
    parser.setStringInput(cvc5.InputLanguage.SMT_LIB_2_6, text, "certificate")
    symbols = parser.getSymbolManager()
    answers: list[str] = []
    try:
        while True:
            cmd = parser.nextCommand()
            if cmd.isNull():
                break
            out = cmd.invoke(solver, symbols)
            if "check-sat" in str(cmd):
                answers.append(str(out).strip())
    except RuntimeError as e:
        return f"error: {' '.join(str(e).split())[:200]}"
    if len(answers) != 1:
        return f"error: expected one check-sat answer, got {len(answers)}"
    return answers[0]


def cvc5_recheck(certificate: Certificate, *, timeout: float = 60.0) -> tuple[Cvc5Answer, ...]:
    """cvc5's answer to every script of a z3 certificate (all ``unsat`` = it re-checks)."""
    out = []
    for text in certificate.smtlib:
        title = text.split("\n", 1)[0].lstrip("; ").strip()
        out.append(Cvc5Answer(title, cvc5_check_script(text, timeout=timeout),
                              "(forall" in text))
    return tuple(out)
