# APPROACH promises "not near", but PICK_OUT needs "near": no table edit can make GOAL reachable.
mission: post_contradicts_pre
vars:
  near:    {type: bool, init: false, physical: true}
  holding: {type: bool, init: false, physical: true}
rows:
  - {id: 0, primitive: START, ok: 1}
  - {id: 1, primitive: APPROACH, post: not near, ok: 2, fail: 4}
  - {id: 2, primitive: PICK_OUT, pre: near, post: holding, ok: 3, fail: 4}
  - {id: 3, primitive: GOAL}
  - {id: 4, primitive: GIVEUP}
