"""Run traces: JSON lines, a header, one record per executed primitive, an end record.

Each record carries ``digest``, a SHA-256 chain over the previous digest and the record's own
canonical JSON, so a trace that was edited or truncated is refused with a one-line
:class:`SpecError` naming the line. Files are written atomically (a temporary file in the same
directory, then a rename): a trace is complete or absent, never half-written.

Header fields: ``mission``, ``mission_file``, ``mission_sha256``, ``seed``, ``fault_plan``,
``backend``, ``aprim_version``, ``verified``, ``unverified``, ``verification``, ``step_limit``.
Step fields: ``i``, ``row``, ``primitive``, ``param``, ``outcome``, ``exhausted``, ``next``,
``before``/``after`` (variable → value), ``spent_before``/``spent_after`` (budgeted row →
spent), ``monitor`` (check, passed, message), ``sim_time`` (seconds), ``ticks``,
``message``, ``replan`` (after a Fail), ``seed``, and ``notes`` when the backend measured
something about the step (the simulator's restore errors). End fields: ``status``, ``reason``,
``steps``, ``violation``, ``choices`` (the outcomes the fault plan chose).

No wall-clock time is written (traces of issue 15 on; older ones had a per-step ``wall``, still
read): the same mission, seed and fault plan give a byte-identical trace, digests included.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from planner.executor import RunResult, StepRecord
from planner.search import PlanResult
from spec.atomic_file import write_text_atomic
from spec.errors import Location, SpecError
from spec.json_input import loads_json, read_capped
from spec.model import Mission, Outcome

__all__ = [
    "FORMAT",
    "TraceFile",
    "TraceHeader",
    "aprim_version",
    "file_sha256",
    "read_trace",
    "trace_lines",
    "write_atomic",
    "write_trace",
]

FORMAT = "aprim-trace/1"
MAX_TRACE_BYTES = 256 * 1024 * 1024


def aprim_version() -> str:
    try:
        from importlib.metadata import version

        return version("aprim")
    except Exception:  # not installed (running from a checkout)
        return "0+checkout"


def file_sha256(path: str | Path) -> str | None:
    try:
        return hashlib.sha256(Path(path).read_bytes()).hexdigest()
    except OSError:
        return None


@dataclass(frozen=True, slots=True)
class TraceHeader:
    mission: str
    mission_file: str
    mission_sha256: str | None
    seed: int
    fault_plan: dict[str, Any] | None
    backend: str
    verified: bool
    unverified: bool
    verification: str
    step_limit: int
    aprim_version: str = ""

    @staticmethod
    def for_run(mission: Mission, result: RunResult, *, fault_plan: dict[str, Any] | None,
                backend: str, unverified: bool, verification: str, step_limit: int
                ) -> TraceHeader:
        return TraceHeader(mission.name, mission.source, file_sha256(mission.source),
                           result.seed, fault_plan, backend, result.verified, unverified,
                           verification, step_limit, aprim_version())

    def to_json(self) -> dict[str, Any]:
        return {"record": "header", "format": FORMAT, "mission": self.mission,
                "mission_file": self.mission_file, "mission_sha256": self.mission_sha256,
                "seed": self.seed, "fault_plan": self.fault_plan, "backend": self.backend,
                "verified": self.verified, "unverified": self.unverified,
                "verification": self.verification, "step_limit": self.step_limit,
                "aprim_version": self.aprim_version}


def _plan_json(plan: PlanResult | None) -> dict[str, Any] | None:
    if plan is None:
        return None
    return {"status": plan.status.value, "rows": list(plan.rows),
            "outcomes": [s.outcome.value for s in plan.steps],
            "probability": plan.probability, "reason": plan.reason}


def step_json(mission: Mission, rec: StepRecord, seed: int) -> dict[str, Any]:
    names = [v.name for v in mission.variables]
    budgeted = [r.id for r in mission.rows if r.retries is not None]
    out: dict[str, Any] = {
        "record": "step", "i": rec.index, "row": rec.row, "primitive": rec.primitive,
        "param": rec.param, "outcome": rec.outcome.value, "exhausted": rec.exhausted,
        "next": rec.next_row,
        "before": dict(zip(names, rec.before)), "after": dict(zip(names, rec.after)),
        "spent_before": {str(r): n for r, n in zip(budgeted, rec.spent_before)},
        "spent_after": {str(r): n for r, n in zip(budgeted, rec.spent_after)},
        "monitor": [{"check": c.name, "passed": c.passed, "message": c.message}
                    for c in rec.checks],
        "sim_time": rec.sim_time, "ticks": rec.ticks,
        "message": rec.message, "replan": _plan_json(rec.replan), "seed": seed,
    }
    # what the backend measured (simulated restore errors, forced outcomes); wall-clock
    # times (``wall*`` notes) stay out, so the same seed gives a byte-identical trace
    notes = {k: v for k, v in dict(rec.notes).items() if not str(k).startswith("wall")}
    if notes:
        out["notes"] = notes
    return out


def end_json(result: RunResult, choices: Sequence[Outcome] | None) -> dict[str, Any]:
    v = result.violation
    return {"record": "end", "status": result.status.value, "reason": result.reason,
            "steps": result.steps,
            "violation": None if v is None else {"step": v.step, "row": v.row,
                                                 "check": v.check, "message": v.message},
            "choices": None if choices is None else [o.value for o in choices]}


def _canonical(record: dict[str, Any]) -> str:
    return json.dumps(record, sort_keys=True, separators=(",", ":"), allow_nan=False)


def _digest(previous: str, body: str) -> str:
    return hashlib.sha256((previous + "\n" + body).encode()).hexdigest()[:32]


def trace_lines(header: TraceHeader, mission: Mission, result: RunResult,
                choices: Sequence[Outcome] | None = None) -> list[str]:
    """The trace as text lines (each with its chained digest)."""
    records = [header.to_json()]
    records += [step_json(mission, r, result.seed) for r in result.records]
    records.append(end_json(result, choices))
    out, prev = [], ""
    for rec in records:
        prev = _digest(prev, _canonical(rec))
        out.append(json.dumps({**rec, "digest": prev}, allow_nan=False))
    return out


#: the one atomic writer is :func:`spec.atomic_file.write_text_atomic`; this name stays for the
#: run path's callers (``backends/``), which another change is moving
write_atomic = write_text_atomic


def write_trace(path: str | Path, header: TraceHeader, mission: Mission, result: RunResult,
                choices: Sequence[Outcome] | None = None) -> None:
    """Write a run's trace atomically. The run must have been made with ``record=True``."""
    write_text_atomic(path, "\n".join(trace_lines(header, mission, result, choices)) + "\n")


