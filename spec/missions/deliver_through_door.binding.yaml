# deliver_through_door on the simulated robot, in two_rooms.yaml (spec/missions/worlds/).
binding: deliver_through_door
world: worlds/two_rooms.yaml
primitives:
  MOVE_TO: move_to
  PASS_DOOR: pass_door
variables:
  at: {robot_place: {places: {start: start, door_front: door_1_front, door_back: door_1_back, goal: desk}}}
campaign: {horizon: 40}
