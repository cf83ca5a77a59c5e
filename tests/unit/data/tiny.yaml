# The smallest mission that proves: one primitive that retries once, then gives up.
mission: tiny
vars:
  done: {type: bool, init: false, physical: true}
goal: done
rows:
  - {id: 0, primitive: START, ok: 1}
  - {id: 1, primitive: MOVE_TO, param: GOAL, post: done, ok: 2, fail: 1, retries: 1}
  - {id: 2, primitive: GOAL}
  - {id: 3, primitive: GIVEUP}
