# The smallest mission that moves: drive to the desk. It runs with the built-in MOVE_TO and
# the robot_place predicate only — no book, no shelf, no book-mission variable.
mission: drive_to_desk
description: Drive from the start to the desk, retrying a failed drive twice.
vars:
  place: {type: enum, values: [start, desk], init: start, physical: true}
goal: place == desk
rows:
  - {id: 0, primitive: START, ok: 1}
  - {id: 1, primitive: MOVE_TO, param: GOAL, post: place == desk, ok: 2, fail: 1, retries: 2}
  - {id: 2, primitive: GOAL}
  - {id: 3, primitive: GIVEUP}