# ---------------------------------------------------------------- reading


@dataclass(frozen=True, slots=True)
class TraceFile:
    """A trace read back and validated; ``lines`` gives each record's line number."""

    path: str
    header: dict[str, Any]
    steps: tuple[dict[str, Any], ...]
    end: dict[str, Any]
    lines: tuple[int, ...]

    def loc(self, index: int) -> Location:
        """Location of step ``index`` (header is line 1)."""
        return Location(self.path, self.lines[index + 1], 1)


_HEADER_FIELDS: dict[str, tuple[type, ...]] = {
    "format": (str,), "mission": (str,), "mission_file": (str,),
    "mission_sha256": (str, type(None)), "seed": (int,), "fault_plan": (dict, type(None)),
    "backend": (str,), "verified": (bool,), "unverified": (bool,), "verification": (str,),
    "step_limit": (int,), "aprim_version": (str,)}
_STEP_FIELDS: dict[str, tuple[type, ...]] = {
    "i": (int,), "row": (int,), "primitive": (str,), "param": (str, type(None)),
    "outcome": (str,), "exhausted": (bool,), "next": (int, type(None)), "before": (dict,),
    "after": (dict,), "spent_before": (dict,), "spent_after": (dict,), "monitor": (list,),
    "sim_time": (int, float), "ticks": (int,), "message": (str,),
    "replan": (dict, type(None)), "seed": (int,)}
