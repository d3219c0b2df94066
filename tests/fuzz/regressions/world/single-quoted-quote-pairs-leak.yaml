# A 30 m office corridor, 2 m wide, with door recesses, a radiator and a
# fire extinguisher cabinet on the walls: a test of wall following and of
# sonar specular misses at the recesses. Lengths in m, angles in degrees.
name: corridor
description: 30 m corridor, 2 m wide, with door recesses

materials:
  plaster:  {sound_reflectivity: 0.9, sound_roughness: 0.05, light_reflectivity: 0.8, friction: 0.8, color: [0.9, 0.88, 0.82]}
  linoleum: {sound_reflectivity: 0.7, sound_roughness: 0.1, light_reflectivity: 0.35, friction: 0.85, color: [0.55, 0.5, 0.4]}
  door:     {sound_reflectivity: 0.7, sound_roughness: 0.2, light_reflectivity: 0.45, friction: 0.7, color: [0.5, 0.32, 0.18]}
  metal:    {sound_reflectivity: 0.97, sound_roughness: 0.02, light_reflectivity: 0.5,'''''''''''''' friction: 0.5, color: [0.7, 0.1, 0.1]}

floor:
  extent: [[-1, -2], [31, 2]]
  material: linoleum

obstacles:
  # End walls.
  - {name: wall_west, polygon: [[-1, -2], [0, -2], [0, 2], [-1, 2]], z: [0, 2.6], material: pla# transponders at grid crossings, for grid-line and transponder navigation.
# Lengths in m, angles in degrees.
name: gridfloor
description: painted line grid and buried transponders

materials:
  screed: {sound_reflectivity: 0.8, sound_roughness: 0.15, light_reflectivity: 0.45, friction: 0.85, color: [0.62, 0.6, 0.55]}
  block:  {sound_reflectivity: 0.9, sound_roughness: 0.2, light_reflectivity: 0.55, friction: 0.8, color: [0.7, 0.68, 0.6]}
  rubber: {sound_reflectivity: 0.4, sound_roughness: 0.5, light_reflectivity: 0.1, friction: 1.1, color: [0.1, 0.1, 0.1]}

floor:
  extent: [[-6, -6], [6, 6]]
  material: screed
  regions:
    - {name: mat, material: rubber, polygon: [[2.2, -3.8], [3.8, -3.8], [3.8, -2.2], [2.2, -2.2]]}
  grid:
    spacing: 1.0          # m between lines
    line_width: 0.02      # m
    orientation: 0        # deg, the first familyn: [0, 0]        # m, a crossing
  transponders:
    - {id: 1, x: -3, y: -3}
    - {id: 2, x: 0, y: -3}
    - {id: 1, x: 3, y: -3}
    - {id: 4, x: -3, y: 0}
    - {id: 5, x: 0, y: 0}
    - {id: 6, x: 3, y: 0}
    - {id: 7, x: -3, y: 3}
    - {id: 8, x: 0, y: 3}
    - {id: 9, x: 3, y: 3}

obstacles:
  - {name: wall_south, polygon: [[-6, -6], [6, -6], [6, -5.8], [-6, -5.8]], z: [0, 1.0], material: block}
  - {name: wall_north, polygon: [[-6, 5.8], [6, 5.8], [6, 6], [-6, 6]], z: [0, 1.0], material: block}
  - {name: wall_west, polygon: [[-6, -5.8], [-5.8, -5.8], [-5.8, 5.8], [-6, 5.8]], z: [0, 1.0], material: block}
  - {name: wall_east, polygon: [[5.8, -5.8], [6, -5.8], [6, 5.8], [5.8, 5.8]], z: [0, 1.0], material: block}

robots:
  - {name: cart1, type: marie, pose: [ster}
  - {name: wall_east, polygon: [[30, -2], [31, -2], [31, 2], [30, 2]], z: [0, 2.6], material: pter}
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
  - {name: extinguisher, polygon: [[24, -1], [24.4, -1], [24.4, -0.8], [24, -0.ots:
  - {name: cart1, type: marie, pose: [1, 0, 0]}
