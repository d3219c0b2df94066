# A dead end for the SBC module: a corridor 1.6 m wide between walls at
# y = -0.8 and y = 0.8, closed at x = 6 by an end wall, and one MARIE cart
# in its mouth heading into it. The cart's outline (1.0 m by 0.6 m) grown by
# the SBC's clearance of 0.2 m is 1.4 m by 1.0 m: it fits down the
# corridor but cannot turn round in it. Lengths in m, angles in degrees
# (docs/worlds.md).
name: dead_end
description: a closed corridor 1.6 m wide and 6.5 m long

materials:
  concrete: {sound_reflectivity: 0.9, sound_roughness: 0.1, light_reflectivity: 0.6, friction: 0.9, color: [0.6, 0.6, 0.58]}
  floor:    {sound_reflectivity: 0.8, sound_roughness: 0.2, light_reflectivity: 0.4, friction: 0.8, color: [0.45, 0.45, 0.42]}

floor:
  extent: [[-2, -2], [8, 2]]
  material: floor

obstacles:
  - {name: wall_south, polygon: [[-0.5, -1.1], [6.3, -1.1], [6.3, -0.8], [-0.5, -0.8]], z: [0, 2], material: concrete}
  - {name: wall_north, polygon: [[-0.5, 0.8], [6.3, 0.8], [6.3, 1.1], [-0.5, 1.1]], z: [0, 2], material: concrete}
  - {name: wall_end, polygon: [[6, -0.8], [6.3, -0.8], [6.3, 0.8], [6, 0.8]], z: [0, 2], material: concrete}

robots:
  - {name: cart1, type: marie, pose: [0, 0, 0]}
