# dock_charge on the simulated robot, in the office with a dock (spec/missions/worlds/office_dock.yaml).
binding: dock_charge
world: worlds/office_dock.yaml
primitives:
  MOVE_TO: move_to
  DOCK: dock
variables:
  at: {robot_place: {places: {start: start, dock_front: dock_front, docked: dock_1}}}
campaign: {horizon: 25}   # a nominal run takes ~20 s simulated
