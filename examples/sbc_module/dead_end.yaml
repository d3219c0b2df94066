# The SBC module driven into a dead end (dead_end_world.yaml): a corridor
# too narrow for the cart to turn in. The wander is off (curvature 0), so
# the cart heads for the end wall at up to 0.5 m/s. Near it no arc keeps the
# whole clearance (0.2 m) free, and the SBC creeps on with half of it; it
# stops when no arc has 0.1 m free even so, and backs off. Each segment ends
# one 0.05 m step of its arc check short of the free length, which ends one
# step short of the first blocked one, so the cart's outline stops between
# half the clearance plus one step (0.15 m) and half the clearance plus
# the 0.1 m of a blocked arc (0.20 m) short of the echoes: of the wall.
# Lengths in m, times in s, speeds in m/s, angles in degrees.
world: dead_end_world.yaml
duration: 20
seed: 1
log: {rate: 50}
sensors: {log: false}
modules:
  - name: sbc
    command: [./sbc_module.py, --speed, 0.5, --acceleration, 0.5, --clearance, 0.2,
              --wander-curvature, 0]
    robot: cart1
    rate: 10            # Hz
    latency: 0.02       # s
