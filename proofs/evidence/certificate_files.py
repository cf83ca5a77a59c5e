"""Certificates on disk, tied to their mission, and re-checking a ``check --out`` directory.

``aprim check --out DIR`` writes a manifest ``certificates.json`` and, per proof, scripts:

* the manifest: the mission's name and :func:`mission_digest`, the SHA-256 of its canonical
  form (every field that has a meaning — not comments, spacing or source positions); per
  obligation its status, the certificate's kind and notes, ``standalone`` and ``gaps``, and
  every script's file name, SHA-256 and number of checks;
* ``certificate-<obligation>.smt2``: a stand-alone problem (:mod:`proofs.evidence.certificate_assembly`:
  the mission's independently generated transition relation, the engine's invariant claim,
  checks); ``certificate-<obligation>-<i>.smt2``: the engine's own scripts, for what has no
  stand-alone form (temporal properties, a termination argument over values).

Every script starts with a comment naming the mission digest. :func:`recheck_dir` accepts a
directory only when the manifest names the mission it is given, every proof with a
certificate has a script, every script is present, unchanged and names the mission, every
stand-alone script is exactly what the mission and its own claim give, and every check answers
``unsat`` to z3 and to cvc5 (cvc5 is skipped, with the reason, when its package is absent).
"""

from __future__ import annotations

import hashlib
import json
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from proofs.evidence.certificate_assembly import (
    CHECK_MARK,
    CHUNK_MARK,
    Assembler,
    claim_is_term,
    read_claims,
)
from proofs.evidence.certificate_solvers import Job, run_batch, split_chunks
from proofs.evidence.property_certificates import KIND as PROPERTY_KIND
from proofs.evidence.property_certificates import regenerated, standalone_file
from proofs.obligations import NO_STUCK, REACHABLE, TERMINATION
from proofs.verdict import CheckReport, Verdict, VerdictStatus
from spec.expr import render
from spec.ltl import render_ltl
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
        # issue 20: what the giveup and property obligations are about belongs to the mission
        "giveup": [_contract(mission.giveup_condition)]
        + [[r.id, _contract(r.giveup_condition)] for r in mission.rows
           if r.giveup_condition is not None],
        "properties": [[p.name, render_ltl(p.formula), p.fair] for p in mission.properties],
    }


def mission_digest(mission: Mission) -> str:
    """``sha256:<hex>`` of the mission's canonical form (see the module docstring)."""
    text = json.dumps(canonical_form(mission), sort_keys=True, separators=(",", ":"))
    return "sha256:" + hashlib.sha256(text.encode()).hexdigest()


def _sha(text: str) -> str:
    return hashlib.sha256(text.encode()).hexdigest()


def _safe(name: str) -> str:
    return "".join(c if c.isalnum() or c in "-_" else "_" for c in name)


def _certified(v: Verdict) -> bool:
    """Verdicts whose certificate is a proof: PROVED ones, and an unreachable GOAL."""
    return v.certificate is not None and (
        v.status is VerdictStatus.PROVED or (v.status is VerdictStatus.REFUTED and v.obligation == REACHABLE))


def _header(mission: Mission, digest: str, obligation: str, kind: str) -> str:
    return (f"; aprim certificate: mission {mission.name} {digest}\n"
            f"; obligation {obligation} ({kind}), stand-alone: the mission's transition "
            "relation, the invariant claimed, and checks that must all answer unsat")


def _claims(report: CheckReport, v: Verdict) -> tuple[dict[int, str], bool]:
    """The invariant ``v``'s proof rests on (termination: no-stuck's, the states it visits),
    and whether none is needed (a vacuous proof: no row can be bad, Inv = true will do)."""
    source = v
    if v.obligation == TERMINATION:
        source = next((w for w in report.verdicts if w.obligation == NO_STUCK), v)
    cert = source.certificate
    if cert is None:
        return {}, False
    return dict(cert.invariant), cert.kind == "vacuous"