_END_FIELDS: dict[str, tuple[type, ...]] = {
    "status": (str,), "reason": (str,), "steps": (int,), "violation": (dict, type(None)),
    "choices": (list, type(None))}


def _fields(rec: dict[str, Any], spec: dict[str, tuple[type, ...]], loc: Location,
            prefix: str) -> None:
    for name, types in spec.items():
        if name not in rec:
            raise SpecError(loc, f"{prefix}.{name}", "missing field")
        value = rec[name]
        if isinstance(value, bool) and bool not in types:
            raise SpecError(loc, f"{prefix}.{name}", "wrong type")
        if not isinstance(value, types):
            raise SpecError(loc, f"{prefix}.{name}",
                            f"expected {' or '.join(t.__name__ for t in types)}")


def read_trace(path: str | Path) -> TraceFile:
    """Read and validate a trace; every problem is a one-line :class:`SpecError`."""
    name = str(path)
    data = read_capped(path, MAX_TRACE_BYTES, "trace")  # a bounded read (replay /dev/zero)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        raise SpecError(Location(name, 1, 1), "", "not UTF-8 text") from None
    raw_lines = text.split("\n")
    if not text.endswith("\n"):
        last = len(raw_lines)
        raise SpecError(Location(name, last, 1), "",
                        "the trace is truncated (its last line is incomplete)")
    records: list[dict[str, Any]] = []
    numbers: list[int] = []
    prev = ""
    for n, line in enumerate(raw_lines[:-1], start=1):
        loc = Location(name, n, 1)
        if not line.strip():
            raise SpecError(loc, "", "empty line in trace")
        rec = loads_json(line, name, line_offset=n - 1)  # capped digits, nesting, no NaN
        if not isinstance(rec, dict) or not isinstance(rec.get("digest"), str):
            raise SpecError(loc, "digest", "a trace record is an object with a digest")
        digest = rec.pop("digest")
        try:
            prev = _digest(prev, _canonical(rec))
        except ValueError:
            raise SpecError(loc, "", "record holds a value JSON does not allow") from None
        if digest != prev:
            raise SpecError(loc, "digest",
                            "does not match the record: the trace was edited or corrupted")
        records.append(rec)
        numbers.append(n)
    if not records or records[0].get("record") != "header":
        raise SpecError(Location(name, 1, 1), "record", "a trace starts with a header record")
    header = records[0]
    _fields(header, _HEADER_FIELDS, Location(name, 1, 1), "header")
    if header["format"] != FORMAT:
        raise SpecError(Location(name, 1, 1), "header.format",
                        f"unsupported trace format {header['format']!r} (expected {FORMAT})")
    if len(records) < 2 or records[-1].get("record") != "end":
        raise SpecError(Location(name, numbers[-1], 1), "",
                        "the trace is truncated (no end record)")
    steps = records[1:-1]
    for k, rec in enumerate(steps):
        loc = Location(name, numbers[k + 1], 1)
        if rec.get("record") != "step":
            raise SpecError(loc, "record", f"expected a step record, found {rec.get('record')!r}")
        _fields(rec, _STEP_FIELDS, loc, f"steps[{k}]")
        if rec["i"] != k:
            raise SpecError(loc, f"steps[{k}].i", f"step numbered {rec['i']}, expected {k}")
        if rec["outcome"] not in ("ok", "fail", "giveup"):
            raise SpecError(loc, f"steps[{k}].outcome", f"unknown outcome {rec['outcome']!r}")
    end = records[-1]
    _fields(end, _END_FIELDS, Location(name, numbers[-1], 1), "end")
    if end["steps"] != len(steps):
        raise SpecError(Location(name, numbers[-1], 1), "end.steps",
                        f"says {end['steps']} steps, the trace has {len(steps)}")
    return TraceFile(name, header, tuple(steps), end, tuple(numbers))
