# dock_charge on the simulated robot, in the office with a dock (office_dock.yaml, beside).
binding: dock_charge
world: office_dock.yaml
primitives:
  MOVE_TO: move_to
  DOCK: dock
variables:
  at: {robot_place: {places: {start: start, dock_front: dock_front, docked: dock_1}}}
campaign: {horizon: 25}   # a nominal run takes ~20 s simulated
