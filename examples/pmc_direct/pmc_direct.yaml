# The pmc_direct example: the virtual cart of cart1 is detached and the
# plugin drives the three LM628 axes itself: ahead 40 000 ticks (0.785 m),
# the left knuckle to 6 000 ticks (18 degrees) at rest, an arc with the
# drives in the ratio of that turn, the steering back, ahead again
# (examples/pmc_direct/README.md). Ticks are encoder counts; 32 000 are a
# wheel turn (0.628 m), 120 000 a turn of the knuckle.
world: open_floor.yaml
duration: 20
seed: 1
log: {rate: 50}
sensors: {log: false}   # no sensors.jsonl
robots:
  cart1:
    controllers:
      - plugin: ./libpmc_direct.so
        rate: 100         # Hz: the status bits are polled every 10 ms
        args:
          moves:          # ticks from where the cart stands at the start
            - {left: 40000, right: 40000}
            - {steer: 6000}
            - {left: 64000, right: 70000}
            - {steer: 0}
            - {left: 100000, right: 106000}
          drive_speed: 20000         # ticks/s (0.39 m/s)
          drive_acceleration: 20000  # ticks/s^2
          steer_speed: 10000         # ticks/s
          steer_acceleration: 40000  # ticks/s^2
          settle: 3                  # s
          # Stiffer than the robot type's tuning, whose integration limit
          # (1000) stays below the drive train's static friction, so that the
          # axes come to rest up to 4 ticks off: here a 1-tick error with the
          # integral breaks the wheel loose, and every axis lands exactly.
          drive_filter: {kp: 1000, ki: 2, kd: 600, il: 2000, ds: 4}
          steer_filter: {kp: 1000, ki: 4, kd: 1500, il: 2000, ds: 1}
