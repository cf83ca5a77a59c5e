# drive_to_desk on the simulated robot: MOVE_TO(GOAL) drives to the desk's stand pose.
binding: drive_to_desk
world: office
primitives:
  MOVE_TO: move_to
variables:
  place: {robot_place: {places: {start: start, desk: desk}}}
campaign: {horizon: 20}   # a nominal run takes ~15 s simulated