def _ranks(v: Verdict) -> dict[int, str]:
    return dict(v.certificate.ranking) if v.certificate is not None else {}


def certificate_files(report: CheckReport) -> dict[str, str]:
    """File name -> text of every certificate script and of the manifest, for ``--out``.

    A state obligation (no-stuck, termination, goal, an invariant, an unreachable GOAL) gets
    one stand-alone script ``certificate-<obligation>.smt2`` (:mod:`proofs.evidence.certificate_assembly`);
    what it leaves to the engine (a temporal property; a termination argument over values)
    keeps the engine's own scripts, ``certificate-<obligation>-<i>.smt2``, marked so in the
    manifest."""
    digest = mission_digest(report.mission)
    files: dict[str, str] = {}
    obligations: dict[str, Any] = {}
    assembler: Assembler | None = None
    for v in report.verdicts:
        entry: dict[str, Any] = {"status": v.status.value}
        if v.certificate is not None and _certified(v):
            scripts = []
            gaps: tuple[str, ...] = ("no stand-alone form: the engine's scripts only",)
            claims, vacuous = _claims(report, v)
            if v.certificate.kind == PROPERTY_KIND:  # issue 14: proofs/property_certificates
                got = standalone_file(report.mission, v.obligation, v.certificate,
                                      _header(report.mission, digest, v.obligation,
                                              v.certificate.kind))
                if got is not None:
                    name = f"certificate-{_safe(v.obligation)}.smt2"
                    files[name] = got[0]
                    scripts.append({"file": name, "sha256": _sha(got[0]),
                                    "checks": len(got[1]), "standalone": True})
                    gaps = ()
            elif not claims and not vacuous:
                gaps = ("the engine handed out no invariant claim: its scripts only",)
            elif v.certificate.kind in ("inductive-invariant", "vacuous") \
                    or v.obligation == TERMINATION:
                assembler = assembler or Assembler(report.mission)
                alone = assembler.script(v.obligation, claims,
                                         _header(report.mission, digest, v.obligation,
                                                 v.certificate.kind), _ranks(v))
                if alone is not None:
                    name = f"certificate-{_safe(v.obligation)}.smt2"
                    files[name] = alone.text
                    scripts.append({"file": name, "sha256": _sha(alone.text),
                                    "checks": len(alone.labels), "standalone": True})
                    gaps = alone.gaps
            if gaps:
                n = len(v.certificate.smtlib)
                for i, body in enumerate(v.certificate.smtlib):
                    name = f"certificate-{_safe(v.obligation)}-{i}.smt2"
                    text = (f"; aprim certificate: mission {report.mission.name} {digest}\n"
                            f"; obligation {v.obligation}, engine script {i + 1} of {n}: "
                            "must be unsat\n" + body)
                    files[name] = text
                    scripts.append({"file": name, "sha256": _sha(text), "checks": 1,
                                    "standalone": False})
            entry.update(kind=v.certificate.kind, notes=list(v.certificate.notes),
                         standalone=not gaps, gaps=list(gaps), scripts=scripts)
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
    checks: int = 0  # check-sat commands of the stand-alone problems
    standalone: int = 0  # scripts that are stand-alone problems (the rest: engine scripts)
    #: obligations resting (in part) on engine scripts: solved too (a sat one still rejects),
    #: but nothing ties an engine script to the mission, so they are not counted as
    #: re-checked evidence (``checks``, each tally's ``unsat``)
    engine_only: tuple[str, ...] = ()

    def exit_code(self) -> int:
        return 0 if self.accepted else 1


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
    assembler = Assembler(mission)
    prelude = "(set-logic ALL)\n" + assembler.rel.prelude()
    jobs: list[Job] = []
    engine: set[str] = set()
    for name, entry in sorted(obligations.items()):
        if not isinstance(entry, dict) or "kind" not in entry:
            continue  # proved without a certificate (well-formed, a witness, nothing to check)
        if entry.get("status") not in (VerdictStatus.PROVED.value, VerdictStatus.REFUTED.value):
            continue
        scripts = entry.get("scripts")
        if not isinstance(scripts, list) or not scripts:
            problems.append(f"{name}: the certificate is empty (no script to re-check)")
            continue
        for item in scripts:
            file = Path(out) / str(item.get("file", "")) if isinstance(item, dict) else Path(out)
            try:
                text = file.read_text()
            except OSError:
                problems.append(f"{name}: script {file.name} is missing")
                continue
            if _sha(text) != item.get("sha256"):
                problems.append(f"{name}: script {file.name} was changed after it was written")
            if want not in text.split("\n", 1)[0]:
                problems.append(f"{name}: script {file.name} does not name this mission")
                continue
            if item.get("standalone") or entry.get("kind") == PROPERTY_KIND:  # never unchecked
                job = _standalone_job(assembler, name, str(entry.get("kind")), want, file.name,
                                      text, mission, problems)
                if job is not None:
                    jobs.append(job)
            else:
                jobs.append(Job(file.name, text, ("the script",), shared=False))
                engine.add(name)
    if not jobs and not problems:
        problems.append("no certificate script to re-check")
    tallies = []
    checks = sum(len(j.labels) for j in jobs if j.shared)
    engine_files = {j.file for j in jobs if not j.shared}
    for solver in solvers:
        if solver == "cvc5":
            from proofs.export.crosscheck import cvc5_available

            if not cvc5_available():
                tallies.append(SolverTally("cvc5", 0,
                                           skipped="the Python package 'cvc5' is not installed"))
                continue
        bad = run_batch(solver, prelude, jobs, timeout)
        failed = tuple((f"{file} ({label})", answer) for file, label, answer in bad)
        alone_failed = sum(file not in engine_files for file, _label, _answer in bad)
        tallies.append(SolverTally(solver, checks - alone_failed, failed))
    for t in tallies:
        problems += [f"{t.solver}: {file} answered {answer}" for file, answer in t.failed]
    return RecheckResult(not problems, tuple(problems), len(jobs), tuple(tallies),
                         time.perf_counter() - t0, checks, sum(j.shared for j in jobs),
                         tuple(sorted(engine)))


