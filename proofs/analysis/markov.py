"""Probabilistic mission analysis: the mission as an absorbing Markov chain, solved exactly.

``analyze(mission, rates)`` enumerates the reachable states of :mod:`spec.semantics` and
builds the discrete-time Markov chain the rates define:

* **Outcomes.** At a state, the world draws one of the *possible* outcomes (those the
  semantics allows there) with probability proportional to the row's rates
  (:meth:`proofs.analysis.rates.Rates.weights`): rates of impossible outcomes are dropped and the rest
  renormalised, as a campaign's fault plan draws them. A decision row without rates picks
  uniformly among its possible outcomes (its guards usually leave exactly one). If every
  possible outcome has rate 0 the row is also resolved uniformly and a warning says so.
* **New values.** When an outcome can leave several variable vectors (a ``post`` that does not
  fix every variable it mentions), each is taken with equal probability: the analysis
  resolves the world's nondeterminism uniformly, it does not optimise over it.
* **Absorbing states.** GOAL and GIVEUP rows, and *stuck* states (precondition false, no
  outcome possible, an outcome without successor): a run stops there (the executor's monitor
  halts on a violated precondition). ``p_goal + p_giveup + p_stuck + p_forever = 1``.

Expected values are rewards accumulated until absorption: ``expected_runs`` counts every
primitive run (decision rows included), ``expected_time`` adds each row's duration (decision
rows default to 0 s; None when an action row has no duration). Both are ``inf`` when a run
may go on forever with positive probability (``p_forever > 0``), as in Storm.
Linear systems are solved with a sparse LU factorisation (scipy), restricted first by graph
search to the states that can reach absorption, so the matrices are never singular.

The worst case ignores the rates: over every pattern of outcomes and new values the semantics
allows, ``longest_run`` is the largest number of primitive runs before GOAL, GIVEUP or a stuck
state (``inf`` if some run can cycle forever) and ``longest_time`` its duration analogue;
``shortest_goal_run`` is the nominal plan's length.

Budget counters of rows outside the current row's strongly connected component of the row
graph are kept at 0 (see :mod:`proofs.export.guarded_commands`): an exact reduction, which the tests
check against the unreduced chain and against Storm on the exported PRISM model.
"""

from __future__ import annotations

import json
import math
import time
from collections import deque
from dataclasses import dataclass

import numpy as np
from scipy.sparse import csc_matrix, csr_matrix, identity
from scipy.sparse.linalg import splu

from proofs.analysis.rates import Rates
from proofs.export.guarded_commands import row_components
from spec.errors import MissionError
from spec.model import Mission, Outcome, RowKind
from spec.semantics import Semantics, State

__all__ = ["DEFAULT_MAX_STATES", "Analysis", "StateSpaceTooLarge", "analyze"]

DEFAULT_MAX_STATES = 2_000_000


class StateSpaceTooLarge(MissionError):
    """The reachable state space exceeds the analysis' state cap."""


@dataclass(frozen=True, slots=True)
class Analysis:
    """What :func:`analyze` found (see the module docstring for each number's meaning)."""

    mission: str
    states: int
    p_goal: float
    p_giveup: float
    p_stuck: float
    p_forever: float
    expected_runs: float
    expected_time: float | None
    longest_run: float
    longest_time: float | None
    shortest_goal_run: int | None
    missing_durations: tuple[int, ...] = ()
    warnings: tuple[str, ...] = ()
    seconds: float = 0.0

    def to_json(self) -> str:
        """JSON object; infinite values are the string ``"inf"``."""
        def num(x: float | None) -> float | str | None:
            if x is not None and math.isnan(x):
                return None  # NaN is not JSON
            return "inf" if x is not None and math.isinf(x) else x
        return json.dumps({
            "mission": self.mission, "states": self.states,
            "p_goal": self.p_goal, "p_giveup": self.p_giveup, "p_stuck": self.p_stuck,
            "p_forever": self.p_forever,
            "expected_runs": num(self.expected_runs), "expected_time": num(self.expected_time),
            "longest_run": num(self.longest_run), "longest_time": num(self.longest_time),
            "shortest_goal_run": self.shortest_goal_run,
            "missing_durations": list(self.missing_durations),
            "warnings": list(self.warnings), "seconds": round(self.seconds, 6),
        }, indent=2)

    def summary_text(self) -> str:
        def fmt(x: float | None, unit: str = "") -> str:
            if x is None:
                return "n/a (no duration for rows " + ", ".join(
                    map(str, self.missing_durations)) + ")"
            return "unbounded" if math.isinf(x) else f"{x:.6g}{unit}"
        lines = [
            f"{self.mission}: {self.states} states",
            f"  P(GOAL)   = {self.p_goal:.9f}",
            f"  P(GIVEUP) = {self.p_giveup:.9f}",
        ]
        if self.p_stuck > 0:
            lines.append(f"  P(stuck)  = {self.p_stuck:.9f}")
        if self.p_forever > 0:
            lines.append(f"  P(runs forever) = {self.p_forever:.9f}")
        goal = "unreachable" if self.shortest_goal_run is None else str(self.shortest_goal_run)
        lines += [
            f"  expected primitive runs = {fmt(self.expected_runs)}",
            f"  expected time           = {fmt(self.expected_time, ' s')}",
            f"  worst case (adversarial outcomes): longest run {fmt(self.longest_run)}, "
            f"longest time {fmt(self.longest_time, ' s')}",
            f"  shortest run to GOAL = {goal}",
        ]
        lines += [f"  warning: {w}" for w in self.warnings]
        return "\n".join(lines)


