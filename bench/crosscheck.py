"""Cross-check timings: ``aprim check`` vs SPIN and Storm, ``aprim analyze`` vs Storm.

Missions: the book mission and seeded fetch-segment missions of about 100 and 1,000 rows
(``bench/check_scaling.py``'s generator, seed 7 + size), and the same 1,000-row generator
without cross edges (``1000c``: every cycle inside one segment, so that the explicit-state
tools have a state space they can finish). For each, in one run and each in a fresh child
process with a wall-clock cap (``--cap``, default 600 s):

* ``check``: ``proofs.check(mission)`` (z3 engine, every obligation, certificates re-checked);
* ``spin``: Promela generation + ``spin -a`` + ``gcc`` + both searches (termination
  acceptance cycles, GOAL reachability), end to end; the model keeps only SCC-local budget
  counters (the reduction the z3 engine also uses; without it SPIN's state space is the product
  of every budget and does not finish at 100 rows); pan is compiled ``-O0`` (on these models
  the compile is most of SPIN's time; ``-O2`` takes 4 min on the 1,000-row ``pan.c``) with
  ``-DCOLLAPSE`` and ``-DMEMLIM`` (``--spin-memlim``, 8,000 MB), so a search too large for
  the machine ends "incomplete" rather than swapping;
* ``storm``: PRISM generation + parsing + building the MDP + Pmin/Pmax (stormpy, sparse
  engine, doubles); ``storm-dd``: the same with Storm's symbolic (BDD) engine;
* ``analyze``: ``proofs.analysis.markov.analyze`` with 80/15/5 % rates and durations, vs
  ``storm-dtmc``: the DTMC of the same rates in Storm (sparse, EIGEN sparse LU), with the
  largest difference of the five numbers; ``storm-dtmc-dd``: the DTMC in the symbolic engine.

Run: ``python bench/crosscheck.py [--cap 600] [--sizes 100 1000 1000c] [--tools ...]``.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

RATES = """\
default: {ok: 0.8, fail: 0.15, giveup: 0.05}
durations: {MOVE_TO: 30, SEARCH: 5, APPROACH: 4, PICK_OUT: 6, RELEASE: 3}
"""
TOOLS = ("check", "spin", "storm", "storm-dd", "analyze", "storm-dtmc", "storm-dtmc-dd")


def _mission(size: str, seed: int):  # type: ignore[no-untyped-def]
    from spec.loader import load_mission, load_mission_text
    if size == "0":
        return load_mission(ROOT / "spec/missions/book_fetch.yaml")
    from bench.check_scaling import mission_text
    chain = size.endswith("c")
    n = int(size.rstrip("c"))
    return load_mission_text(mission_text(n, seed + n, cross_edges=not chain), "bench.yaml")


def _values(d: dict[str, float]) -> list[float]:
    return [d["p_goal"], d["p_giveup"], d["p_stuck"], d["runs"], d["time"]]


def one(tool: str, size: str, seed: int, memlim: int) -> dict[str, object]:
    """One measurement (run in a child process). The clock starts after the imports and the
    mission's loading, which every tool shares."""
    from proofs import check
    from proofs.analysis.markov import analyze
    from proofs.analysis.rates import parse_rates
    from proofs.export.crosscheck import spin_check_batch, storm_analysis, storm_verdicts
    mission = _mission(size, seed)
    out: dict[str, object] = {"rows": len(mission.rows)}
    t0 = time.perf_counter()
    if tool == "check":
        report = check(mission)
        out["verdicts"] = " ".join(f"{v.obligation}={v.status.value}"
                                   for v in report.verdicts[1:4])
    elif tool == "spin":
        with tempfile.TemporaryDirectory(dir=ROOT / ".tmp") as d:
            run = spin_check_batch([mission], Path(d), local_budgets=True, optimize="-O0",
                                   timeout=3600, memlim_mb=memlim, collapse=True)
        (v,) = run.verdicts
        out.update(generate=run.generate, compile=run.compile, search=run.search,
                   states=v.states, verdicts=f"reachable={v.reachable} "
                   f"terminates={v.terminates}")
        if v.terminates is None or v.reachable is None:
            out["incomplete"] = f"search incomplete at the {memlim} MB memory limit"
    elif tool in ("storm", "storm-dd"):
        s = storm_verdicts(mission, exact=False, local_budgets=True,
                           engine="dd" if tool == "storm-dd" else "sparse")
        out.update(states=s.states, verdicts=f"reachable={s.reachable} "
                   f"terminates={s.terminates}")
    elif tool == "analyze":
        a = analyze(mission, parse_rates(RATES))
        out.update(states=a.states, values=[a.p_goal, a.p_giveup, a.p_stuck,
                                            a.expected_runs, a.expected_time])
    elif tool in ("storm-dtmc", "storm-dtmc-dd"):
        v2, states = storm_analysis(mission, parse_rates(RATES), exact=False,
                                    local_budgets=True,
                                    engine="dd" if tool.endswith("-dd") else "sparse")
        out.update(states=states, values=_values(v2))
    out["seconds"] = time.perf_counter() - t0
    return out


