# The MARIE cart of the defaults with an exact range finder looking ahead
# from the front of the chassis (x = 0.8 m), a laser and the front bumper.
name: plug_cart
sensors:
  - {name: front, type: ideal, pose: [0.8, 0, 0.2, 0], min_range: 0, max_range: 10, rate: 10}
  - {name: laser, type: laser, pose: [0.75, 0, 0.3, 0], rate: 10, fov: 180, beams: 37, min_range: 0.05, max_range: 20, range_noise: 0}
  - {name: bumper, type: collision, pose: [0, 0, 0.2, 0], zone: front}
