# The office world with its target (b09, "Robot Vision") standing on the goal desk instead of
# on shelf_b: its slot on shelf_b's middle board is an empty gap, where book_return puts it
# back (issue 13). The rest is sim/worlds/office.yaml.
name: office_return
seed: 7
room: {xmin: 0.0, ymin: 0.0, xmax: 8.0, ymax: 6.0, wall_height: 2.4, wall_thickness: 0.12}
doors:
  - {wall: south, center: 7.0, width: 0.9}
  - {wall: west, center: 3.5, width: 0.9}
start: {x: 1.0, y: 1.0, yaw: 0.0}
desk: {name: desk, x: 4.6, y: 0.32, yaw: 1.5708, width: 1.2, depth: 0.6, height: 0.74, stand_distance: 0.55}
book_gap: 0.04
shelves:
  - name: shelf_a
    x: 2.2
    y: 5.82
    yaw: -1.5708
    width: 1.0
    depth: 0.32
    height: 1.6
    boards: [0.40, 0.82, 1.24]
    stand_distance: 0.75
    rows:
      - [a01, a02, a03, a04, a05, a06]
      - [a07, a08, a09, a10, a11, a12]
  - name: shelf_b
    x: 7.82
    y: 3.9
    yaw: 3.1416
    width: 1.0
    depth: 0.32
    height: 1.6
    boards: [0.40, 0.82, 1.24]
    stand_distance: 0.75
    rows:
      - [b01, b02, b03, b04, b05, b06]
      - [b07, b08, b09, b10, b11, b12]
  - name: shelf_c
    x: 5.2
    y: 5.82
    yaw: -1.5708
    width: 1.0
    depth: 0.32
    height: 1.6
    boards: [0.40, 0.82, 1.24]
    stand_distance: 0.75
    rows:
      - [c01, c02, c03, c04, c05, c06]
      - [c07, c08, c09, c10, c11, c12]
target: b09
desk_books: [b09]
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
  - {id: b01, title: "Machine Vision", colour: "#333333", accent: "#101010", pattern: plain, size: [0.032, 0.21, 0.26], mass: 0.87}
  - {id: b02, title: "Pattern Recognition", colour: "#7a7a2a", accent: "#f0ece0", pattern: stripes, size: [0.041, 0.22, 0.23], mass: 1.0}
  - {id: b03, title: "Image Processing", colour: "#d0cfc8", accent: "#7fb3d5", pattern: plain, size: [0.043, 0.18, 0.2], mass: 0.77}
  - {id: b04, title: "Graph Theory", colour: "#6b4a2b", accent: "#f0ece0", pattern: stripes, size: [0.043, 0.24, 0.27], mass: 1.0}
  - {id: b05, title: "Formal Methods", colour: "#9c6b1f", accent: "#d94f30", pattern: chevron, size: [0.029, 0.24, 0.28], mass: 0.97}
  - {id: b06, title: "Model Checking", colour: "#4d6e8a", accent: "#101010", pattern: bands, size: [0.041, 0.18, 0.22], mass: 0.81}
  - {id: b07, title: "Logic in CS", colour: "#8e2b2b", accent: "#101010", pattern: plain, size: [0.028, 0.21, 0.22], mass: 0.65}
  - {id: b08, title: "Automata", colour: "#3b5e2b", accent: "#d94f30", pattern: plain, size: [0.032, 0.19, 0.28], mass: 0.85}
  - {id: b09, title: "Robot Vision", colour: "#2a4f9e", accent: "#e8c547", pattern: bands, size: [0.032, 0.2, 0.26], mass: 0.83}
  - {id: b10, title: "Type Theory", colour: "#702020", accent: "#d94f30", pattern: plain, size: [0.025, 0.16, 0.27], mass: 0.54}
  - {id: b11, title: "Compilers", colour: "#3b5e2b", accent: "#c0c0c0", pattern: chevron, size: [0.035, 0.19, 0.2], mass: 0.67}
  - {id: b12, title: "Walking Machines", colour: "#9c6b1f", accent: "#c0c0c0", pattern: plain, size: [0.045, 0.2, 0.22], mass: 0.99}
  - {id: c01, title: "Numerical Recipes", colour: "#9c6b1f", accent: "#e8c547", pattern: dots, size: [0.027, 0.2, 0.26], mass: 0.7}
  - {id: c02, title: "Linear Algebra", colour: "#333333", accent: "#e8c547", pattern: dots, size: [0.026, 0.16, 0.23], mass: 0.48}
  - {id: c03, title: "Calculus", colour: "#6b4a2b", accent: "#d94f30", pattern: plain, size: [0.042, 0.17, 0.21], mass: 0.75}
  - {id: c04, title: "Statistics", colour: "#2e6b3a", accent: "#c0c0c0", pattern: dots, size: [0.045, 0.19, 0.29], mass: 1.0}
  - {id: c05, title: "Signal Processing", colour: "#b5542c", accent: "#101010", pattern: stripes, size: [0.024, 0.18, 0.29], mass: 0.63}
  - {id: c06, title: "Robust Vision", colour: "#26489a", accent: "#f0ece0", pattern: bands, size: [0.032, 0.2, 0.26], mass: 0.83}
  - {id: c07, title: "Operating Systems", colour: "#a33a6b", accent: "#101010", pattern: dots, size: [0.041, 0.2, 0.27], mass: 1.0}
  - {id: c08, title: "Networks", colour: "#333333", accent: "#f0ece0", pattern: dots, size: [0.044, 0.17, 0.3], mass: 1.0}
  - {id: c09, title: "Databases", colour: "#2e6b3a", accent: "#e8c547", pattern: chevron, size: [0.043, 0.17, 0.3], mass: 1.0}
  - {id: c10, title: "Discrete Math", colour: "#333333", accent: "#e8c547", pattern: plain, size: [0.037, 0.21, 0.27], mass: 1.0}
  - {id: c11, title: "Dynamics", colour: "#5a2d82", accent: "#c0c0c0", pattern: dots, size: [0.043, 0.16, 0.29], mass: 1.0}
  - {id: c12, title: "Estimation", colour: "#333333", accent: "#e8c547", pattern: chevron, size: [0.042, 0.2, 0.29], mass: 1.0}
landmarks:
  - {name: north_mid, wall: north, along: 3.7, z: 1.2, marker_id: 0}
  - {name: north_east, wall: north, along: 7.0, z: 1.2, marker_id: 1}
  - {name: east_south, wall: east, along: 1.2, z: 1.2, marker_id: 2}
  - {name: east_north, wall: east, along: 5.4, z: 1.2, marker_id: 3}
  - {name: south_west, wall: south, along: 1.6, z: 1.2, marker_id: 4}
  - {name: south_east, wall: south, along: 6.0, z: 1.2, marker_id: 5}
  - {name: west_south, wall: west, along: 1.8, z: 1.2, marker_id: 6}
  - {name: west_north, wall: west, along: 5.0, z: 1.2, marker_id: 7}
obstacles:
  - {name: table, x: 3.6, y: 3.0, size: [1.2, 0.8, 0.75]}
  - {name: cabinet, x: 6.2, y: 1.6, size: [0.5, 0.6, 1.1]}
  # Hidden and parked: absent from the map and from the room until a fault moves them in.
  - {name: cart, x: 2.4, y: 2.6, size: [0.6, 0.45, 0.8], hidden: true, present: false}
  - {name: box, x: 6.3, y: 3.9, size: [0.4, 0.4, 0.5], hidden: true, present: false}
