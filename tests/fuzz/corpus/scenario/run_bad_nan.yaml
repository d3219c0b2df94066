world: run_world.yaml
duration: 5
robots:
  cart:
    script:
      - {at: 0, bicycle: {length: 1, velocity: .nan, acceleration: 0.25}}
