# A full circle of radius 2 m, then a straight 3 m.
world: run_world.yaml
duration: 36
seed: 7
log: {rate: 50}
robots:
  cart:
    script:
      - {at: 0, bicycle: {length: 12.566370614359172, velocity: 0.5, acceleration: 0.25, curvature: 0.5}}
      - {on: segment_complete, bicycle: {length: 3, velocity: 0.5, acceleration: 0.25, curvature: 0}}
