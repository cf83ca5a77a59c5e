"""Checker scaling: z3 engine vs explicit-state engine on seeded random missions.

Missions of about 10, 100, 1,000 and 10,000 rows are built by a seeded generator as chains of
*fetch segments*, the book task's shape repeated: MOVE_TO shelf (self-retry budget), SEARCH
(Fail -> CHANGE, which counts a shared ``shelves_left`` down under a guard and loops back to
the MOVE_TO), APPROACH (budgeted Fail back to SEARCH), PICK_OUT (budgeted Fail back to
APPROACH), MOVE_TO desk (self-retry budget, exhausted -> a recovery MOVE_TO), RELEASE (Fail ->
GIVEUP or, in some segments, a budgeted cross edge back to the previous segment's MOVE_TO
desk, whose RELEASE then comes forward again). In some segments the shelf MOVE_TO's exhausted
budget skips forward to the next segment (a forward cross edge: "leave this book"). The
last segment's RELEASE leads to GOAL. Budgets are 1-3, drawn per row; every mission proves.

Prints, per size: z3 time; explicit time with the counter quotient and without it (the plain
product of all budgets, for comparison), each capped; states each explored; the ratio
explicit (quotiented) / z3; the z3 verdicts. Then the book mission's whole ``check`` wall time
including Python start-up (a fresh interpreter).
Run: ``python bench/check_scaling.py [--cap 60] [--sizes 10 100 1000 10000]``.

``--hard`` measures the hard tables of :mod:`hard_tables` instead (issue #20): per size and
case the z3 verdicts, seconds (certificates re-checked) with ``--cap`` as the whole check's
timeout, the exact (budget-counter) Spacer queries it needed ("fallback queries"), the same
check with budget refinement off as the baseline ("base s", "u" = some obligation UNKNOWN at the
cap) and the ratio base / z3, SPIN and Storm on the same models, each in a child process
killed at ``--tool-cap`` seconds, and per size how long a ``timeout=2`` check on the exact path
takes to return.

``--baseline DIR`` (with ``--hard``) also runs the same ``proofs.check(mission, timeout=cap)``
from another checkout (e.g. main's) in a child process on the same table, one after the other,
and prints its CPU and wall seconds and the ratio of CPU seconds (baseline / this checkout):
on a shared machine the absolute figures move with the load, the ratio much less.
``--no-exact-base`` skips the refinement-off check ("base s") and the exact-path timeout line.
"""

from __future__ import annotations

import argparse
import random
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

from proofs import check  # noqa: E402
from proofs.engines.explicit import check_explicit  # noqa: E402
from spec.loader import load_mission_text  # noqa: E402

SEGMENT = 7

HEADER = """mission: scaling_{n}
vars:
  at:           {{type: enum, values: [base, shelf, desk], init: base, physical: true}}
  holding:      {{type: bool, init: false, physical: true}}
  near:         {{type: bool, init: false, physical: true}}
  located:      {{type: bool, init: false}}
  shelves_left: {{type: int, min: 0, max: 3, init: 3}}
goal: not holding
invariants:
  not_near_and_holding: not (near and holding)
rows:
"""


