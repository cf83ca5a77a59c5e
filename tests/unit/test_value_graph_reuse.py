"""A refined value graph built from its base graph is the graph a fresh exploration builds.

Budget refinement (issue #20) rebuilds the value graph with more budgets tracked; the rows
whose SCC gains no tracked budget copy their edges from the previous graph instead of being
explored again (``ValueGraph(..., base=...)``). The claim is exact equality, node for node
(ids, counters, edges in order, breadth-first parents, stuck nodes), so every path, trace and
certificate read from it is unchanged. Controls: a base that tracks a budget the new graph
does not, and a base of another mission, are refused; a planted difference (a base built
with a budget more) would show as a mismatch, which is what the comparison can see.
"""

from __future__ import annotations

import gc
import random
import sys
from pathlib import Path

import pytest

from proofs.model.structure import RowGraph
from proofs.model.valuesets import Images, ValueGraph
from spec.gc_pause import gc_paused
from spec.loader import load_mission_text

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "bench"))
from hard_tables import CASES, hard_mission_text  # noqa: E402


def _fields(vg: ValueGraph) -> tuple[object, ...]:
    return (vg.nodes, vg.spent, vg.parent, vg.succ, vg.maybe_stuck, vg.ids, vg.by_row,
            vg.complete)


@pytest.mark.parametrize("case", CASES)
def test_a_graph_built_from_its_base_equals_a_fresh_one(case: str) -> None:
    mission = load_mission_text(hard_mission_text(120, 3, case), "hard.yaml")
    scc_of = RowGraph(mission).scc_of
    images = Images(mission)
    budgets = [r.id for r in mission.rows if r.retries is not None]
    rng = random.Random(case)
    first = sorted(rng.sample(budgets, 2))
    more = sorted(set(first) | set(rng.sample(budgets, 3)))
    free = ValueGraph(mission, images, max_nodes=100_000)
    graphs: list[ValueGraph] = []
    for tracked, base in ((first, free), (more, None)):
        fresh = ValueGraph(mission, images, max_nodes=100_000, tracked=tracked, scc_of=scc_of)
        built = ValueGraph(mission, images, max_nodes=100_000, tracked=tracked,
                           scc_of=scc_of, base=base or graphs[-1])
        assert _fields(built) == _fields(fresh)
        graphs.append(built)
    # control: tracking a budget changes the graph, so the comparison can tell graphs apart
    assert _fields(graphs[0]) != _fields(free)


def test_a_base_that_is_not_a_coarser_graph_of_the_same_mission_is_refused() -> None:
    mission = load_mission_text(hard_mission_text(60, 1, "budget-proved"), "hard.yaml")
    other = load_mission_text(hard_mission_text(60, 2, "budget-proved"), "other.yaml")
    scc_of = RowGraph(mission).scc_of
    images = Images(mission)
    budgets = sorted(r.id for r in mission.rows if r.retries is not None)
    finer = ValueGraph(mission, images, max_nodes=100_000, tracked=budgets[:2], scc_of=scc_of)
    with pytest.raises(ValueError, match="subset"):
        ValueGraph(mission, images, max_nodes=100_000, tracked=budgets[:1], scc_of=scc_of,
                   base=finer)
    foreign = ValueGraph(other, Images(other), max_nodes=100_000)
    with pytest.raises(ValueError, match="same mission"):
        ValueGraph(mission, images, max_nodes=100_000, tracked=budgets[:1], scc_of=scc_of,
                   base=foreign)


def test_gc_paused_restores_the_collector_state() -> None:
    assert gc.isenabled()
    with gc_paused():
        assert not gc.isenabled()
        with gc_paused():
            assert not gc.isenabled()
        assert not gc.isenabled()  # the outer block still runs
    assert gc.isenabled()
    gc.disable()
    try:
        with gc_paused():
            pass
        assert not gc.isenabled()  # the caller's choice is kept
    finally:
        gc.enable()
    with pytest.raises(RuntimeError), gc_paused():
        raise RuntimeError("inside")
    assert gc.isenabled()


def test_replays_sharing_a_prefix_give_the_traces_of_replays_from_scratch() -> None:
    """``ValueChecker.replay`` resumes from the states of the last path followed where the
    two paths agree; each answer must be the one a replay from the initial state gives."""
    from proofs.engines.compositional import ValueChecker
    from proofs.engines.safety import SafetyChecker
    from proofs.model.encoding import Encoding
    from spec.semantics import Semantics

    mission = load_mission_text(hard_mission_text(120, 3, "budget-refuted"), "hard.yaml")
    safety = SafetyChecker(mission, Encoding(mission), RowGraph(mission), Semantics(mission),
                           lambda: None)
    vg = ValueGraph(mission, Images(mission), max_nodes=100_000)
    shared = ValueChecker(safety, vg, max_nodes=100_000)
    fresh = ValueChecker(safety, vg, max_nodes=100_000)
    rng = random.Random(5)
    bad = [i for i, (_row, values) in enumerate(vg.nodes) if values[1] == 3]
    nodes = rng.sample(range(len(vg.nodes)), 40) + bad[:20]
    rng.shuffle(nodes)
    answers = []
    for i in nodes:
        got = shared.replay(i)
        fresh._followed = (None, (), [], [])  # noqa: SLF001 - from the initial state
        fresh._replayed = (None, {})  # noqa: SLF001
        assert got == fresh.replay(i), i
        answers.append(got is None)
    assert any(answers) and not all(answers)  # both kinds were compared
