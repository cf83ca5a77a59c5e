"""Same mission, seed and fault plan → a byte-identical ``trace.jsonl`` (issue 15).

Wall-clock times used to sit inside the digest chain, so two runs of one seed differed in every
digest. The abstract run is checked here; the MuJoCo run in ``tests/sim`` (slow tier).
"""

from __future__ import annotations

from pathlib import Path

import pytest

from aprim.cli import main

BOOK = "book_fetch"


def test_same_seed_same_abstract_trace(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    for out in ("a", "b"):
        assert main(["run", BOOK, "--backend", "abstract", "--seed", "11", "--out", out]) in (0, 1)
    assert main(["run", BOOK, "--backend", "abstract", "--seed", "12", "--out", "c"]) in (0, 1)
    a, b, c = ((tmp_path / d / "trace.jsonl").read_bytes() for d in "abc")
    assert a == b
    assert a != c  # a control: another seed gives another trace
    assert b'"wall"' not in a


def test_old_traces_with_wall_times_are_still_read(tmp_path: Path,
                                                   monkeypatch: pytest.MonkeyPatch) -> None:
    import json

    from planner.trace import _canonical, _digest, read_trace

    monkeypatch.chdir(tmp_path)
    assert main(["run", BOOK, "--backend", "abstract", "--out", "a"]) in (0, 1)
    lines, prev = [], ""
    for line in (tmp_path / "a" / "trace.jsonl").read_text().splitlines():
        rec = json.loads(line)
        rec.pop("digest")
        if rec["record"] == "step":
            rec["wall"] = 0.01
        prev = _digest(prev, _canonical(rec))
        lines.append(json.dumps({**rec, "digest": prev}))
    (tmp_path / "old.jsonl").write_text("\n".join(lines) + "\n")
    assert read_trace(tmp_path / "old.jsonl").steps[0]["wall"] == 0.01
