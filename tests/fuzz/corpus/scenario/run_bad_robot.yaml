world: run_world.yaml
duration: 5
robots:
  ghost:
    script:
      - {at: 0, bicycle: {length: 1, velocity: 0.5, acceleration: 0.25}}
