"""Engine certificates share their scripts: each distinct condition once (issue #20).

A table of repeated blocks repeats the same verification conditions row after row; the
certificate keeps each distinct text once. Planted bugs with controls: a value set with one
reachable value removed, in a block repeated everywhere, still makes the re-check fail.
"""

from __future__ import annotations

import sys
from pathlib import Path

from proofs import check
from proofs.evidence.certificates import recheck
from proofs.evidence.value_certificates import CONDITIONS_PER_SCRIPT, ValueCertificates, chunked
from proofs.model.structure import RowGraph
from proofs.model.valuesets import Images, ValueGraph
from proofs.verdict import Certificate
from spec.loader import load_mission_text

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "bench"))
from hard_tables import hard_mission_text  # noqa: E402


def test_chunked_keeps_each_distinct_condition_once_in_order() -> None:
    got = chunked("t", [(5, "a"), (6, "a"), (7, "false"), (9, "b"), (3, "a")])
    assert got == [("t: rows 5..9", ["a", "b"])]
    many = chunked("t", [(k, f"c{k}") for k in range(CONDITIONS_PER_SCRIPT + 1)])
    assert [len(fs) for _, fs in many] == [CONDITIONS_PER_SCRIPT, 1]


def _certs(rows: int) -> tuple[ValueCertificates, dict[int, list[tuple[object, ...]]]]:
    mission = load_mission_text(hard_mission_text(rows, 3, "proved"), "hard.yaml")
    vg = ValueGraph(mission, Images(mission), max_nodes=200_000)
    sets = {r.id: list(vg.values_at(r.id)) for r in mission.rows}
    return ValueCertificates(mission, RowGraph(mission), sets), sets


def test_a_hard_table_certificate_is_a_few_scripts_and_rechecks() -> None:
    mission = load_mission_text(hard_mission_text(99, 3, "proved"), "hard.yaml")
    report = check(mission, validate=False)
    certified = [v for v in report.verdicts[1:] if v.certificate is not None]
    assert {v.obligation for v in certified} >= {"no-stuck", "termination"}
    for v in certified:
        assert 0 < len(v.certificate.smtlib) <= 12, (v.obligation, len(v.certificate.smtlib))
        assert recheck(v.certificate), v.obligation


def test_a_value_removed_from_one_repeated_row_is_caught() -> None:
    certs, sets = _certs(99)
    assert recheck(Certificate("inductive-invariant", certs.inductive()))  # control
    # a row late in the table whose values are those of many other rows (same block shape)
    row = max(r for r, vals in sets.items() if len(vals) > 1)
    broken = dict(sets)
    broken[row] = sets[row][1:]
    bad = ValueCertificates(certs.mission, certs.graph, broken)
    assert not recheck(Certificate("inductive-invariant", bad.inductive()))
