# The scenario of docs/study.md's worked example: cart1 drives 10 m east
# across the hall's free floor at 1 m/s, accelerating and braking at
# 0.5 m/s^2; cart2 stands still. Fields: docs/scenario.md.
world: hall.yaml
duration: 14
seed: 1
robots:
  cart1:
    script:
      - {at: 0, bicycle: {length: 10, velocity: 1.0, acceleration: 0.5, curvature: 0}}
