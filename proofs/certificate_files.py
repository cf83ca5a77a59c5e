"""Certificates on disk, tied to their mission, and re-checking a ``check --out`` directory.

``aprim check --out DIR`` writes each PROVED verdict's SMT-LIB2 scripts as
``certificate-<obligation>-<i>.smt2`` and a manifest ``certificates.json``:

* the mission's name and :func:`mission_digest`, the SHA-256 of its canonical form (every
  field that has a meaning: variables, rows, contracts rendered from their parsed
  expressions, goal, invariants — not comments, spacing or source positions);
* per obligation its status, the certificate's kind and notes, and every script's file name
  and SHA-256.

Every script starts with a comment naming the mission digest, so a script copied elsewhere
still says which mission it proves something about. :func:`recheck_dir` accepts a directory
only when the manifest is there and names the mission it is given (or the one its
``report.json`` came from), every PROVED obligation with a certificate has at least one
script, every listed script is present and unchanged, and every script answers ``unsat`` to
a fresh z3 and to cvc5 (cvc5 is skipped, with the reason, when its package is absent).
"""

from __future__ import annotations

import hashlib
import json
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import z3

from proofs.verdict import CheckReport, Status
from spec.expr import render
from spec.model import Contract, Mission

__all__ = [
    "MANIFEST",
    "RecheckResult",
    "SolverTally",
    "certificate_files",
    "mission_digest",
    "recheck_dir",
]

MANIFEST = "certificates.json"
#: The certificate kind a proof without verification conditions would have (never accepted).
_FORMAT = "aprim-certificates/1"


def _contract(c: Contract | None) -> str | None:
    return None if c is None else render(c.expr)


def canonical_form(mission: Mission) -> dict[str, Any]:
    """Everything about ``mission`` that has a meaning, as plain JSON data."""
    return {
        "mission": mission.name,
        "vars": [[v.name, repr(v.type), repr(v.init), v.physical] for v in mission.variables],
        "rows": [[r.id, r.kind.value, r.primitive, r.param, r.ok, r.fail, r.retries,
                  r.exhausted, r.can_give_up,
                  [_contract(c) for c in (r.pre, r.post, r.ok_if, r.fail_if, r.on_fail)]]
                 for r in mission.rows],
        "goal": _contract(mission.goal),
        "invariants": [[i.name, _contract(i.contract)] for i in mission.invariants],
    }


def mission_digest(mission: Mission) -> str:
    """``sha256:<hex>`` of the mission's canonical form (see the module docstring)."""
    text = json.dumps(canonical_form(mission), sort_keys=True, separators=(",", ":"))
    return "sha256:" + hashlib.sha256(text.encode()).hexdigest()


def _sha(text: str) -> str:
    return hashlib.sha256(text.encode()).hexdigest()


def _safe(name: str) -> str:
    return "".join(c if c.isalnum() or c in "-_" else "_" for c in name)


def certificate_files(report: CheckReport) -> dict[str, str]:
    """File name -> text of every certificate script and of the manifest, for ``--out``."""
    digest = mission_digest(report.mission)
    files: dict[str, str] = {}
    obligations: dict[str, Any] = {}
    for v in report.verdicts:
        entry: dict[str, Any] = {"status": v.status.value}
        if v.certificate is not None:
            scripts = []
            n = len(v.certificate.smtlib)
            for i, body in enumerate(v.certificate.smtlib):
                name = f"certificate-{_safe(v.obligation)}-{i}.smt2"
                text = (f"; aprim certificate: mission {report.mission.name} {digest}\n"
                        f"; obligation {v.obligation}, script {i + 1} of {n}: must be unsat\n"
                        + body)
                files[name] = text
                scripts.append({"file": name, "sha256": _sha(text)})
            entry.update(kind=v.certificate.kind, notes=list(v.certificate.notes),
                         scripts=scripts)
        obligations[v.obligation] = entry
    manifest = {"format": _FORMAT, "mission": report.mission.name, "digest": digest,
                "source": report.mission.source, "obligations": obligations}
    files[MANIFEST] = json.dumps(manifest, indent=2) + "\n"
    return files


@dataclass(frozen=True, slots=True)
class SolverTally:
    """One solver's answers over every script: how many were unsat, and the rest by file."""

    solver: str
    unsat: int
    failed: tuple[tuple[str, str], ...] = ()
    skipped: str = ""  # why the solver did not run


