world: run_world.yaml
duration: 5
log: {rate: 50}
seed: -3
