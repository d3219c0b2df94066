world: run_world.yaml
duration: 5
frames: {rate: 10, view: chase, robot: nobody}
