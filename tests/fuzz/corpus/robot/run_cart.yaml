# The MARIE cart of the defaults, with one laser and the front bumper zone
# only (keeps the end-to-end tests quick).
name: run_cart
sensors:
  - {name: laser, type: laser, pose: [0.75, 0, 0.3, 0], rate: 10, fov: 180, beams: 37, min_range: 0.05, max_range: 20, range_noise: 0.01}
  - {name: front, type: collision, pose: [0, 0, 0.2, 0], zone: front}
