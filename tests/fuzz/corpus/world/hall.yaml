# An industrial hall, 30 m x 20 m: outer walls, a row of pillars, machines
# of different heights, a glass partition, a low table on legs and an oily
# patch of floor, with two MARIE carts on free floor. Lengths in m, angles
# in degrees; every field is described in docs/worlds.md.
name: hall
description: industrial hall with pillars, machines, a glass wall and a table

materials:
  concrete: {sound_reflectivity: 0.9, sound_roughness: 0.1, light_reflectivity: 0.6, friction: 0.9, color: [0.6, 0.6, 0.58]}
  floor:    {sound_reflectivity: 0.8, sound_roughness: 0.2, light_reflectivity: 0.4, friction: 0.8, color: [0.45, 0.45, 0.42]}
  steel:    {sound_reflectivity: 0.97, sound_roughness: 0.05, light_reflectivity: 0.5, friction: 0.5, color: [0.35, 0.45, 0.55]}
  paint:    {sound_reflectivity: 0.9, sound_roughness: 0.1, light_reflectivity: 0.7, friction: 0.6, color: [0.85, 0.6, 0.15]}
  glass:    {sound_reflectivity: 0.95, sound_roughness: 0.0, light_reflectivity: 0.05, friction: 0.4, color: [0.7, 0.85, 0.9]}
  wood:     {sound_reflectivity: 0.6, sound_roughness: 0.3, light_reflectivity: 0.5, friction: 0.7, color: [0.55, 0.38, 0.2]}
  oil:      {sound_reflectivity: 0.8, sound_roughness: 0.05, light_reflectivity: 0.3, friction: 0.2, color: [0.2, 0.18, 0.12]}

floor:
  extent: [[-15, -10], [15, 10]]
  material: floor
  regions:
    - {name: oil, material: oil, polygon: [[-2, -6], [1, -6], [1.5, -4.5], [-2, -4]]}

obstacles:
  # Outer walls, 0.3 m thick, 4 m high.
  - {name: wall_south, polygon: [[-15, -10], [15, -10], [15, -9.7], [-15, -9.7]], z: [0, 4], material: concrete}
  - {name: wall_north, polygon: [[-15, 9.7], [15, 9.7], [15, 10], [-15, 10]], z: [0, 4], material: concrete}
  - {name: wall_west, polygon: [[-15, -9.7], [-14.7, -9.7], [-14.7, 9.7], [-15, 9.7]], z: [0, 4], material: concrete}
  - {name: wall_east, polygon: [[14.7, -9.7], [15, -9.7], [15, 9.7], [14.7, 9.7]], z: [0, 4], material: concrete}
  # Pillars, 0.5 m square, 3 m high.
  - {name: pillar1, polygon: [[-7.75, -5.25], [-7.25, -5.25], [-7.25, -4.75], [-7.75, -4.75]], z: [0, 3], material: concrete}
  - {name: pillar2, polygon: [[-0.25, -5.25], [0.25, -5.25], [0.25, -4.75], [-0.25, -4.75]], z: [0, 3], material: concrete}
  - {name: pillar3, polygon: [[7.25, -5.25], [7.75, -5.25], [7.75, -4.75], [7.25, -4.75]], z: [0, 3], material: concrete}
  - {name: pillar4, polygon: [[-7.75, 4.75], [-7.25, 4.75], [-7.25, 5.25], [-7.75, 5.25]], z: [0, 3], material: concrete}
  - {name: pillar5, polygon: [[-0.25, 4.75], [0.25, 4.75], [0.25, 5.25], [-0.25, 5.25]], z: [0, 3], material: concrete}
  - {name: pillar6, polygon: [[7.25, 4.75], [7.75, 4.75], [7.75, 5.25], [7.25, 5.25]], z: [0, 3], material: concrete}
  # Machines of different heights; the press is L-shaped (concave).
  - {name: lathe, polygon: [[8, -8.5], [11, -8.5], [11, -7], [8, -7]], z: [0, 1.2], material: steel}
  - {name: press, polygon: [[-12, 6], [-9, 6], [-9, 7], [-11, 7], [-11, 9], [-12, 9]], z: [0, 2.5], material: steel}
  - {name: conveyor, polygon: [[2, -2], [9, -2], [9, -1.4], [2, -1.4]], z: [0, 0.9], material: steel}
  - {name: cabinet, polygon: [[12, -3], [14, -3], [14, -2.4], [12, -2.4]], z: [0, 2], material: paint}
  - {name: crate, polygon: [[-4, -8], [-3.2, -8.3], [-2.9, -7.5], [-3.7, -7.2]], z: [0, 0.4], material: wood}
  # A glass partition in front of the offices: nearly invisible to the laser.
  - {name: glass_wall, polygon: [[10, 2], [14.7, 2], [14.7, 2.05], [10, 2.05]], z: [0, 3], material: glass}
  # A table: its top 0.70..0.75 m, above the carts, on four legs.
  - {name: table_top, polygon: [[-3, 6.5], [-1, 6.5], [-1, 7.5], [-3, 7.5]], z: [0.70, 0.75], material: wood}
  - {name: table_leg1, polygon: [[-3, 6.5], [-2.95, 6.5], [-2.95, 6.55], [-3, 6.55]], z: [0, 0.70], material: wood}
  - {name: table_leg2, polygon: [[-1.05, 6.5], [-1, 6.5], [-1, 6.55], [-1.05, 6.55]], z: [0, 0.70], material: wood}
  - {name: table_leg3, polygon: [[-1.05, 7.45], [-1, 7.45], [-1, 7.5], [-1.05, 7.5]], z: [0, 0.70], material: wood}
  - {name: table_leg4, polygon: [[-3, 7.45], [-2.95, 7.45], [-2.95, 7.5], [-3, 7.5]], z: [0, 0.70], material: wood}

robots:
  - {name: cart1, type: marie, pose: [-10, -2, 0]}
  - {name: cart2, type: marie, pose: [-6, 2, 90]}
