# One MARIE cart facing the inside face of an L-shaped (concave) concrete
# obstacle: the cart's front bumper (0.8 m ahead of its rear axle) is 0.3 m
# from that face at x = 1.1 m. Lengths in m, angles in degrees.
name: plant_wall_concave
description: a cart in front of an L-shaped wall

materials:
  concrete: {sound_reflectivity: 0.9, sound_roughness: 0.1, light_reflectivity: 0.6, friction: 0.9, color: [0.6, 0.6, 0.58]}

floor:
  extent: [[-5, -5], [5, 5]]
  material: concrete

obstacles:
  - {name: wall, polygon: [[1.1, -3], [1.4, -3], [1.4, 3], [-2, 3], [-2, 2.7], [1.1, 2.7]], z: [0, 2], material: concrete}

robots:
  - {name: pusher, type: marie, pose: [0, 0, 0]}