class _Chain:
    """The reachable states with probabilities (DTMC) and all semantic edges (worst case)."""

    def __init__(self, mission: Mission, rates: Rates, reduce: bool, max_states: int) -> None:
        self.sem = Semantics(mission)
        self.mission = mission
        comp = row_components(mission)
        sem = self.sem
        # per row, the indices of the budget counters of its own SCC (the others stay 0)
        keep = {r.id: tuple(i for i, b in enumerate(sem.budgeted) if comp[b] == comp[r.id])
                for r in mission.rows}
        n_counters = len(sem.budgeted)
        self.states: list[State] = []
        self.ids: dict[State, int] = {}
        self.kind: list[str] = []  # transient | goal | giveup | stuck
        src: list[int] = []
        dst: list[int] = []
        prob: list[float] = []
        self.edges: list[list[int]] = []  # every semantic edge (worst case)
        self.uniform_rows: set[int] = set()

        def norm(s: State) -> State:
            if not reduce:
                return s
            spent, k = s.spent, keep[s.row]
            kept = sum(spent[i] for i in k)
            if sum(spent) == kept:  # counters are >= 0: none outside the SCC is spent
                return s
            zeroed = [0] * n_counters
            for i in k:
                zeroed[i] = spent[i]
            return State(s.row, s.values, tuple(zeroed))

        def add(s: State) -> int:
            got = self.ids.get(s)
            if got is not None:
                return got
            if len(self.states) >= max_states:
                raise StateSpaceTooLarge(f"{mission.name}: more than {max_states} reachable "
                                         "states")
            self.ids[s] = len(self.states)
            self.states.append(s)
            self.edges.append([])
            todo.append(s)
            return self.ids[s]

        todo: deque[State] = deque()
        add(norm(sem.initial()))
        weights = {r.id: rates.weights(r) for r in mission.rows if not r.terminal}
        while todo:
            s = todo.popleft()
            i = self.ids[s]
            row = mission.row(s.row)
            if row.kind is RowKind.GOAL or row.kind is RowKind.GIVEUP:
                self.kind.append(row.kind.value)
                continue
            if sem.stuck(s) is not None:
                self.kind.append("stuck")
                continue
            self.kind.append("transient")
            by_outcome: dict[Outcome, list[int]] = {}
            for step in sem.steps(s):
                by_outcome.setdefault(step.outcome, []).append(add(norm(step.target)))
            w = dict(zip(Outcome, weights[row.id]))
            total = sum(w[o] for o in by_outcome)
            if total <= 0:
                self.uniform_rows.add(row.id)
            for o, targets in by_outcome.items():
                p = (w[o] / total) if total > 0 else 1.0 / len(by_outcome)
                for j in targets:
                    self.edges[i].append(j)
                    if p > 0:
                        src.append(i)
                        dst.append(j)
                        prob.append(p / len(targets))
        n = len(self.states)
        self.P = csr_matrix((prob, (src, dst)), shape=(n, n))

    # ---------------------------------------------------------------- graph helpers

    def backward_reach(self, targets: np.ndarray) -> np.ndarray:
        """States with a positive-probability path into ``targets`` (a boolean mask)."""
        pt = self.P.T.tocsr()
        seen = targets.copy()
        stack = [int(j) for j in np.flatnonzero(targets)]
        while stack:
            j = stack.pop()
            for i in pt.indices[pt.indptr[j]:pt.indptr[j + 1]]:
                if not seen[i]:
                    seen[i] = True
                    stack.append(int(i))
        return seen


