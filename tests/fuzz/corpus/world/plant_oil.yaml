# Two MARIE carts side by side on a concrete floor: "oily" starts on a patch
# of oil (friction 0.1) long enough for a few metres of driving, "dry" on the
# bare concrete (friction 0.8). Lengths in m, angles in degrees.
name: plant_oil
description: an oily patch beside dry concrete

materials:
  concrete: {sound_reflectivity: 0.9, sound_roughness: 0.1, light_reflectivity: 0.6, friction: 0.8, color: [0.6, 0.6, 0.58]}
  oil:      {sound_reflectivity: 0.8, sound_roughness: 0.05, light_reflectivity: 0.3, friction: 0.1, color: [0.2, 0.18, 0.12]}

floor:
  extent: [[-5, -5], [20, 5]]
  material: concrete
  regions:
    - {name: oil, material: oil, polygon: [[-1, 1], [10, 1], [10, 3], [-1, 3]]}

obstacles:

robots:
  - {name: dry, type: marie, pose: [0, -2, 0]}
  - {name: oily, type: marie, pose: [0, 2, 0]}
