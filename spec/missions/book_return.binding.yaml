# book_return on the simulated robot, in spec/missions/worlds/office_return.yaml (the office
# with b09 standing on the desk; its slot on shelf_b's middle board is the gap it goes back to).
binding: book_return
world: worlds/office_return.yaml
primitives:
  MOVE_TO: move_to
  PICK_UP: pick_up
  PLACE: place
objects:
  TARGET: {book: target, shelf: shelf_b}
variables:
  # PLACE squares the base up to the gap: a shelf counts along its whole frontage
  at: {robot_place: {places: {start: start, goal: desk, shelf: shelf_b}, frontage: true}}
  holding: {holding: {object: target}}
  shelved: {on_surface: {object: target, surface: shelf_b, board: 1}}
done:
  - {on_surface: {object: target, surface: shelf_b, board: 1}}
campaign: {horizon: 60}
