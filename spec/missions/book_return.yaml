# A book from the desk back into its gap on a shelf (issue 13): drive to the desk, PICK_UP the
# book standing there, carry it to its shelf, PLACE it into its slot on the board (the gap it
# left), and end with the hand empty. A Fail of a primitive is restored and retried; once a
# budget is spent the mission gives up.
mission: book_return
description: Take the book standing on the desk back into its gap on the shelf.
vars:
  at:      {type: enum, values: [start, goal, shelf], init: start, physical: true}
  holding: {type: bool, init: false, physical: true}
  shelved: {type: bool, init: false, physical: true}
goal: shelved and not holding
invariants:
  shelved_is_not_held: not (shelved and holding)
rows:
  - {id: 0, primitive: START, ok: 1}
  - {id: 1, primitive: MOVE_TO, param: GOAL, pre: not holding and not shelved, post: at == goal, ok: 2, fail: 1, retries: 3}
  - {id: 2, primitive: PICK_UP, param: TARGET, pre: at == goal and not holding and not shelved, post: holding, ok: 3, fail: 2, retries: 3}
  - {id: 3, primitive: MOVE_TO, param: SHELF_B, pre: holding, post: at == shelf, ok: 4, fail: 3, retries: 3}
  - {id: 4, primitive: PLACE, param: TARGET, pre: holding and at == shelf, post: shelved and not holding, ok: 5, fail: 4, retries: 3}
  - {id: 5, primitive: GOAL}
  - {id: 6, primitive: GIVEUP}
