# An open concrete floor, 10 m x 10 m, with one MARIE cart in the middle,
# for the pmc_direct example. Lengths in m, angles in degrees
# (docs/worlds.md). The robot type `marie` is found in marie's data folder
# (or in MARIE_PATH).
name: open_floor
description: open concrete floor, one MARIE cart

materials:
  concrete: {sound_reflectivity: 0.9, sound_roughness: 0.1, light_reflectivity: 0.6, friction: 0.9, color: [0.6, 0.6, 0.58]}

floor:
  extent: [[-5, -5], [5, 5]]
  material: concrete

robots:
  - {name: cart1, type: marie, pose: [-3, -1, 0]}
