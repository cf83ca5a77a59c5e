"""Self-collision on (issue 16): the arm and hand collide with the base, the mast and the arm's
own non-adjacent links in MuJoCo, and the simulator counts every physics step with such a
contact (``sim.self_contact``). The demo's and the campaign's zero are measured by the
mission tests; here the counter is shown to count (a planted posture through the mast), to
stay at zero where it should, and a campaign run with a self-contact to fail with its own
signature."""

from __future__ import annotations

import math

from campaigns.world_campaign import WorldRun, failure_signature
from sim.mujoco_robot import MujocoRobot
from sim.robot_model import ARM_STOWED, HAND_CLOSED, HAND_OPEN

#: The upper arm leaning back at its limit, the forearm folded back level: through the mast at
#: the base's back edge.
INTO_THE_MAST = (0.3, 0.0, -2.0, -1.14, 0.0, 0.0)


def test_the_stowed_arm_and_the_hand_closing_on_nothing_touch_nothing(
        ideal_robot: MujocoRobot) -> None:
    r = ideal_robot
    r.set_arm_targets(ARM_STOWED)
    r.step(0.5)
    r.set_hand_targets(HAND_CLOSED)  # the hand's own parts are excluded from each other
    r.step(0.5)
    r.set_hand_targets(HAND_OPEN)
    r.step(0.3)
    assert r.self_contacts.steps == 0, r.self_contacts.summary()


def test_mujoco_counts_the_arm_driven_into_its_mast(ideal_robot: MujocoRobot) -> None:
    r = ideal_robot
    r.set_arm_targets(INTO_THE_MAST)  # the planted bug: a posture through the robot's body
    r.step(2.0)
    assert r.self_contacts.steps > 50, r.self_contacts.summary()
    assert any("mast" in pair for pair in r.self_contacts.pairs), r.self_contacts.pairs
    # and the mast really stops it: the elbow does not fold as far back as it was sent
    assert r.arm_state().positions[3] > INTO_THE_MAST[3] + math.radians(5.0)


def _run(self_contacts: int) -> WorldRun:
    return WorldRun(0, 1, "goal", "", True, True, 9, 100.0, 1.0, (), None, (), (), "office", "",
                    self_contacts)


def test_a_campaign_run_with_a_self_contact_fails_with_its_own_signature() -> None:
    assert _run(0).clean and failure_signature(_run(0)) == ("restore", "")  # the control
    bad = _run(3)
    assert not bad.clean
    assert failure_signature(bad) == ("self-collision", "")