def _solve(P: csr_matrix, rows: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """x on ``rows`` with x = P[rows, rows] x + rhs (the system is non-singular here)."""
    if not rows.any():
        return np.zeros((0,) + rhs.shape[1:])
    q = P[rows][:, rows]
    a = csc_matrix(identity(q.shape[0], format="csc") - q)
    lu = splu(a)
    return np.asarray(lu.solve(np.asarray(rhs, dtype=float)))


def _longest(chain: _Chain, weight: list[float]) -> float:
    """Largest total weight of a path from the initial state to an absorbing state."""
    n = len(chain.states)
    transient = [k == "transient" for k in chain.kind]
    # iterative DFS: colour 1 = on the stack (a cycle back to it = unbounded), 2 = done
    colour = [0] * n
    best = [0.0] * n
    stack: list[tuple[int, int]] = [(0, 0)]
    colour[0] = 1
    while stack:
        i, k = stack.pop()
        kids = chain.edges[i] if transient[i] else []
        if k < len(kids):
            stack.append((i, k + 1))
            j = kids[k]
            if colour[j] == 1:
                return math.inf
            if colour[j] == 0:
                colour[j] = 1
                stack.append((j, 0))
            continue
        colour[i] = 2
        if transient[i]:
            best[i] = weight[i] + max(best[j] for j in kids)
    return best[0]


def _shortest_goal(chain: _Chain) -> int | None:
    dist = {0: 0}
    todo = deque([0])
    while todo:
        i = todo.popleft()
        if chain.kind[i] == "goal":
            return dist[i]
        if chain.kind[i] != "transient":
            continue
        for j in chain.edges[i]:
            if j not in dist:
                dist[j] = dist[i] + 1
                todo.append(j)
    return None


def analyze(mission: Mission, rates: Rates | None = None, *, reduce: bool = True,
            max_states: int = DEFAULT_MAX_STATES) -> Analysis:
    """The absorbing Markov chain analysis of ``mission`` (see the module docstring).

    ``rates`` adds to (and overrides) the mission's own rates and durations; ``reduce=False``
    keeps every budget counter (for testing the reduction).

    Raises:
        SpecError: an action row has no rates, or ``rates`` names an unknown row/primitive.
        StateSpaceTooLarge: more than ``max_states`` reachable states.
    """
    t0 = time.perf_counter()
    rates = rates if rates is not None else Rates()
    rates.validate(mission)
    chain = _Chain(mission, rates, reduce, max_states)
    n = len(chain.states)
    kind = np.array(chain.kind)
    transient = kind == "transient"
    absorbing = ~transient
    can_absorb = chain.backward_reach(absorbing) & transient
    cols = np.stack([kind == "goal", kind == "giveup", kind == "stuck"], axis=1).astype(float)
    rhs = chain.P[can_absorb] @ cols
    probs = np.zeros((n, 3))
    probs[can_absorb] = _solve(chain.P, can_absorb, rhs)
    probs[absorbing] = cols[absorbing]
    p_goal, p_giveup, p_stuck = (float(x) for x in probs[0])
    p_forever = max(0.0, 1.0 - p_goal - p_giveup - p_stuck)
    # expected rewards: finite only where the never-absorbing states cannot be reached
    doomed = transient & ~can_absorb
    finite = transient & ~chain.backward_reach(doomed)
    durations: list[float] = []
    missing: list[int] = []
    for r in mission.rows:
        if not r.terminal and r.kind is RowKind.ACTION and rates.duration(r) is None:
            missing.append(r.id)

    def duration(row_id: int) -> float:
        d = rates.duration(mission.row(row_id))
        return 0.0 if d is None else d
    durations = [duration(s.row) if k == "transient" else 0.0
                 for s, k in zip(chain.states, chain.kind)]
    if transient[0] and not finite[0]:
        runs, seconds = math.inf, math.inf
    elif not transient[0]:
        runs, seconds = 0.0, 0.0
    else:
        ones = np.ones(int(finite.sum()))
        sol = _solve(chain.P, finite, np.stack([ones, np.array(durations)[finite]], axis=1))
        pos = int(np.flatnonzero(finite).tolist().index(0))
        runs, seconds = float(sol[pos, 0]), float(sol[pos, 1])
    longest = _longest(chain, [1.0] * n)
    longest_time = _longest(chain, durations)
    reached = {s.row for s in chain.states}
    missing_reached = tuple(m for m in missing if m in reached)
    warnings = tuple(
        f"row {rid} {mission.row(rid).label}: every possible outcome has rate 0 somewhere; "
        "resolved uniformly there" for rid in sorted(chain.uniform_rows))
    return Analysis(
        mission=mission.name, states=n, p_goal=p_goal, p_giveup=p_giveup, p_stuck=p_stuck,
        p_forever=p_forever, expected_runs=runs,
        expected_time=None if missing_reached else seconds,
        longest_run=longest, longest_time=None if missing_reached else longest_time,
        shortest_goal_run=_shortest_goal(chain), missing_durations=missing_reached,
        warnings=warnings, seconds=time.perf_counter() - t0)
