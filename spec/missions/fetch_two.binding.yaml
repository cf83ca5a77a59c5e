# fetch_two on the simulated robot (spec/missions/worlds/office_two_spots.yaml): the book
# built-ins look for the object each parameter names, on the shelf it names.
binding: fetch_two
world: worlds/office_two_spots.yaml
primitives:
  MOVE_TO: move_to
  SEARCH: shelf_search
  APPROACH: shelf_approach
  PICK_OUT: pick_out
  RELEASE: release
objects:
  TARGET: {book: target, shelf: shelf_b}
  SECOND: {book: c09, shelf: shelf_c}
variables:
  at: {robot_place: {places: {start: start, shelf: shelves, goal: [desk_left, desk_right]}}}
  holding_a: {holding: {object: target}}
  near_a: {near: {object: target}}
  holding_b: {holding: {object: c09}}
  near_b: {near: {object: c09}}
knowledge:
  MOVE_TO: []
done:
  - {on_surface: {object: target, surface: desk}}
  - {on_surface: {object: c09, surface: desk}}
campaign: {horizon: 180}
