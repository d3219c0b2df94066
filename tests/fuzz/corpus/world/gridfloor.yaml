# A 12 m x 12 m workshop floor with a painted 1 m line grid and nine
# transponders at grid crossings, for grid-line and transponder navigation.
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
    orientation: 0        # deg, the first family of lines runs along x
    origin: [0, 0]        # m, a crossing
  transponders:
    - {id: 1, x: -3, y: -3}
    - {id: 2, x: 0, y: -3}
    - {id: 3, x: 3, y: -3}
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
  - {name: cart1, type: marie, pose: [-4.5, -4.5, 45]}