def _child(tool: str, size: str, seed: int, cap: float, memlim: int) -> dict[str, object]:
    cmd = [sys.executable, __file__, "--one", tool, size, str(seed), str(memlim)]
    t0 = time.perf_counter()
    try:
        proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=cap,
                              check=False)
    except subprocess.TimeoutExpired:
        return {"error": f">{cap:g} (cap)", "wall": time.perf_counter() - t0}
    if proc.returncode != 0:
        tail = (proc.stderr or proc.stdout).strip().splitlines()[-1:]
        return {"error": f"failed: {' '.join(tail)[:160]}", "wall": time.perf_counter() - t0}
    got: dict[str, object] = json.loads(proc.stdout.strip().splitlines()[-1])
    got["wall"] = time.perf_counter() - t0
    return got


def _fmt(r: dict[str, object] | None) -> str:
    if r is None:
        return "-"
    if "error" in r:
        return str(r["error"])
    s = f"{float(r['seconds']):.2f}"  # type: ignore[arg-type]
    return s + " (incomplete)" if "incomplete" in r else s


def _ratio(slow: dict[str, object] | None, fast: dict[str, object] | None) -> str:
    """slow / fast, when both finished; '>x' when only ``fast`` did (a lower bound)."""
    if slow is None or fast is None or "error" in fast:
        return "-"
    f = float(fast["seconds"])  # type: ignore[arg-type]
    if "error" in slow:
        cap = str(slow["error"])
        if cap.startswith(">"):
            return f">{float(cap[1:].split()[0]) / f:.0f}x (capped)"
        return "- (failed)"
    ratio = float(slow["seconds"]) / f  # type: ignore[arg-type]
    return f">{ratio:.1f}x (incomplete)" if "incomplete" in slow else f"{ratio:.1f}x"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--cap", type=float, default=600.0, help="wall cap per measurement, s")
    parser.add_argument("--sizes", nargs="*", default=["100", "1000", "1000c"],
                        help="random mission sizes; 'Nc': without cross edges (the book "
                        "mission always runs)")
    parser.add_argument("--tools", nargs="*", default=list(TOOLS), choices=TOOLS)
    parser.add_argument("--seed", type=int, default=7)
    parser.add_argument("--spin-memlim", type=int, default=8000, metavar="MB")
    parser.add_argument("--one", nargs=4, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.one:
        tool, size, seed, memlim = args.one
        print(json.dumps(one(tool, size, int(seed), int(memlim))))
        return
    (ROOT / ".tmp").mkdir(exist_ok=True)
    print(f"cap {args.cap:g} s per measurement; SPIN -O0 -DCOLLAPSE -DMEMLIM={args.spin_memlim}")
    for size in ["0"] + list(args.sizes):
        r: dict[str, dict[str, object] | None] = dict.fromkeys(TOOLS)
        name = "book_fetch" if size == "0" else f"fetch_{size}"
        for t in args.tools:
            r[t] = _child(t, size, args.seed, args.cap, args.spin_memlim)
        rows = next((x["rows"] for x in r.values() if x and "rows" in x), "?")
        print(f"\n{name} ({rows} rows)")
        for t in args.tools:
            x = r[t]
            assert x is not None
            line = f"  {t:>13}: {_fmt(x):>22} s"
            if "states" in x:
                line += f"  states {x['states']}"
            if t == "spin" and "error" not in x:
                line += (f"  (gen {float(x['generate']):.2f} / spin -a + gcc "  # type: ignore[arg-type]
                         f"{float(x['compile']):.2f} / search {float(x['search']):.2f})")  # type: ignore[arg-type]
            if "verdicts" in x:
                line += f"  {x['verdicts']}"
            print(line, flush=True)
        print(f"  SPIN / check {_ratio(r['spin'], r['check'])}; Storm sparse / check "
              f"{_ratio(r['storm'], r['check'])}; Storm dd / check "
              f"{_ratio(r['storm-dd'], r['check'])}")
        a = r["analyze"]
        for t in ("storm-dtmc", "storm-dtmc-dd"):
            s = r[t]
            if a and s and "values" in a and "values" in s:
                diff = max(abs(p - q) for p, q in zip(a["values"], s["values"]))  # type: ignore[call-overload]
                print(f"  {t} / analyze {_ratio(s, a)} (max diff {diff:.1e})")
            elif s is not None:
                print(f"  {t} / analyze {_ratio(s, a)}")
        sys.stdout.flush()


if __name__ == "__main__":
    main()
