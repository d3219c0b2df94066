world: run_world.yaml
duration: 5
robots:
  cart:
    plant: {rear_left_wheel_radius: 1e999}
