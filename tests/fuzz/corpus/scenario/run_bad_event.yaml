world: run_world.yaml
duration: 5
robots:
  cart:
    script:
      - {on: teleport, stop: true}
