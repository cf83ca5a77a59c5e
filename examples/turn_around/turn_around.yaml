# A mission whose one primitive is a user's plug-in (turn_plugin.py beside it): turn round.
mission: turn_around
description: Turn the robot round on the spot, with a primitive written outside aprim.
vars:
  facing: {type: enum, values: [out, back], init: out, physical: true}
goal: facing == back
rows:
  - {id: 0, primitive: START, ok: 1}
  - {id: 1, primitive: TURN, param: HALF, pre: facing == out, post: facing == back, ok: 2, fail: 1, retries: 3}
  - {id: 2, primitive: GOAL}
  - {id: 3, primitive: GIVEUP}
