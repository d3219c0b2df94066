# A small test cart: overrides a few fields, keeps the rest of the defaults.
name: tiny
shape: [[0, -0.1], [0, 0.1], [0.4, 0.1], [0.4, -0.1]]
shape_bottom: 0.05
shape_top: 0.3
chassis:
  wheelbase: 0.4
  max_steer_angle: 30
pmc:
  pid:
    drive: {kp: 10}
    right: {ki: 5}
sensors:
  - name: scan
    type: laser
    pose: [0.4, 0, 0.2, 90]
    fov: 90
    beams: 91
    pitch: -10
  - {name: bump, type: collision, zone: left, margin: 0.05}
sonar_ring: {name: ring, count: 4, radius: 0.5, centre: [0.2, 0], z: 0.25, yaw: 45, groups: 2}
