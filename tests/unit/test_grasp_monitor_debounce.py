"""GraspMonitor: a loss of contact has to last before it is reported (issue 16, seed 8 run 47).

The readings are the tactile forces the simulated hand gave, one per 20 ms control tick, as the
lift turned around during RELEASE's ``tip_up``: both fingers opposite the thumb unloaded for one
tick while the book stayed in the hand (it slid 3 mm and was held on). The monitor only needs
``hand_state()`` and ``time`` from the robot, so the readings are played to it directly.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from primitives.manipulation.grasp_monitor import GraspMonitor
from primitives.robot import HandState

TICK = 0.02
Q = (0.12, 0.02, 0.26, 0.13, 0.28, 0.07)  # finger joints, unchanged over these ticks
HELD = (25.9, 11.6, 13.4)
JOLT = [(26.1, 10.0, 15.4), (15.6, 0.0, 0.0), (28.1, 0.0, 31.2), (29.4, 5.7, 26.7),
        (26.6, 6.3, 21.9), (25.6, 9.4, 16.3)]  # run 47, t = 128.44 ... 128.54 s
GONE = (0.0, 0.0, 0.0)


@dataclass
class Readings:
    """Plays recorded tactile readings, one per tick, to a monitor."""

    forces: list[tuple[float, float, float]] = field(default_factory=list)
    time: float = 0.0

    def hand_state(self) -> HandState:
        f = self.forces[0]
        return HandState(Q, (0.0,) * 6, f, tuple(x > 0.05 for x in f))

    def next(self, forces: tuple[float, float, float], dt: float = TICK) -> None:
        self.forces = [forces]
        self.time += dt


def _engaged() -> tuple[Readings, GraspMonitor]:
    r = Readings([HELD])
    gm = GraspMonitor(r)  # type: ignore[arg-type]  # only hand_state() and time are read
    assert gm.engage().held
    return r, gm


def test_a_one_tick_jolt_is_slipping_not_lost() -> None:
    r, gm = _engaged()
    reports = []
    for f in JOLT:
        r.next(f)
        reports.append(gm.check())
    assert all(rep.held for rep in reports), [rep.reason for rep in reports]
    assert reports[1].slipping and "opposite the thumb" in reports[1].reason


def test_a_book_that_stays_gone_is_lost_within_the_debounce() -> None:
    r, gm = _engaged()
    r.next(HELD)
    assert gm.check().held
    verdicts = []
    for _ in range(5):
        r.next(GONE)
        verdicts.append(gm.check().held)
    assert verdicts[0] is True  # the first tick of a loss is only slipping ...
    assert verdicts[-1] is False  # ... 100 ms of it is a lost book
    assert verdicts.index(False) <= 4


def test_a_single_check_after_a_gap_reports_the_loss_at_once() -> None:
    """The control: with no held check just before (a restore asking once), nothing is
    debounced."""
    r, gm = _engaged()
    r.next(GONE, dt=1.0)
    rep = gm.check()
    assert not rep.held and "thumb" in rep.reason