@dataclass(frozen=True, slots=True)
class RecheckResult:
    """``accepted`` only when nothing in ``problems`` and every solver that ran said unsat."""

    accepted: bool
    problems: tuple[str, ...]
    scripts: int
    tallies: tuple[SolverTally, ...]
    seconds: float

    def exit_code(self) -> int:
        return 0 if self.accepted else 1


def _z3_answer(text: str, timeout: float) -> str:
    ctx = z3.Context()
    solver = z3.Solver(ctx=ctx)
    solver.set("random_seed", 0)
    solver.set("timeout", int(timeout * 1000))
    try:
        solver.from_string(text)
    except z3.Z3Exception as exc:
        return f"error: {exc}"
    return str(solver.check())


def recheck_dir(out: Path, mission: Mission, *, solvers: Sequence[str] = ("z3", "cvc5"),
                timeout: float = 60.0) -> RecheckResult:
    """Re-check the certificates in ``out`` (written by ``check --out``) against ``mission``."""
    t0 = time.perf_counter()
    problems: list[str] = []
    path = Path(out) / MANIFEST
    try:
        manifest = json.loads(path.read_text())
    except FileNotFoundError:
        return RecheckResult(False, (f"{path}: no certificate manifest (was the directory "
                                     "written by 'aprim check --out'?)",), 0, (), 0.0)
    except (OSError, ValueError) as exc:
        return RecheckResult(False, (f"{path}: unreadable manifest: {exc}",), 0, (), 0.0)
    if not isinstance(manifest, dict) or manifest.get("format") != _FORMAT:
        return RecheckResult(False, (f"{path}: not an {_FORMAT} manifest",), 0, (), 0.0)
    want = mission_digest(mission)
    if manifest.get("digest") != want:
        problems.append(f"the certificates are for mission {manifest.get('mission')!r} "
                        f"({manifest.get('digest')}), not for {mission.name!r} ({want})")
    obligations = manifest.get("obligations")
    if not isinstance(obligations, dict) or not obligations:
        problems.append("the manifest lists no obligations")
        obligations = {}
    texts: list[tuple[str, str]] = []
    for name, entry in sorted(obligations.items()):
        if not isinstance(entry, dict) or entry.get("status") != Status.PROVED.value:
            continue
        if "kind" not in entry:
            continue  # proved without a certificate (well-formed, a witness, nothing to check)
        scripts = entry.get("scripts")
        if not isinstance(scripts, list) or not scripts:
            problems.append(f"{name}: the certificate is empty (no script to re-check)")
            continue
        for item in scripts:
            file = Path(out) / str(item.get("file", ""))
            try:
                text = file.read_text()
            except OSError:
                problems.append(f"{name}: script {file.name} is missing")
                continue
            if _sha(text) != item.get("sha256"):
                problems.append(f"{name}: script {file.name} was changed after it was written")
            if want not in text.split("\n", 1)[0]:
                problems.append(f"{name}: script {file.name} does not name this mission")
            texts.append((file.name, text))
    if not texts and not problems:
        problems.append("no certificate script to re-check")
    tallies = []
    for solver in solvers:
        tallies.append(_run_solver(solver, texts, timeout))
    for t in tallies:
        problems += [f"{t.solver}: {file} answered {answer}" for file, answer in t.failed]
    return RecheckResult(not problems, tuple(problems), len(texts), tuple(tallies),
                         time.perf_counter() - t0)


def _run_solver(solver: str, texts: Sequence[tuple[str, str]], timeout: float) -> SolverTally:
    if solver == "z3":
        answers = [(f, _z3_answer(t, timeout)) for f, t in texts]
    elif solver == "cvc5":
        from proofs.crosscheck import cvc5_available, cvc5_check_script

        if not cvc5_available():
            return SolverTally("cvc5", 0, skipped="the Python package 'cvc5' is not installed")
        answers = [(f, cvc5_check_script(t, timeout=timeout)) for f, t in texts]
    else:
        raise ValueError(f"unknown solver {solver!r} (expected z3 or cvc5)")
    failed = tuple((f, a) for f, a in answers if a != "unsat")
    return SolverTally(solver, len(answers) - len(failed), failed)
