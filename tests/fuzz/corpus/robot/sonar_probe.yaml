# A cart with one Polaroid transducer on its nose, noise switched off.
name: sonar_probe
sensors:
  - name: front_sonar
    type: sonar
    pose: [0.8, 0, 0.5, 0]   # x, y, z in m, yaw in deg
    speed_of_sound: 343      # m/s
    absorption: 1.6          # dB/m
    tof_noise: 0             # s
    threshold_noise: 0       # dB
