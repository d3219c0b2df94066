world: run_world.yaml
duration: 5
frames: {rate: 10, size: [640], view: top}
