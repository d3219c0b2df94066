# The MARIE cart of the defaults with what the instance tests read: one
# Polaroid transducer and an exact range finder on its nose (both 10 Hz,
# noise off), and the front bumper zone.
name: api_cart
sensors:
  - name: sonar
    type: sonar
    pose: [0.8, 0, 0.3, 0]   # x, y, z in m, yaw in deg
    rate: 10                 # Hz
    tof_noise: 0             # s
    threshold_noise: 0       # dB
  - {name: front_range, type: ideal, pose: [0.8, 0, 0.2, 0], min_range: 0, max_range: 10, rate: 10}
  - {name: front, type: collision, pose: [0, 0, 0.2, 0], zone: front}
