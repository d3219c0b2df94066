# Two seconds with frames, to check determinism of logs, events and frames.
world: run_world.yaml
duration: 2
seed: 3
log: {rate: 50}
frames: {rate: 5, size: [160, 120], view: top}
robots:
  cart:
    script:
      - {at: 0, bicycle: {length: 2, velocity: 0.5, acceleration: 0.5, curvature: 0.2}}
