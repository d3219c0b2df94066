# A scenario made to be a CI test (docs/ci.md): one MARIE cart drives a
# quarter circle in the hall for 4 s, with a frame of the plan view every
# second. Lengths m, speeds m/s, angles degrees, times s (docs/scenario.md).
world: ../../worlds/hall.yaml
duration: 4
seed: 1
log: {rate: 10}
sensors: {log: false}
frames: {rate: 1, size: [320, 240], view: top}
robots:
  cart1:
    script:
      - {at: 0, bicycle: {length: 1.5, velocity: 0.5, acceleration: 0.5, curvature: 0.5}}