def _standalone_job(assembler: Assembler, obligation: str, kind: str, digest: str, file: str,
                    text: str, mission: Mission, problems: list[str]) -> Job | None:
    """The script regenerated from its own claim must be the script: else it was edited
    outside the claim (or is another relation's); the claim itself is judged by the solvers."""
    if kind == PROPERTY_KIND:  # issue 14: a temporal property's claims, same rule
        labels, why = regenerated(mission, obligation, text,
                                  _header(mission, digest, obligation, kind))
        if why:
            problems.append(f"{obligation}: script {file} {why}")
            return None
        rest = text.split(CHECK_MARK, 1)[1]
        parts = split_chunks(rest, CHUNK_MARK, "; check ")
        if sum(len(c.checks) for c in parts) != len(labels):
            parts = ()
        return Job(file, CHECK_MARK + rest, labels, chunks=parts)
    got = read_claims(text)
    if got is None:
        problems.append(f"{obligation}: script {file} has no readable invariant claim")
        return None
    claims, ranks = got
    for row, claim in list(claims.items()) + list(ranks.items()):
        if not claim_is_term(claim) or not mission.has_row(row):
            problems.append(f"{obligation}: script {file}: the claim for row {row} is not "
                            "one SMT-LIB2 term of this mission")
            return None
    again = assembler.script(obligation, claims, _header(mission, digest, obligation, kind),
                             ranks)
    if again is None or again.text != text:
        problems.append(f"{obligation}: script {file} is not this mission's transition "
                        "relation and checks around its claim (edited outside the claim?)")
        return None
    body = text.split(CHECK_MARK, 1)[1]
    chunks = split_chunks(body, CHUNK_MARK, "; check ")
    if sum(len(c.checks) for c in chunks) != len(again.labels):
        chunks = ()
    return Job(file, CHECK_MARK + body, again.labels, chunks=chunks)