def mission_text(rows: int, seed: int, *, cross_edges: bool = True) -> str:
    """A mission of about ``rows`` rows (see the module docstring). ``cross_edges=False``
    leaves out the forward skips and the backward RELEASE edges, so that every cycle stays
    inside one segment (budgets drawn from the same seed)."""
    rng = random.Random(seed)
    segments = max(1, (rows - 4) // SEGMENT)
    goal, giveup = 1, 2
    lines = [HEADER.format(n=rows), "  - {id: 0, primitive: START, ok: 10}",
             f"  - {{id: {goal}, primitive: GOAL}}", f"  - {{id: {giveup}, primitive: GIVEUP}}",
             "  - {id: 3, primitive: MOVE_TO, param: BASE, post: at == base and not near, "
             f"ok: {giveup}, fail: {giveup}}}"]

    def budget() -> int:
        return rng.randint(1, 3)

    for k in range(segments):
        b = 10 + SEGMENT * k
        move, search, change, approach, pick, carry, release = range(b, b + SEGMENT)
        nxt = goal if k == segments - 1 else b + SEGMENT
        back = ""
        skip = ""
        if k < segments - 1 and rng.random() < 0.15 and cross_edges:
            skip = f", exhausted: {b + SEGMENT}"  # forward cross edge to the next segment
        if k > 0 and rng.random() < 0.2 and cross_edges:
            back = f", retries: {budget()}"  # cross edge: carry it again from the last desk
            release_fail = b - SEGMENT + 5
        else:
            release_fail = giveup
        lines += [
            f"  - {{id: {move}, primitive: MOVE_TO, param: SHELF_{k}, pre: not holding, "
            f"post: at == shelf and not located and not near, ok: {search}, fail: {move}, "
            f"retries: {budget()}{skip}}}",
            f"  - {{id: {search}, primitive: SEARCH, param: BOOK_{k}, "
            f"pre: at == shelf and not holding, post: located, ok: {approach}, fail: {change}}}",
            f"  - {{id: {change}, primitive: CHANGE, param: SHELF, ok_if: shelves_left > 0, "
            f"post: shelves_left == old(shelves_left) - 1, ok: {move}, fail: 3}}",
            f"  - {{id: {approach}, primitive: APPROACH, "
            f"pre: at == shelf and located and not holding, post: near, ok: {pick}, "
            f"fail: {search}, retries: {budget()}}}",
            f"  - {{id: {pick}, primitive: PICK_OUT, pre: near and not holding, "
            f"post: holding and not near, ok: {carry}, fail: {approach}, retries: {budget()}}}",
            f"  - {{id: {carry}, primitive: MOVE_TO, param: DESK, pre: holding, "
            f"post: at == desk, ok: {release}, fail: {carry}, retries: {budget()}, "
            f"exhausted: 3}}",
            f"  - {{id: {release}, primitive: RELEASE, pre: holding and at == desk, "
            f"post: not holding, ok: {nxt}, fail: {release_fail}{back}}}",
        ]
    return "\n".join(lines) + "\n"


def _explicit(mission_text_: str, cap: float, quotient: bool) -> tuple[float | None, int]:
    mission = load_mission_text(mission_text_, "bench.yaml")
    t0 = time.perf_counter()
    res = check_explicit(mission, timeout=cap, quotient=quotient)
    seconds = time.perf_counter() - t0
    return (seconds if res.complete else None), res.states


def _cell(seconds: float | None, cap: float) -> str:
    return f">{cap:g}" if seconds is None else f"{seconds:.2f}"


def _tool(which: str, text: str, queue: Any) -> None:
    import tempfile

    from proofs.export.crosscheck import spin_check, storm_verdicts

    mission = load_mission_text(text, "bench.yaml")
    if which == "storm":
        v = storm_verdicts(mission, local_budgets=True)
        queue.put(f"reach={v.reachable} term={v.terminates}")
    else:
        with tempfile.TemporaryDirectory() as d:
            s = spin_check(mission, Path(d), local_budgets=True, memlim_mb=1024)
            queue.put(f"reach={s.reachable} term={s.terminates}")


def _capped(which: str, text: str, cap: float) -> str:
    import multiprocessing

    ctx = multiprocessing.get_context("fork")
    queue = ctx.Queue()
    t0 = time.perf_counter()
    proc = ctx.Process(target=_tool, args=(which, text, queue))
    proc.start()
    proc.join(cap)
    if proc.is_alive():
        proc.kill()
        proc.join()
        return f">{cap:g}s"
    got = queue.get() if not queue.empty() else f"failed (exit {proc.exitcode})"
    return f"{time.perf_counter() - t0:.2f}s {got}"


_BASELINE = """
import sys, time
sys.path[:0] = [{root!r}, {bench!r}]
from hard_tables import hard_mission_text
from spec.loader import load_mission_text
from proofs import check
m = load_mission_text(hard_mission_text({size}, {seed}, {case!r}), "bench.yaml")
t0, c0 = time.perf_counter(), time.process_time()
z = check(m, timeout={cap})
print(time.perf_counter() - t0, time.process_time() - c0,
      " ".join(f"{{v.obligation}}={{v.status.value}}" for v in z.verdicts[1:]))
"""


def _baseline(root: Path, size: int, seed: int, case: str, cap: float
              ) -> tuple[float, float, str] | None:
    """The same check from the checkout at ``root`` (a child process run from there):
    wall s, CPU s, verdicts; None when it failed."""
    code = _BASELINE.format(root=str(root), bench=str(root / "bench"), size=size, seed=seed,
                            case=case, cap=cap)
    got = subprocess.run([sys.executable, "-c", code], cwd=root, capture_output=True,
                         text=True, check=False)
    if got.returncode != 0:
        print(got.stderr[-2000:], file=sys.stderr)
        return None
    wall, cpu, verdicts = got.stdout.strip().split(" ", 2)
    return float(wall), float(cpu), verdicts


def hard(sizes: list[int], cap: float, tool_cap: float, seed: int,
         cases: list[str] | None = None, baseline: Path | None = None,
         exact_base: bool = True) -> None:
    from hard_tables import CASES, hard_mission_text

    import proofs.engines.safety as safety

    calls = [0]
    exact = safety.SafetyChecker.check_exact
    plain = safety.SafetyChecker.check

    def counted_exact(self: Any, *a: Any, **k: Any) -> Any:
        calls[0] += 1
        return exact(self, *a, **k)

    def counted(self: Any, *a: Any, **k: Any) -> Any:
        res = plain(self, *a, **k)
        if res.system is not None and res.system.exact or res.holds is False:
            calls[0] += 1
        return res
    import proofs.engines.termination as termination

    tiered = termination.TerminationChecker.query

    def counted_tier(self: Any, rows: Any, edges: Any, tier: int) -> Any:
        calls[0] += tier == 3
        return tiered(self, rows, edges, tier)
    termination.TerminationChecker.query = counted_tier  # type: ignore[method-assign]
    safety.SafetyChecker.check_exact = counted_exact  # type: ignore[method-assign]
    safety.SafetyChecker.check = counted  # type: ignore[method-assign]
    import proofs.engines.refinement as refinement

    rounds = refinement.MAX_ROUNDS
    print(f"z3: proofs.check, whole-check timeout {cap:g} s, certificates re-checked; "
          f"SPIN/Storm capped at {tool_cap:g} s (local budgets); base s: the same check with "
          "budget refinement off (the whole-prefix exact query before it), same cap; "
          "ratio = base / z3")
    print("cpu s: the z3 check's process CPU seconds (on a shared, loaded machine wall "
          "seconds wait for a core; CPU is what the check itself costs)")
    print(f"{'rows':>6} {'case':<15} {'z3 s':>7} {'cpu s':>6} {'exact q':>7} {'base s':>7} "
          f"{'ratio':>7}  {'z3 verdicts':<60} {'SPIN':<28} Storm")
    for size in sizes:
        for case in cases or CASES:
            text = hard_mission_text(size, seed, case)
            mission = load_mission_text(text, "bench.yaml")
            calls[0] = 0
            t0, c0 = time.perf_counter(), time.process_time()
            z = check(mission, timeout=cap)
            seconds, cpu = time.perf_counter() - t0, time.process_time() - c0
            verdicts = " ".join(f"{v.obligation}={v.status.value}" for v in z.verdicts[1:])
            exact_q = calls[0]
            base_cell, ratio = "-", "-"
            if exact_base:
                refinement.MAX_ROUNDS = 0
                t0 = time.perf_counter()
                b = check(mission, timeout=cap)
                base = time.perf_counter() - t0
                refinement.MAX_ROUNDS = rounds
                base_cell = f"{base:.2f}" + ("u" if b.exit_code() == 3 else "")
                ratio = f"{base / seconds:.1f}x"
            spin = _capped("spin", text, tool_cap) if tool_cap > 0 else "-"
            storm = _capped("storm", text, tool_cap) if tool_cap > 0 else "-"
            print(f"{len(mission.rows):>6} {case:<15} {seconds:>7.2f} {cpu:>6.2f} {exact_q:>7} "
                  f"{base_cell:>7} {ratio:>7}  "
                  f"{verdicts:<60} {spin:<28} {storm}", flush=True)
            if baseline is not None:
                got = _baseline(baseline, size, seed, case, cap)
                if got is None:
                    print(f"{'':>6} baseline {baseline}: failed", flush=True)
                else:
                    same = "same verdicts" if got[2] == verdicts else f"VERDICTS {got[2]}"
                    print(f"{'':>6} baseline {baseline}: wall {got[0]:.2f} s, cpu "
                          f"{got[1]:.2f} s; cpu ratio baseline / this = {got[1] / cpu:.2f}x; "
                          f"{same}", flush=True)
        if not exact_base:
            continue
        # the whole-check timeout on the old exact path (refinement off): how far past it?
        mission = load_mission_text(hard_mission_text(size, seed, "budget-refuted"), "b.yaml")
        refinement.MAX_ROUNDS = 0
        t0 = time.perf_counter()
        b = check(mission, timeout=2.0)
        refinement.MAX_ROUNDS = rounds
        print(f"{len(mission.rows):>6} timeout 2 s on the exact path: returned after "
              f"{time.perf_counter() - t0:.2f} s, exit {b.exit_code()}", flush=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--hard", action="store_true", help="the hard tables (issue #20)")
    parser.add_argument("--tool-cap", type=float, default=60.0,
                        help="--hard: seconds for SPIN and for Storm per model (0: skip)")
    parser.add_argument("--cap", type=float, default=60.0, help="explicit engine cap, s")
    parser.add_argument("--sizes", type=int, nargs="*", default=[10, 100, 1000, 10000])
    parser.add_argument("--seed", type=int, default=7)
    parser.add_argument("--cases", nargs="*", default=None,
                        help="--hard: only these cases (default: all five)")
    parser.add_argument("--baseline", type=Path, default=None, metavar="DIR",
                        help="--hard: also run the same checks from the checkout DIR")
    parser.add_argument("--no-exact-base", action="store_true",
                        help="--hard: skip the refinement-off check (base s)")
    args = parser.parse_args()
    if args.hard:
        hard(args.sizes, args.cap, args.tool_cap, args.seed, args.cases,
             args.baseline.resolve() if args.baseline else None, not args.no_exact_base)
        return
    print("z3 s: proofs.check with the z3 engine, certificates re-checked by a fresh z3 solver;"
          " (search s: the same without the re-check)")
    print(f"{'rows':>6} {'z3 s':>7} {'search s':>8} {'expl q s':>9} {'states q':>9} {'expl s':>7} "
          f"{'states':>9} {'q/z3':>7}  z3 verdicts")
    for size in args.sizes:
        text = mission_text(size, args.seed + size)
        mission = load_mission_text(text, "bench.yaml")
        t0 = time.perf_counter()
        check(mission, validate=False)
        search_seconds = time.perf_counter() - t0
        t0 = time.perf_counter()
        z = check(mission)
        z3_seconds = time.perf_counter() - t0
        verdicts = " ".join(f"{v.obligation}={v.status.value}" for v in z.verdicts[1:])
        q_seconds, q_states = _explicit(text, args.cap, True)
        p_seconds, p_states = _explicit(text, args.cap, False)
        ratio = (f">{args.cap / z3_seconds:.1f}x" if q_seconds is None
                 else f"{q_seconds / z3_seconds:.1f}x")
        print(f"{len(mission.rows):>6} {z3_seconds:>7.2f} {search_seconds:>8.2f} {_cell(q_seconds, args.cap):>9} "
              f"{q_states:>9} {_cell(p_seconds, args.cap):>7} {p_states:>9} {ratio:>7}  "
              f"{verdicts}", flush=True)
    code = ("import proofs, spec.loader; r = proofs.check(spec.loader.load_mission("
            "'spec/missions/book_fetch.yaml')); raise SystemExit(r.exit_code())")
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-c", code], cwd=ROOT, check=False)
    wall = time.perf_counter() - t0
    print(f"book_fetch whole check (fresh interpreter, z3 engine): {wall:.2f} s wall, "
          f"exit code {proc.returncode}")


if __name__ == "__main__":
    main()
