# docs/study.md's worked example: how far does dead reckoning drift if the
# rear wheels are 1 % off, on an oily floor, at 1 m/s? Each discrepancy
# between what cart1's virtual cart believes (the robot type's 0.100 m
# wheels, the hall's floor) and what its plant is, alone and combined.
# Fields: docs/study.md.
scenario: study_straight.yaml
robot: cart1
seeds: [1]
combined: true
discrepancies:
  - name: rear wheels 1 % large
    set: {rear_left_wheel_radius: 0.101, rear_right_wheel_radius: 0.101}
  - name: left rear wheel 1 % large
    set: {rear_left_wheel_radius: 0.101}
  - name: oily floor
    # The hall's oil (friction 0.2) under every tyre: 0.2 / 0.8.
    set: {tyre_friction_scale: 0.25}
