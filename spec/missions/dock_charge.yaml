# Drive to the charging dock and dock on it: MOVE_TO the place in front of the dock, then DOCK
# (the last metre, on the dock's wall marker). A failed DOCK is restored and retried.
mission: dock_charge
description: Drive to the charging dock in front of the west wall and dock on it.
vars:
  at: {type: enum, values: [start, dock_front, docked], init: start, physical: true}
goal: at == docked
rows:
  - {id: 0, primitive: START, ok: 1}
  - {id: 1, primitive: MOVE_TO, param: DOCK_FRONT, post: at == dock_front, ok: 2, fail: 1, retries: 3}
  - {id: 2, primitive: DOCK, param: DOCK_1, pre: at == dock_front, post: at == docked, ok: 3, fail: 2, retries: 3}
  - {id: 3, primitive: GOAL}
  - {id: 4, primitive: GIVEUP}
