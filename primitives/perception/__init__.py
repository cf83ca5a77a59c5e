"""SEARCH as an action primitive on the Robot interface (issue 6), and what APPROACH sees with.

- :mod:`primitives.perception.arm_sweep` — the hand camera's pose on the arm's forward
  kinematics, and joint-space moves driven tick by tick (the IK is
  :mod:`primitives.arm_kinematics`).
- :mod:`primitives.perception.shelf_frame` — the shelf face measured in the base frame from the
  range scan, and the rectifying view (a virtual camera square to the shelf).
- :mod:`primitives.perception.search` — ``Search``: sweep the hand camera over a shelf region
  and find the target spine by template matching.

APPROACH, a visual servo of the hand to the pre-grasp pose (a motion), is
:mod:`primitives.manipulation.approach`.

Nothing here imports the simulator; the image and geometry code is :mod:`primitives.vision`.
"""

from __future__ import annotations

__all__: list[str] = []
