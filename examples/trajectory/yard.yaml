# A walled yard, 16 m x 12 m, with one MARIE cart at its west end, for the
# trajectory example. Lengths in m, angles in degrees (docs/worlds.md). The
# robot type `marie` is found in marie's data folder (or in MARIE_PATH).
name: yard
description: a walled yard with a few posts, one MARIE cart

materials:
  concrete: {sound_reflectivity: 0.9, sound_roughness: 0.1, light_reflectivity: 0.6, friction: 0.9, color: [0.6, 0.6, 0.58]}
  asphalt:  {sound_reflectivity: 0.8, sound_roughness: 0.3, light_reflectivity: 0.2, friction: 0.85, color: [0.3, 0.3, 0.32]}
  paint:    {sound_reflectivity: 0.9, sound_roughness: 0.1, light_reflectivity: 0.7, friction: 0.6, color: [0.85, 0.6, 0.15]}

floor:
  extent: [[-8, -6], [8, 6]]
  material: asphalt

obstacles:
  # Walls, 0.2 m thick, 2 m high.
  - {name: wall_south, polygon: [[-8, -6], [8, -6], [8, -5.8], [-8, -5.8]], z: [0, 2], material: concrete}
  - {name: wall_north, polygon: [[-8, 5.8], [8, 5.8], [8, 6], [-8, 6]], z: [0, 2], material: concrete}
  - {name: wall_west, polygon: [[-8, -5.8], [-7.8, -5.8], [-7.8, 5.8], [-8, 5.8]], z: [0, 2], material: concrete}
  - {name: wall_east, polygon: [[7.8, -5.8], [8, -5.8], [8, 5.8], [7.8, 5.8]], z: [0, 2], material: concrete}
  # Posts the route winds between, 0.3 m square, 1 m high.
  - {name: post1, polygon: [[-2.15, -0.15], [-1.85, -0.15], [-1.85, 0.15], [-2.15, 0.15]], z: [0, 1], material: paint}
  - {name: post2, polygon: [[1.85, 1.85], [2.15, 1.85], [2.15, 2.15], [1.85, 2.15]], z: [0, 1], material: paint}
  - {name: post3, polygon: [[1.85, -2.15], [2.15, -2.15], [2.15, -1.85], [1.85, -1.85]], z: [0, 1], material: paint}

robots:
  - {name: cart1, type: marie, pose: [-6, 0, 0]}
