# The sonar test room: one mirror-smooth wall 2 m in front of a probe's
# transducer, on a floor that absorbs all sound. Lengths in m, angles in
# degrees.
name: sonar_wall
materials:
  mirror:   {sound_reflectivity: 1.0, sound_roughness: 0.0, light_reflectivity: 0.5, friction: 0.8, color: [0.7, 0.7, 0.7]}
  anechoic: {sound_reflectivity: 0.0, sound_roughness: 0.0, light_reflectivity: 0.5, friction: 0.8, color: [0.3, 0.3, 0.3]}
floor:
  extent: [[-5, -5], [5, 5]]
  material: anechoic
obstacles:
  # Its face is the plane x = 2.8: 2 m ahead of the transducer at x = 0.8.
  - {name: wall, polygon: [[2.8, -4], [3.0, -4], [3.0, 4], [2.8, 4]], z: [0, 2], material: mirror}
robots:
  - {name: probe, type: sonar_probe, pose: [0, 0, 0]}
