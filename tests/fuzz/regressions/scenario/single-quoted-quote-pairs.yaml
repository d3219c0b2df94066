# The scenario loader on the quoted strings libfyaml 0.7 misreads (docs/fuzzing.md).
world: 'run''''''''''''''''''''world.yaml'
duration: 1
