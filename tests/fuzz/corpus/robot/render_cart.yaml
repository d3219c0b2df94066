# A cart for the render tests: the MARIE defaults with one sensor of each
# kind, noise-free where the model allows, so that the golden images stay
# the same from run to run.
name: render_cart
sensors:
  - {name: laser, type: laser, pose: [0.75, 0, 0.3, 0], fov: 180, beams: 91, min_range: 0.05, max_range: 10, range_noise: 0, rate: 10}
  - {name: range, type: ideal, pose: [0.8, 0, 0.2, 0], max_range: 8, rate: 10}
  - {name: sonar_front, type: sonar, pose: [0.8, 0, 0.4, 0], tof_noise: 0, threshold_noise: 0, rate: 10}
  - {name: sonar_left, type: sonar, pose: [0.3, 0.3, 0.4, 90], tof_noise: 0, threshold_noise: 0, group: 1, rate: 10}
  - {name: bumper_front, type: collision, zone: front, margin: 0}
  - {name: bumper_left, type: collision, zone: left, margin: 0.05}
  - {name: gridline, type: gridline, pose: [0.3, 0, 0.02, 0], width: 0.1}
  - {name: transponder, type: transponder, pose: [0.3, 0, 0.05, 0], radius: 0.3}
