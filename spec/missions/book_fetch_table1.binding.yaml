# How book_fetch_table1 (the paper's table as printed) meets the simulated robot (docs/spec-format.md, "Bindings"): which
# implementation runs each primitive, and which world predicate the monitor reads each
# physical variable from. Nothing of this mission is known anywhere else in the run path.
binding: book_fetch_table1
world: office
primitives:
  MOVE_TO: move_to
  SEARCH: shelf_search
  APPROACH: shelf_approach
  PICK_OUT: pick_out
  RELEASE: release
variables:
  # a shelf counts along its whole frontage: APPROACH slides the base along the shelf
  at: {robot_place: {places: {start: start, shelf: shelves, goal: desk}, frontage: true}}
  holding: {holding: {object: target}}
  near: {near: {object: target}}
done:
  - {on_surface: {object: target, surface: desk}}
campaign: {horizon: 90}
