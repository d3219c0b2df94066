world: run_world.yaml
duration: 5
robots:
  cart:
    script:
      - {at: zero, bicycle: {length: 1, velocity: 0.5, acceleration: 0.25}}
