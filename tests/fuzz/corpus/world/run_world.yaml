# Open floor 40 m x 40 m with one wall far to the east.
name: run_world
materials:
  concrete: {sound_reflectivity: 0.9, sound_roughness: 0.1, light_reflectivity: 0.6, friction: 0.9, color: [0.6, 0.6, 0.6]}
floor:
  extent: [[-20, -20], [20, 20]]
  material: concrete
obstacles:
  - {name: east_wall, polygon: [[8, -5], [8.3, -5], [8.3, 5], [8, 5]], z: [0, 2], material: concrete}
robots:
  - {name: cart, type: run_cart, pose: [0, 0, 0]}
