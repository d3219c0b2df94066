# The instance tests' room: open floor with one wall whose face is the
# plane x = 6 m, a box to place robots into, and the cart at the origin
# heading +x (its nose 0.8 m ahead of its origin). Lengths in m, angles in
# degrees.
name: api_world
materials:
  concrete: {sound_reflectivity: 0.9, sound_roughness: 0.1, light_reflectivity: 0.6, friction: 0.9, color: [0.6, 0.6, 0.6]}
floor:
  extent: [[-20, -20], [20, 20]]
  material: concrete
obstacles:
  - {name: wall, polygon: [[6, -5], [6.3, -5], [6.3, 5], [6, 5]], z: [0, 2], material: concrete}
  - {name: box, polygon: [[-4, 4], [-3, 4], [-3, 5], [-4, 5]], z: [0, 1], material: concrete}
robots:
  - {name: cart, type: api_cart, pose: [0, 0, 0]}
