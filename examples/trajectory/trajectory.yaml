# The trajectory example: cart1 of the yard follows seven waypoints that
# wind past the posts, in bicycle segments from its dead-reckoned pose, and
# stops on the last one (examples/trajectory/README.md). Lengths in m,
# times in s, speeds in m/s (docs/scenario.md).
world: yard.yaml
duration: 40
seed: 1
log: {rate: 100}        # Hz: ground truth every 6 mm at 0.6 m/s, for the misses
sensors: {log: false}   # no sensors.jsonl
robots:
  cart1:
    controllers:
      - plugin: ./libtrajectory.so
        rate: 20          # Hz
        latency: 0.02     # s, from reading the cart's pose to commanding it
        args:
          waypoints: [[-4, 0], [-2, 1.2], [0, 1], [3, 0], [5, 1.5], [4.5, 4], [1, 4.2]]  # m
          speed: 0.6      # m/s
          acceleration: 0.5  # m/s^2
          lookahead: 1.2  # m
          commit: 0.3     # m
          tolerance: 0.05 # m
