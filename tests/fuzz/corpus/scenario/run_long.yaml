# Long enough to be interrupted.
world: run_world.yaml
duration: 100000
log: {rate: 50}
robots:
  cart:
    script:
      - {at: 0, bicycle: {length: 100000, velocity: 0.3, acceleration: 0.3, curvature: 0.2}}
