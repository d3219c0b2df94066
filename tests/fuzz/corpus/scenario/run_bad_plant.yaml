world: run_world.yaml
duration: 5
robots:
  cart:
    plant: {wheel_size: 0.1}
