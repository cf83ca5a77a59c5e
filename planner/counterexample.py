"""A counterexample file (``aprim check --out DIR`` writes ``counterexample-*.json``) read back as
the outcome pattern a backend must produce to make it happen again.

The file holds the mission, its source and a trace: steps ``{row, label, values, spent,
outcome}``, ``loop_start`` (a lasso: the steps from there repeat forever) and ``stuck`` (the
reason the last row cannot go on). Decision rows (START, CHANGE) are decided by the executor
from their guards, so the pattern lists the outcomes of *primitive* runs only, in order; its
``loop_start`` counts primitive runs too. Problems are one-line located
:class:`~spec.errors.SpecError`\\ s naming the file and field.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from spec.errors import Location, SpecError
from spec.json_input import json_location, loads_json, read_capped
from spec.model import Mission, RowKind

__all__ = ["OutcomePattern", "load_counterexample"]

MAX_BYTES = 16 * 1024 * 1024


@dataclass(frozen=True, slots=True)
class OutcomePattern:
    """What a counterexample asks of the world."""

    mission: str
    source: str
    obligation: str
    outcomes: tuple[str, ...]          # ok / fail / giveup, one per primitive run
    loop_start: int | None             # primitive run where the lasso's cycle starts
    rows: tuple[int, ...]              # the rows of the whole trace (decision rows included)
    stuck: str | None
    text: str
    loop_step: int = 0                 # trace step where the cycle starts (0 without a lasso)

    @property
    def lasso(self) -> bool:
        return self.loop_start is not None

    def step_limit(self, repeats: int = 3) -> int:
        """Steps enough to show the cycle ``repeats`` times (or the whole path)."""
        n = len(self.rows)
        if self.loop_start is None:
            return max(n, 1)
        cycle = n - self.loop_step
        return n + repeats * max(cycle, 1)


class _Located:
    """Turns a field path into the line and column of that value in the counterexample."""

    def __init__(self, text: str, file: str) -> None:
        self.text, self.file = text, file

    def __call__(self, _where: Location, path: str, message: str) -> SpecError:
        return SpecError(json_location(self.text, self.file, path), path, message)


def load_counterexample(path: str | Path, mission: Mission | None = None) -> OutcomePattern:
    """Read a counterexample; with ``mission``, check it is that mission's (rows exist).

    Raises:
        SpecError: unreadable, not JSON, a missing or wrong field, a row the mission does not
            have, or the counterexample of another mission.
    """
    name = str(path)
    where = Location(name)
    data = read_capped(path, MAX_BYTES, "counterexample")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        raise SpecError(Location(name, 1, 1), "", "not UTF-8 text") from None
    doc = loads_json(text, name)  # capped digits and nesting, no NaN
    where = Location(name, 1, 1)
    err = _Located(text, name)  # every field error names its line and column
    if not isinstance(doc, dict):
        raise err(where, "", "a counterexample is a JSON object")
    for key in ("mission", "source", "obligation"):
        if not isinstance(doc.get(key), str):
            raise err(where, key, "missing, or not a string")
    trace = doc.get("trace")
    if not isinstance(trace, dict) or not isinstance(trace.get("steps"), list):
        raise err(where, "trace.steps", "missing, or not a list")
    loop = trace.get("loop_start")
    if loop is not None and (not isinstance(loop, int) or isinstance(loop, bool)):
        raise err(where, "trace.loop_start", "expected a step index or null")
    steps = trace["steps"]
    if loop is not None and not 0 <= loop < len(steps):
        raise err(where, "trace.loop_start", f"{loop} is not a step of the trace")
    if mission is not None and doc["mission"] != mission.name:
        raise err(where, "mission", f"a counterexample of {doc['mission']!r}, not of "
                                       f"{mission.name!r}")
    rows: list[int] = []
    outcomes: list[str] = []
    loop_run: int | None = None
    for i, s in enumerate(steps):
        p = f"trace.steps[{i}]"
        if not isinstance(s, dict) or not isinstance(s.get("row"), int) or isinstance(
                s.get("row"), bool):
            raise err(where, f"{p}.row", "missing, or not a row id")
        out = s.get("outcome")
        if out is not None and out not in ("ok", "fail", "giveup"):
            raise err(where, f"{p}.outcome", f"unknown outcome {out!r}")
        row = s["row"]
        kind = None
        if mission is not None:
            try:
                kind = mission.row(row).kind
            except (KeyError, ValueError, IndexError):
                raise err(where, f"{p}.row", f"mission {mission.name!r} has no row {row}"
                             ) from None
        if i == loop:
            loop_run = len(outcomes)
        rows.append(row)
        action = kind is RowKind.ACTION if kind is not None else str(s.get("label", "")) not in (
            "START", "GOAL", "GIVEUP") and not str(s.get("label", "")).startswith("CHANGE")
        if action and out is not None:
            outcomes.append(out)
    if loop_run is not None and loop_run >= len(outcomes):
        loop_run = None  # a cycle of decision rows only: nothing to force
    stuck = trace.get("stuck")
    shown = trace.get("text") if isinstance(trace.get("text"), str) else ""
    pattern = OutcomePattern(doc["mission"], doc["source"], doc["obligation"], tuple(outcomes),
                             loop_run, tuple(rows), stuck if isinstance(stuck, str) else None,
                             str(shown), loop if loop is not None else 0)
    return pattern
