"""Readable and machine-readable forms of a :class:`CheckReport`, and writing ``--out`` dirs."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from proofs.evidence.certificate_files import certificate_files
from proofs.verdict import CheckReport, Trace, Verdict, VerdictStatus

__all__ = ["report_json", "report_text", "trace_json", "write_out_dir"]

_MARK = {VerdictStatus.PROVED: "PROVED ", VerdictStatus.REFUTED: "REFUTED", VerdictStatus.UNKNOWN: "UNKNOWN"}


def report_text(report: CheckReport, *, color: bool = False) -> str:
    """One line per obligation (verdict, time, what it means), traces indented below."""
    m = report.mission
    lines = [f"mission {m.name} ({m.source}): {len(m.rows)} rows, {len(m.variables)} variables,"
             f" engine {report.engine}"]
    width = max((len(v.obligation) for v in report.verdicts), default=10)
    for v in report.verdicts:
        mark = _MARK[v.status]
        if color:
            code = {VerdictStatus.PROVED: "32", VerdictStatus.REFUTED: "31", VerdictStatus.UNKNOWN: "33"}[v.status]
            mark = f"\x1b[{code}m{mark}\x1b[0m"
        lines.append(f"  {mark} {v.obligation:<{width}} {v.seconds * 1000:8.1f} ms  {v.message}")
        for t in v.traces:
            lines.append(f"      {t.render()}")
        for w in v.warnings:
            lines.append(f"      warning: {w}")
    for w in report.warnings:
        lines.append(f"  warning: {w}")
    proved = sum(1 for v in report.verdicts if v.status is VerdictStatus.PROVED)
    lines.append(f"{proved}/{len(report.verdicts)} obligations proved in "
                 f"{report.seconds * 1000:.0f} ms")
    return "\n".join(lines)


def trace_json(trace: Trace) -> dict[str, Any]:
    return {
        "text": trace.render(),
        "loop_start": trace.loop_start,
        "stuck": trace.stuck,
        "steps": [
            {
                "row": s.row,
                "label": s.label,
                "values": dict(s.values),
                "spent": {str(r): n for r, n in s.spent},
                "outcome": None if s.outcome is None else s.outcome.value,
            }
            for s in trace.steps
        ],
    }


def _verdict_json(v: Verdict) -> dict[str, Any]:
    return {
        "obligation": v.obligation,
        "status": v.status.value,
        "message": v.message,
        "location": {"file": v.location.file, "line": v.location.line, "col": v.location.col},
        "engine": v.engine,
        "seconds": round(v.seconds, 6),
        "traces": [trace_json(t) for t in v.traces],
        "warnings": list(v.warnings),
        "core": list(v.core),
        "certificate": None if v.certificate is None else {
            "kind": v.certificate.kind, "notes": list(v.certificate.notes),
            "scripts": len(v.certificate.smtlib),
        },
    }


def report_json(report: CheckReport) -> dict[str, Any]:
    return {
        "mission": report.mission.name,
        "source": report.mission.source,
        "engine": report.engine,
        "seconds": round(report.seconds, 6),
        "all_proved": report.all_proved,
        "exit_code": report.exit_code(),
        "verdicts": [_verdict_json(v) for v in report.verdicts],
        "warnings": list(report.warnings),
    }


def write_out_dir(report: CheckReport, out: Path, smtlib: dict[str, str]) -> list[Path]:
    """Write report.json, certificates, SMT-LIB2 obligations and counterexamples into ``out``.

    ``out`` is created if missing; nothing else in it is touched. Callers that publish to a
    user's path write into a temporary directory first (``aprim check --out`` does, through
    :mod:`aprim.output_dir`), so an interrupted run never leaves a half-written directory.
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "report.json").write_text(json.dumps(report_json(report), indent=2) + "\n")
    for name, script in smtlib.items():
        (out / f"obligation-{_safe(name)}.smt2").write_text(script)
    for file, text in certificate_files(report).items():  # scripts and their manifest
        (out / file).write_text(text)
    for v in report.verdicts:
        # a proved obligation's trace shows that something can happen (a witness); a
        # refuted one's shows that the property fails (a counterexample)
        kind = "witness" if v.status.value == "proved" else "counterexample"
        for i, t in enumerate(v.traces):
            cex = {"mission": report.mission.name, "source": report.mission.source,
                   "obligation": v.obligation, "trace": trace_json(t)}
            (out / f"{kind}-{_safe(v.obligation)}-{i}.json").write_text(
                json.dumps(cex, indent=2) + "\n")
    return sorted(out.iterdir())


def _safe(name: str) -> str:
    return "".join(c if c.isalnum() or c in "-_" else "_" for c in name)
