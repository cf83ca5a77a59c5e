# Two rooms joined by a hinged door (issue 13): room A (west, x < 4) holds the start and a
# bookshelf, room B (east) the goal desk. The wall between them is two obstacles; the doorway
# (y 1.0..2.0) is closed by a panel on a hinge with a spring, opening east. Units: metres,
# radians, kilograms. Format: docs/world-format.md.
name: two_rooms
seed: 7
room: {xmin: 0.0, ymin: 0.0, xmax: 8.0, ymax: 5.0, wall_height: 2.4, wall_thickness: 0.12}
start: {x: 1.2, y: 1.5, yaw: 0.0}
desk: {name: desk, x: 6.2, y: 0.32, yaw: 1.5708, width: 1.2, depth: 0.6, height: 0.74, stand_distance: 0.55}
book_gap: 0.04
shelves:
  - name: shelf_a
    x: 2.0
    y: 4.82
    yaw: -1.5708
    width: 1.0
    depth: 0.32
    height: 1.6
    boards: [0.40, 0.82, 1.24]
    stand_distance: 0.75
    rows:
      - [a01, a02, a03, a04, a05, a06]
      - [a07, a08, a09, a10, a11, a12]
target: a03
catalogue:
  - {id: a01, title: "Planning Algorithms", colour: "#8e2b2b", accent: "#f0ece0", pattern: plain, size: [0.027, 0.17, 0.24], mass: 0.55}
  - {id: a02, title: "Probabilistic Robotics", colour: "#2e6b3a", accent: "#e8c547", pattern: split, size: [0.031, 0.23, 0.28], mass: 1.0}
  - {id: a03, title: "Modern Robotics", colour: "#5a2d82", accent: "#101010", pattern: bands, size: [0.034, 0.18, 0.22], mass: 0.67}
  - {id: a04, title: "Manipulation", colour: "#a33a6b", accent: "#101010", pattern: bands, size: [0.044, 0.16, 0.26], mass: 0.92}
  - {id: a05, title: "Robot Visions", colour: "#2f57a8", accent: "#e8c547", pattern: bands, size: [0.032, 0.2, 0.26], mass: 0.83}
  - {id: a06, title: "Control Theory", colour: "#6b4a2b", accent: "#7fb3d5", pattern: dots, size: [0.044, 0.23, 0.24], mass: 1.0}
  - {id: a07, title: "Linear Systems", colour: "#c9a227", accent: "#d94f30", pattern: stripes, size: [0.034, 0.17, 0.25], mass: 0.72}
  - {id: a08, title: "Optimal Control", colour: "#3b5e2b", accent: "#d94f30", pattern: bands, size: [0.022, 0.18, 0.27], mass: 0.53}
  - {id: a09, title: "Kinematics", colour: "#b5542c", accent: "#e8c547", pattern: stripes, size: [0.032, 0.21, 0.24], mass: 0.81}
  - {id: a10, title: "Sensor Fusion", colour: "#4d6e8a", accent: "#7fb3d5", pattern: stripes, size: [0.028, 0.22, 0.21], mass: 0.65}
  - {id: a11, title: "Mobile Robots", colour: "#c9a227", accent: "#7fb3d5", pattern: bands, size: [0.034, 0.21, 0.27], mass: 0.96}
  - {id: a12, title: "Robot Hands", colour: "#a33a6b", accent: "#e8c547", pattern: stripes, size: [0.031, 0.18, 0.26], mass: 0.73}
landmarks:
  - {name: west_mid, wall: west, along: 2.5, z: 1.2, marker_id: 6}
  - {name: south_a, wall: south, along: 1.8, z: 1.2, marker_id: 4}
  - {name: north_a, wall: north, along: 3.3, z: 1.2, marker_id: 0}
  - {name: south_b, wall: south, along: 7.2, z: 1.2, marker_id: 5}
  - {name: east_mid, wall: east, along: 2.5, z: 1.2, marker_id: 2}
  - {name: north_b, wall: north, along: 6.0, z: 1.2, marker_id: 1}
obstacles:
  - {name: wall_south, x: 4.0, y: 0.5, size: [0.12, 0.98, 2.0]}
  - {name: wall_north, x: 4.0, y: 3.5, size: [0.12, 2.98, 2.0]}
hinged_doors:
  - {name: door_1, x: 4.0, y: 1.5, yaw: 0.0, width: 1.0, hinge: left, stiffness: 2.0, damping: 3.0, approach: 1.4}
