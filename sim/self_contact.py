"""Counting the robot's contacts with itself, from MuJoCo's contact list (ground truth).

With self-collision on (``sim.robot_model``: the arm and hand collide with the base, the mast
and the arm's own non-adjacent links), a contact between two of the robot's own geoms is an
arm–robot collision: a motion the robot's geometry forbids. :class:`SelfContactCounter` reads
the model's self-contact sensor (MuJoCo's contact sensor over the robot's subtree against
itself, ``sim.robot_model``) after every physics step (``MujocoRobot.step`` calls it), and
on a step with one names the geom pairs from the contact list; it keeps how many steps had
one and which pairs were involved, so a run, a demo or a campaign reports
"zero self-collisions" as a measured figure. The simulator's side only: primitives never see
it, and reading it draws no random numbers.
"""

from __future__ import annotations

from collections import Counter

import mujoco
import numpy as np
import numpy.typing as npt

from sim.robot_model import SELF_CONTACT_SENSOR

__all__ = ["SelfContactCounter", "robot_geoms"]


def robot_geoms(model: mujoco.MjModel, root: str = "base") -> npt.NDArray[np.bool_]:
    """A mask over the model's geoms: True for those on ``root``'s body or below it."""
    top = int(model.body(root).id)
    inside = np.zeros(model.nbody, dtype=bool)
    for b in range(model.nbody):
        k = b
        while k > 0 and k != top:
            k = int(model.body_parentid[k])
        inside[b] = k == top
    return np.asarray(inside[model.geom_bodyid], dtype=bool)


class SelfContactCounter:
    """Counts physics steps with a robot–robot contact in ``model``.

    ``steps`` is the number of physics steps (of ``model.opt.timestep``) in which at least one
    contact joined two robot geoms; ``pairs`` counts steps per geom-name pair (sorted names).
    """

    def __init__(self, model: mujoco.MjModel) -> None:
        self.model = model
        self._mask = robot_geoms(model)
        self._adr = int(model.sensor(SELF_CONTACT_SENSOR).adr[0])
        self._data: mujoco.MjData | None = None
        self._buf: npt.NDArray[np.float64] = np.zeros(0)
        self.steps = 0
        self.pairs: Counter[tuple[str, str]] = Counter()

    def update(self, data: mujoco.MjData) -> None:
        """Read the step's self-contact count (call after each ``mj_step``)."""
        if data is not self._data:  # the sensor buffer's view, made once (it costs ~1 µs)
            self._data, self._buf = data, data.sensordata
        if self._buf[self._adr] <= 0.0:
            return
        geoms = np.asarray(data.contact.geom[:int(data.ncon)])
        hit = self._mask[geoms[:, 0]] & self._mask[geoms[:, 1]]
        if not hit.any():
            return
        self.steps += 1
        m = self.model
        for g1, g2 in geoms[hit]:
            a, b = sorted((m.geom(int(g1)).name, m.geom(int(g2)).name))
            self.pairs[(a, b)] += 1

    def summary(self) -> str:
        """One line: "no self-contact", or the step count and the three worst pairs."""
        if not self.steps:
            return "no self-contact"
        worst = ", ".join(f"{a}/{b} ({n})" for (a, b), n in self.pairs.most_common(3))
        return f"{self.steps} physics steps with a self-contact: {worst}"
