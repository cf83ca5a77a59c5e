# How book_fetch meets the simulated robot (docs/spec-format.md, "Bindings"): which
# implementation runs each primitive, and which world predicate the monitor reads each
# physical variable from. Nothing of this mission is known anywhere else in the run path.
binding: book_fetch
world: office
primitives:
  MOVE_TO: move_to
  SEARCH: shelf_search
  APPROACH: shelf_approach
  PICK_OUT: pick_out
  RELEASE: {TARGET: release, HERE: let_go}   # row 11 puts the book down wherever it is
variables:
  # a shelf counts along its whole frontage: APPROACH slides the base along the shelf
  at: {robot_place: {places: {start: start, shelf: shelves, goal: desk}, frontage: true}}
  holding: {holding: {object: target}}
  near: {near: {object: target}}
knowledge:
  MOVE_TO: [shelves_left]
  SEARCH: [shelves_left]
  APPROACH: [shelves_left]
done:
  - {on_surface: {object: target, surface: desk}}
campaign: {horizon: 90}    # a nominal run takes ~90 s simulated
