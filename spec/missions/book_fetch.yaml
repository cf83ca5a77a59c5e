# The book task of Nagatani & Tanaka, Table 1, repaired so that it proves:
# budgets on the rows that retry (1, 3, 4, 5), a counter of shelves still to try for CHANGE,
# successors for CHANGE, and contracts that say what each primitive establishes.
#
# Issue 14 (a safe give-up): as first repaired, a Fail of MOVE_TO(GOAL) past its budget or of
# RELEASE led to row 9 MOVE_TO(START) and GIVEUP with the book still in the hand. Now:
# * `giveup: not holding` says what every give-up the table routes to must leave;
# * row 6 RELEASE retries twice (it used to go straight to row 9 on its first Fail);
# * rows 5 and 6 go, once their budgets are spent, to the new row 11, a RELEASE(HERE) that puts
#   the book down where the robot stands: it lowers the book and opens the hand whether or not
#   a surface bears it (the binding's `let_go`; RELEASE(TARGET) opens only on a felt desk).
#   It is modelled as unable to Fail (`fail_if: false`): its only way to go wrong is a Give
#   up, an emergency stop;
# * row 9 MOVE_TO(START) now requires an empty hand (`pre: not holding`), so no edge can carry
#   the book back to the start.
# A primitive's own Give up (an emergency stop where the robot stands) still can leave the book
# in the hand; `aprim check` reports per row where that can happen, apart from the obligation.
# `properties:` are the temporal obligations the repaired table proves (docs/properties.md).
mission: book_fetch
description: Find a book on one of several shelves, pick it out, carry it to the goal desk.
vars:
  at:           {type: enum, values: [start, shelf, goal], init: start, physical: true}
  holding:      {type: bool, init: false, physical: true}
  near:         {type: bool, init: false, physical: true}
  located:      {type: bool, init: false}
  shelves_left: {type: int, min: 0, max: 3, init: 2}
goal: at == goal and not holding
giveup: not holding
invariants:
  hand_empty_or_holding_book: not (near and holding)
rows:
  - {id: 0,  primitive: START, ok: 1}
  - {id: 1,  primitive: MOVE_TO, param: TARGET_POS, pre: not holding, post: at == shelf and not located and not near, ok: 2, fail: 1, retries: 3}
  - {id: 2,  primitive: SEARCH, param: TARGET, pre: at == shelf and not holding, post: located, ok: 3, fail: 10}
  - {id: 3,  primitive: APPROACH, param: TARGET, pre: at == shelf and located and not holding, post: near, ok: 4, fail: 2, retries: 3}
  - {id: 4,  primitive: PICK_OUT, param: TARGET, pre: near and not holding, post: holding and not near, ok: 5, fail: 3, retries: 3}
  - {id: 5,  primitive: MOVE_TO, param: GOAL, pre: holding, post: at == goal, ok: 6, fail: 5, retries: 3, exhausted: 11}
  - {id: 6,  primitive: RELEASE, param: TARGET, pre: holding and at == goal, post: not holding, ok: 7, fail: 6, retries: 2, exhausted: 11}
  - {id: 7,  primitive: GOAL}
  - {id: 8,  primitive: GIVEUP}
  - {id: 9,  primitive: MOVE_TO, param: START, pre: not holding, post: at == start and not near, ok: 8, fail: 8}
  - {id: 10, primitive: CHANGE, param: TARGET, ok_if: shelves_left > 0, post: shelves_left == old(shelves_left) - 1, ok: 1, fail: 9}
  - {id: 11, primitive: RELEASE, param: HERE,   pre: holding, post: not holding and not near, fail_if: false, ok: 9}
properties:
  # once the book is in the hand it leaves it (or the run stops by an emergency Give up)
  hold_until_release: response(holding, not holding or outcome == giveup)
  # the book leaves the hand only by a RELEASE that succeeds
  released_only_by_release: always ((holding and next not holding) implies (primitive == RELEASE and next outcome == ok))
  search_never_holding: absence(primitive == SEARCH and holding)
  change_after_failed_search: always (next primitive == CHANGE implies (primitive == SEARCH and next outcome == fail))
  pick_after_located: precedence(located, primitive == PICK_OUT)
  routed_giveup_empty_handed: absence(primitive == GIVEUP and holding and outcome != giveup)
  every_run_ends: existence(primitive == GOAL or primitive == GIVEUP)
  # a RELEASE at the desk that succeeds ends the mission at once
  goal_after_release: always ((primitive == RELEASE and param == TARGET and next outcome == ok) implies next primitive == GOAL)
