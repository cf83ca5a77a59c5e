"""The summary of a simulated campaign: outcomes, GOAL rate with its interval, restore errors,
calibration (observed GOAL rate next to the table's prediction from the observed outcome
rates), and every failure shrunk to its minimal fault list with the command that replays it."""

from __future__ import annotations

import json
from collections import Counter
from dataclasses import dataclass
from typing import Any

from campaigns.calibration import ObservedRates
from campaigns.summary import wilson
from campaigns.world_campaign import ShrunkRun, WorldRun

__all__ = ["WorldCampaignResult"]


@dataclass(frozen=True, slots=True)
class WorldCampaignResult:
    mission: str
    backend: str
    runs: tuple[WorldRun, ...]
    seed: int
    workers: int
    engine: str
    seconds: float
    rates: ObservedRates
    predicted_goal: float | None
    shrunk: tuple[ShrunkRun, ...]
    replay_hint: str = ""    # command prefix: append "--run-index I --keep-faults ..."
    requested: int = 0       # runs asked for (``runs`` holds those that finished)
    lost: tuple[int, ...] = ()   # run indices whose worker died twice (exit code 1)
    partial: bool = False    # interrupted (Ctrl-C): exit code 130
    #: the fault ranges the runs were drawn from (``sim.campaign_ranges_file``'s JSON) and the
    #: ``--faults`` file they were read from (None: the built-in ranges)
    fault_ranges: dict[str, Any] | None = None
    fault_ranges_file: str | None = None

    @property
    def n(self) -> int:
        return len(self.runs)

    def count(self, status: str) -> int:
        return sum(1 for r in self.runs if r.status == status)

    @property
    def goal_rate(self) -> float:
        return self.count("goal") / self.n if self.n else 0.0

    @property
    def goal_interval(self) -> tuple[float, float]:
        return wilson(self.count("goal"), self.n)

    @property
    def possible(self) -> tuple[WorldRun, ...]:
        """The runs where GOAL was possible (:attr:`WorldRun.goal_possible`)."""
        return tuple(r for r in self.runs if r.goal_possible)

    def possible_goal_rate(self) -> tuple[int, int, float, float]:
        """GOAL count, run count and the 95 % interval over :attr:`possible`."""
        runs = self.possible
        k = sum(1 for r in runs if r.status == "goal")
        lo, hi = wilson(k, len(runs))
        return k, len(runs), lo, hi

    @property
    def dropped(self) -> tuple[WorldRun, ...]:
        """Runs that ended with a book on no support (on the floor)."""
        return tuple(r for r in self.runs if r.dropped)

    @property
    def failures(self) -> tuple[WorldRun, ...]:
        return tuple(r for r in self.runs if not r.clean)

    @property
    def violations(self) -> int:
        return sum(1 for r in self.runs if r.status not in ("goal", "giveup") or not r.conformant)

    @property
    def fails(self) -> list[dict[str, Any]]:
        return [x for r in self.runs for x in r.restores]

    def max_restore(self) -> dict[str, float]:
        f = self.fails
        keys = ("base_error_m", "yaw_error_deg", "arm_error_deg", "lift_error_m",
                "finger_error_rad")
        return {k: max((float(x[k]) for x in f), default=0.0) for k in keys}

    def peak_dynamics(self) -> tuple[float, float, float]:
        """The fastest lift and the largest base accelerations (without / with a payload)
        over every run (MuJoCo's true velocities, ``sim.dynamics``)."""
        return (max((r.dynamics[0] for r in self.runs), default=0.0),
                max((r.dynamics[1] for r in self.runs), default=0.0),
                max((r.dynamics[2] for r in self.runs), default=0.0))

    def exit_code(self) -> int:
        if self.partial:
            return 130
        return 0 if not self.failures and not self.lost else 1

    def command(self, s: ShrunkRun) -> str:
        keep = ",".join(str(k) for k in s.keep) or "none"
        return f"{self.replay_hint} --run-index {s.run.index} --keep-faults {keep}"

    def to_dict(self) -> dict[str, Any]:
        lo, hi = self.goal_interval
        return {
            "mission": self.mission, "backend": self.backend, "runs": self.n,
            "seed": self.seed, "workers": self.workers, "engine": self.engine,
            "outcomes": dict(Counter(r.status for r in self.runs)),
            "goal_rate": self.goal_rate, "goal_rate_95": [lo, hi],
            "predicted_goal_rate": self.predicted_goal,
            "goal_possible": dict(zip(("goal", "runs", "lo", "hi"), self.possible_goal_rate())),
            "dropped_books": sum(len(r.dropped) for r in self.runs),
            "violations": self.violations, "failures": len(self.failures),
            "not_delivered": sum(1 for r in self.runs if r.status == "goal" and not r.delivered),
            "self_collision_runs": sum(1 for r in self.runs if r.self_contacts),
            "peak_dynamics": dict(zip(("lift_speed", "base_accel", "base_accel_loaded"),
                                      self.peak_dynamics())),
            "fails_measured": len(self.fails),
            "fails_restored": sum(1 for x in self.fails if x.get("restored")),
            "max_restore_error": self.max_restore(),
            "rates": [{"primitive": p, "runs": n, "ok": a, "fail": b, "giveup": c}
                      for p, n, a, b, c in self.rates.table()],
            "sim_seconds": sum(r.sim_seconds for r in self.runs),
            "seconds": self.seconds,
            "requested": self.requested or self.n, "lost": list(self.lost),
            "partial": self.partial,
            "fault_ranges_file": self.fault_ranges_file, "fault_ranges": self.fault_ranges,
            "shrunk": [{"signature": list(s.signature), "run": s.run.index, "seed": s.run.seed,
                        "keep": list(s.keep), "faults": [s.run.faults[k] for k in s.keep],
                        "reason": s.run.reason, "tests": s.tests, "command": self.command(s)}
                       for s in self.shrunk],
            "run_list": [{"index": r.index, "seed": r.seed, "status": r.status,
                          "world": r.world, "steps": r.steps, "sim_seconds": r.sim_seconds,
                          "delivered": r.delivered, "conformant": r.conformant,
                          "goal_possible": r.goal_possible, "dropped": list(r.dropped),
                          "target_searches": list(r.target_searches),
                          "forced": [{"run": k, "outcome": o, "at": t} for k, o, t in r.forced],
                          "self_contacts": r.self_contacts,
                          "faults": list(r.faults), "reason": r.reason} for r in self.runs],
        }

    def _possible_line(self) -> str:
        k, n, lo, hi = self.possible_goal_rate()
        gone = [r for r in self.runs if not r.goal_possible]
        other = [r.index for r in self.possible if r.status != "goal"]
        rate = f"{k / n:.3f} (95% CI {lo:.3f}..{hi:.3f})" if n else "n/a"
        return (f"GOAL rate where GOAL was possible (target not vanished, no forced Give up, "
                f"no forced Fail of the target shelf's SEARCH): {rate}, {k} of {n} runs; "
                f"runs that could only give up {len(gone)}"
                + ("" if not other else
                   "; not GOAL although possible: runs " + ", ".join(map(str, other))))

    def _ranges_line(self) -> list[str]:
        """The ``--faults`` file's ranges (none without one: the built-in ranges)."""
        r = self.fault_ranges
        if self.fault_ranges_file is None or r is None:
            return []
        gap = "on" if r["appearance"] is not None else "off"
        forced = (f"forced 0..{r['max_forced']} (Give up {r['forced_giveup']:g})"
                  if r["max_forced"] else "forced none")  # a Give up share of no forced outcome says nothing
        return [f"fault ranges from {self.fault_ranges_file}: slip {r['slip'][0]:g}.."
                f"{r['slip'][1]:g}, obstacle {r['obstacle']:g}, absent {r['absent']:g}, "
                f"moved {r['moved']:g}, {forced}, horizon {r['horizon']:g} s, appearance gap {gap}"]

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), indent=2)

    def summary_text(self) -> str:
        lo, hi = self.goal_interval
        mr = self.max_restore()
        sim = sum(r.sim_seconds for r in self.runs)
        lines = [f"PARTIAL (interrupted): {self.n} of {self.requested} runs finished; the "
                 "figures below are of those runs only"] if self.partial else []
        if self.lost:
            lines.append(f"LOST runs {', '.join(map(str, self.lost))}: their worker process "
                         "died twice; they are not counted below")
        lines += [
            f"campaign {self.mission} on {self.backend}: {self.n} runs, seed {self.seed}, "
            f"{self.workers} worker(s), engine {self.engine}",
            *self._ranges_line(),
            "outcomes: " + ", ".join(f"{k} {v}" for k, v in
                                     sorted(Counter(r.status for r in self.runs).items())),
            f"GOAL rate {self.goal_rate:.3f} (95% CI {lo:.3f}..{hi:.3f})"
            + ("" if self.predicted_goal is None else
               f"; the table predicts {self.predicted_goal:.3f} from the observed rates"),
            self._possible_line(),
            f"contract violations {self.violations}; runs not a path of the model "
            f"{sum(1 for r in self.runs if not r.conformant)}; GOAL without the task done "
            f"in the world {sum(1 for r in self.runs if r.status == 'goal' and not r.delivered)}",
            f"books dropped (on no support at a run's end) "
            f"{sum(len(r.dropped) for r in self.runs)}"
            + ("" if not self.dropped else
               " (runs " + ", ".join(str(r.index) for r in self.dropped) + ")"),
            f"self-collisions (MuJoCo arm–robot contacts): "
            f"{sum(r.self_contacts for r in self.runs)} physics steps in "
            f"{sum(1 for r in self.runs if r.self_contacts)} run(s)",
            "peak lift {:.3f} m/s, base acceleration {:.2f} m/s² ({:.2f} with a payload)"
            .format(*self.peak_dynamics()),
            f"Fails {len(self.fails)}, restored within 5 cm / 3° / 1° per joint "
            f"{sum(1 for x in self.fails if x.get('restored'))}; max restore error "
            f"{mr['base_error_m'] * 100:.2f} cm, {mr['yaw_error_deg']:.2f}°, arm "
            f"{mr['arm_error_deg']:.2f}°, lift {mr['lift_error_m'] * 1000:.1f} mm",
            "outcome rates per primitive: " + "; ".join(
                f"{p} {n} runs ok {a:.2f} fail {b:.2f} giveup {c:.2f}"
                for p, n, a, b, c in self.rates.table()),
            f"{sim:.0f} s simulated in {self.seconds:.0f} s wall "
            f"({sim / self.seconds if self.seconds else 0:.1f}x real time overall)",
        ]
        for s in self.shrunk:
            lines.append(f"FAILED {s.signature[0]} {s.signature[1]} (run {s.run.index}): "
                         f"{s.run.reason}")
            lines.append(f"  shrunk to {len(s.keep)} of {len(s.run.faults)} faults "
                         f"({s.tests} re-runs): {[s.run.faults[k] for k in s.keep]}")
            lines.append(f"  replay: {self.command(s)}")
        return "\n".join(lines)
