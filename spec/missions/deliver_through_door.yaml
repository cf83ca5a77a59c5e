# Through a hinged door into the next room, to the desk: MOVE_TO the place in front of the
# door, PASS_DOOR (push it open; its spring closes it behind), MOVE_TO the desk.
mission: deliver_through_door
description: Go from room A through the spring-loaded door to the desk in room B.
vars:
  at: {type: enum, values: [start, door_front, door_back, goal], init: start, physical: true}
goal: at == goal
rows:
  - {id: 0, primitive: START, ok: 1}
  - {id: 1, primitive: MOVE_TO, param: DOOR_1_FRONT, pre: at != door_back, post: at == door_front, ok: 2, fail: 1, retries: 3}
  - {id: 2, primitive: PASS_DOOR, param: DOOR_1, pre: at == door_front, post: at == door_back, ok: 3, fail: 2, retries: 3}
  - {id: 3, primitive: MOVE_TO, param: GOAL, pre: at == door_back, post: at == goal, ok: 4, fail: 3, retries: 3}
  - {id: 4, primitive: GOAL}
  - {id: 5, primitive: GIVEUP}
