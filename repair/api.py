"""``repair(mission)``: the search, the patched text, its from-scratch check, the explanation.

>>> from spec.loader import load_mission
>>> result = repair(load_mission("spec/missions/book_fetch_table1.yaml"))
>>> result.status.value, result.cost, result.report.all_proved
('repaired', 5, True)
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum
from pathlib import Path

from proofs import check
from proofs.verdict import CheckReport
from repair.edits import Costs, Edit, EditSpace, edit_space
from repair.patch import patch_text, unified_diff
from repair.search import Conflict, SearchResult, cegar
from spec.loader import load_mission_text
from spec.model import Mission

__all__ = ["EditReason", "RepairResult", "RepairStatus", "repair"]


class RepairStatus(str, Enum):
    REPAIRED = "repaired"    # a minimum-cost repair was found and proves (exit 0)
    NOTHING = "nothing"      # every obligation already proved (exit 0)
    NONE = "none"            # no repair within the edit space and max_edits (exit 1)
    UNKNOWN = "unknown"      # a check stayed unknown, so "none" is not proved (exit 3)


@dataclass(frozen=True, slots=True)
class EditReason:
    """An edit and the counterexamples it rules out (``obligation: counterexample``)."""

    edit: Edit
    closes: tuple[str, ...]


@dataclass(frozen=True, slots=True)
class RepairResult:
    """What :func:`repair` found.

    ``report`` is the check of the *repaired text* reloaded from scratch (certificates
    re-checked) — the proof; ``minimality`` the UNSAT answer that no cheaper edit set proves;
    ``reason`` says, when there is no repair, which obligation no edit can close and why.
    """

    status: RepairStatus
    mission: Mission
    edits: tuple[Edit, ...]
    cost: int
    reasons: tuple[EditReason, ...]
    alternatives: tuple[tuple[Edit, ...], ...]
    original: CheckReport
    report: CheckReport | None
    text: str | None
    diff: str
    minimality: str
    reason: str
    checks: int
    seconds: float
    contracts_edited: bool

    def exit_code(self) -> int:
        return {RepairStatus.REPAIRED: 0, RepairStatus.NOTHING: 0, RepairStatus.NONE: 1,
                RepairStatus.UNKNOWN: 3}[self.status]


def _reasons(edits: tuple[Edit, ...], conflicts: tuple[Conflict, ...]) -> tuple[EditReason, ...]:
    out = []
    for e in edits:
        first = [c for c in conflicts if c.first and e in c.add]
        later = [c for c in conflicts if not c.first and e in c.add]
        closes = [f"{c.obligation}: {c.counterexample}" for c in first]
        closes += [f"{c.obligation}: {c.counterexample} (met after trying "
                   f"{', '.join(f'row {x.row} {x.describe()}' for x in c.candidate)})"
                   for c in later[:2] if not first]
        out.append(EditReason(e, tuple(dict.fromkeys(closes))))
    return tuple(out)


def _why_none(search: SearchResult, max_edits: int) -> str:
    names = search.unsat_obligations
    failing = {v.obligation: v for v in search.original.failed()}
    if names:
        # explain by the group member the unedited mission refutes with a core, if any
        ranked = sorted(names, key=lambda n: (n not in failing,
                                              not (failing.get(n) and failing[n].core)))
        name = ranked[0]
        v = failing.get(name) or next(
            (x for x in search.last.failed() if x.obligation == name), None)
        others = [n for n in names if n != name]
        keep = f" without losing '{others[0]}'" if others else ""
        parts = [f"no edit within the edit space closes obligation '{name}'{keep}"]
        if v is not None:
            parts.append(f": {v.message}")
            stuck = [c for c in search.conflicts if c.obligation == name and not c.add
                     and not c.drop]
            if stuck:
                parts.append(f"; counterexample {stuck[0].counterexample} depends on no row "
                             "slot repair may change")
            if v.core and "forced by" not in v.message:
                parts.append(f"; it is forced by the contracts {', '.join(v.core)}, which "
                             "repair does not edit (--contracts lets it weaken a pre)")
        else:
            parts.append(f" with at most {max_edits} edits")
        return "".join(parts)
    left = sorted({c.obligation for c in search.conflicts})
    return (f"no set of at most {max_edits} edits closes all of {', '.join(left)} together "
            "(raise --max-edits, or --contracts to let repair weaken a pre)")


def repair(mission: Mission, *, costs: Costs = Costs(), max_edits: int = 10, budget: int = 3,
           contracts: bool = False, all_alternatives: bool = False, targets: str = "recovery",
           timeout: float | None = None) -> RepairResult:
    """A minimum-cost set of table edits after which every obligation of ``mission`` is
    PROVED, checked from scratch on the patched YAML text.

    Raises:
        ValueError: ``max_edits`` < 0, ``budget`` < 1 or an unknown ``targets``.
        AssertionError: the patched text does not prove (a bug in repair, never expected).
    """
    if max_edits < 0:
        raise ValueError("max_edits cannot be negative")
    space: EditSpace = edit_space(mission, costs, budget=budget, contracts=contracts,
                                  targets=targets)
    search = cegar(mission, space, lambda m: check(m, timeout=timeout, validate=False),
                   max_edits=max_edits, all_alternatives=all_alternatives)
    source = Path(mission.source).read_text(encoding="utf-8") if mission.source else ""
    common = dict(mission=mission, original=search.original, checks=search.checks,
                  seconds=search.seconds, alternatives=search.alternatives)
    if search.edits is None:
        status = RepairStatus.UNKNOWN if search.incomplete else RepairStatus.NONE
        reason = _why_none(search, max_edits)
        if search.incomplete:
            reason += " (but a check stayed unknown, so this is not proved)"
        return RepairResult(status=status, edits=(), cost=0, reasons=(), report=None,
                            text=None, diff="", minimality="", reason=reason,
                            contracts_edited=False, **common)  # type: ignore[arg-type]
    text = patch_text(source, mission, search.edits, budget) if search.edits else source
    reloaded = load_mission_text(text, mission.source)
    report = check(reloaded, timeout=timeout)
    if not report.all_proved:
        bad = ", ".join(f"{v.obligation}={v.status.value}" for v in report.failed())
        raise AssertionError(f"repair bug: the patched text does not prove ({bad})")
    status = RepairStatus.REPAIRED if search.edits else RepairStatus.NOTHING
    return RepairResult(
        status=status, edits=search.edits, cost=search.cost or 0,
        reasons=_reasons(search.edits, search.conflicts), report=report, text=text,
        diff=unified_diff(source, text, Path(mission.source).name),
        minimality=search.unsat_below or "", reason="",
        contracts_edited=any(e.field == "pre" for e in search.edits),
        **common)  # type: ignore[arg-type]
