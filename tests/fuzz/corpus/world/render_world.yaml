# The small world of the render golden images: a 10 m x 8 m room with a
# pillar, an L-shaped (concave) machine, a low box, an oily patch, a line
# grid and two transponders; one cart near the south-west corner facing
# east, one touching the box with its left bumper. Lengths in m, angles in
# degrees.
name: render_room
materials:
  concrete: {sound_reflectivity: 0.9, sound_roughness: 0.1, light_reflectivity: 0.6, friction: 0.9, color: [0.6, 0.6, 0.58]}
  floor:    {sound_reflectivity: 0.8, sound_roughness: 0.2, light_reflectivity: 0.4, friction: 0.8, color: [0.45, 0.45, 0.42]}
  steel:    {sound_reflectivity: 0.97, sound_roughness: 0.05, light_reflectivity: 0.5, friction: 0.5, color: [0.35, 0.45, 0.55]}
  wood:     {sound_reflectivity: 0.6, sound_roughness: 0.3, light_reflectivity: 0.5, friction: 0.7, color: [0.55, 0.38, 0.2]}
  oil:      {sound_reflectivity: 0.8, sound_roughness: 0.05, light_reflectivity: 0.3, friction: 0.2, color: [0.2, 0.18, 0.12]}
floor:
  extent: [[0, 0], [10, 8]]
  material: floor
  regions:
    - {name: oil, material: oil, polygon: [[4, 0.5], [6, 0.5], [6, 1.5], [4, 1.5]]}
  grid: {spacing: 1, line_width: 0.04, orientation: 0, origin: [0, 0]}
  transponders:
    - {id: 1, x: 2, y: 2}
    - {id: 2, x: 8, y: 2}
obstacles:
  - {name: wall_south, polygon: [[0, 0], [10, 0], [10, 0.2], [0, 0.2]], z: [0, 1.5], material: concrete}
  - {name: wall_north, polygon: [[0, 7.8], [10, 7.8], [10, 8], [0, 8]], z: [0, 1.5], material: concrete}
  - {name: wall_west, polygon: [[0, 0.2], [0.2, 0.2], [0.2, 7.8], [0, 7.8]], z: [0, 1.5], material: concrete}
  - {name: wall_east, polygon: [[9.8, 0.2], [10, 0.2], [10, 7.8], [9.8, 7.8]], z: [0, 1.5], material: concrete}
  - {name: pillar, polygon: [[6, 3], [6.5, 3], [6.5, 3.5], [6, 3.5]], z: [0, 2.5], material: concrete}
  - {name: machine, polygon: [[7, 5], [9, 5], [9, 7], [8.2, 7], [8.2, 5.8], [7, 5.8]], z: [0, 1.2], material: steel}
  - {name: box, polygon: [[2, 5.03], [3, 5.03], [3, 5.7], [2, 5.7]], z: [0, 0.4], material: wood}
robots:
  - {name: cart1, type: render_cart, pose: [3, 2, 0]}
  - {name: cart2, type: render_cart, pose: [2.2, 4.7, 0]}
