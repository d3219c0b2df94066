world: run_world.yaml
duration: 5
robots:
  cart:
    script:
      - {at: 0, fly: {length: 1}}
