# A 30 m office corridor, 2 m wide, with door recesses, a radiator and a
# fire extinguisher cabinet on the walls: a test of wall following and of
# sonar specular misses at the recesses. Lengths in m, angles in degrees.
name: corridor
description: 30 m corridor, 2 m wide, with door recesses

materials:
  plaster:  {sound_reflectivity: 0.9, sound_roughness: 0.05, light_reflectivity: 0.8, friction: 0.8, color: [0.9, 0.88, 0.82]}
  linoleum: {sound_reflectivity: 0.7, sound_roughness: 0.1, light_reflectivity: 0.35, friction: 0.85, color: [0.55, 0.5, 0.4]}
  door:     {sound_reflectivity: 0.7, sound_roughness: 0.2, light_reflectivity: 0.45, friction: 0.7, color: [0.5, 0.32, 0.18]}
  metal:    {sound_reflectivity: 0.97, sound_roughness: 0.02, light_reflectivity: 0.5, friction: 0.5, color: [0.7, 0.1, 0.1]}

floor:
  extent: [[-1, -2], [31, 2]]
  material: linoleum

obstacles:
  # End walls.
  - {name: wall_west, polygon: [[-1, -2], [0, -2], [0, 2], [-1, 2]], z: [0, 2.6], material: plaster}
  - {name: wall_east, polygon: [[30, -2], [31, -2], [31, 2], [30, 2]], z: [0, 2.6], material: plaster}
  # South wall in pieces, leaving two 1 m door recesses 0.3 m deep.
  - {name: wall_s1, polygon: [[0, -2], [8, -2], [8, -1], [0, -1]], z: [0, 2.6], material: plaster}
  - {name: wall_s2, polygon: [[9, -2], [20, -2], [20, -1], [9, -1]], z: [0, 2.6], material: plaster}
  - {name: wall_s3, polygon: [[21, -2], [30, -2], [30, -1], [21, -1]], z: [0, 2.6], material: plaster}
  - {name: door_s1, polygon: [[8, -2], [9, -2], [9, -1.3], [8, -1.3]], z: [0, 2.1], material: door}
  - {name: door_s2, polygon: [[20, -2], [21, -2], [21, -1.3], [20, -1.3]], z: [0, 2.1], material: door}
  # North wall with one recess.
  - {name: wall_n1, polygon: [[0, 1], [14, 1], [14, 2], [0, 2]], z: [0, 2.6], material: plaster}
  - {name: wall_n2, polygon: [[15, 1], [30, 1], [30, 2], [15, 2]], z: [0, 2.6], material: plaster}
  - {name: door_n1, polygon: [[14, 1.3], [15, 1.3], [15, 2], [14, 2]], z: [0, 2.1], material: door}
  # Things on the walls.
  - {name: radiator, polygon: [[4, 0.9], [5.2, 0.9], [5.2, 1], [4, 1]], z: [0.15, 0.75], material: metal}
  - {name: extinguisher, polygon: [[24, -1], [24.4, -1], [24.4, -0.8], [24, -0.8]], z: [0.8, 1.4], material: metal}

robots:
  - {name: cart1, type: marie, pose: [1, 0, 0]}
