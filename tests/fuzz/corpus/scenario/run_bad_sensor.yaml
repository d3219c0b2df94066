world: run_world.yaml
duration: 5
sensors:
  only: [cart/laser, cart/radar]
