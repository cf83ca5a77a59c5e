# Two different books to the desk in one mission (issue 13): the world's target from shelf_b,
# then c09 "Databases" from shelf_c, each set down on its own spot in front of the desk.
# Both shelves are known (the binding's objects:), so a failed SEARCH gives up by going home.
# `located` is SEARCH's knowledge: true after the first book, set again by SEARCH(SECOND).
mission: fetch_two
description: Fetch two books from two shelves and set them down side by side on the desk.
vars:
  at:        {type: enum, values: [start, shelf, goal], init: start, physical: true}
  holding_a: {type: bool, init: false, physical: true}
  near_a:    {type: bool, init: false, physical: true}
  holding_b: {type: bool, init: false, physical: true}
  near_b:    {type: bool, init: false, physical: true}
  located:   {type: bool, init: false}
goal: at == goal and not holding_a and not holding_b
invariants:
  one_book_at_a_time: not (holding_a and holding_b)
rows:
  - {id: 0,  primitive: START, ok: 1}
  - {id: 1,  primitive: MOVE_TO, param: SHELF_B, pre: not holding_a and not holding_b, post: at == shelf and not located and not near_a and not near_b, ok: 2, fail: 1, retries: 3, exhausted: 19}
  - {id: 2,  primitive: SEARCH, param: TARGET, pre: at == shelf and not holding_a and not holding_b, post: located, ok: 3, fail: 19}
  - {id: 3,  primitive: APPROACH, param: TARGET, pre: at == shelf and located and not holding_a and not holding_b, post: near_a, ok: 4, fail: 2, retries: 3, exhausted: 19}
  - {id: 4,  primitive: PICK_OUT, param: TARGET, pre: near_a and not holding_a and not holding_b, post: holding_a and not near_a, ok: 5, fail: 3, retries: 3, exhausted: 19}
  - {id: 5,  primitive: MOVE_TO, param: DESK_LEFT, pre: holding_a, post: at == goal, ok: 6, fail: 5, retries: 3, exhausted: 19}
  - {id: 6,  primitive: RELEASE, param: TARGET, pre: holding_a and at == goal, post: not holding_a, ok: 7, fail: 19}
  - {id: 7,  primitive: MOVE_TO, param: SHELF_C, pre: not holding_a and not holding_b, post: at == shelf and not near_a and not near_b, ok: 8, fail: 7, retries: 3, exhausted: 19}
  - {id: 8,  primitive: SEARCH, param: SECOND, pre: at == shelf and not holding_a and not holding_b, post: located, ok: 9, fail: 19}
  - {id: 9,  primitive: APPROACH, param: SECOND, pre: at == shelf and located and not holding_a and not holding_b, post: near_b, ok: 10, fail: 8, retries: 3, exhausted: 19}
  - {id: 10, primitive: PICK_OUT, param: SECOND, pre: near_b and not holding_a and not holding_b, post: holding_b and not near_b, ok: 11, fail: 9, retries: 3, exhausted: 19}
  - {id: 11, primitive: MOVE_TO, param: DESK_RIGHT, pre: holding_b, post: at == goal, ok: 12, fail: 11, retries: 3, exhausted: 19}
  - {id: 12, primitive: RELEASE, param: SECOND, pre: holding_b and at == goal, post: not holding_b, ok: 13, fail: 19}
  - {id: 13, primitive: GOAL}
  - {id: 18, primitive: GIVEUP}
  - {id: 19, primitive: MOVE_TO, param: START, post: at == start and not near_a and not near_b, ok: 18, fail: 18}
