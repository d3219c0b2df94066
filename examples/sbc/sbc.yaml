# The SBC example: cart1 wanders through the hall among 20 boxes for two
# minutes; the sonar ring keeps it off everything (examples/sbc/README.md).
# The one seed drives the sensors' noise and the wander. Lengths in m,
# times in s, speeds in m/s, angles in degrees (docs/scenario.md).
world: hall_boxes.yaml
duration: 120
seed: &seed 1
log: {rate: 50}
sensors: {log: false}   # no sensors.jsonl
robots:
  cart1:
    controllers:
      - plugin: ./libsbc.so
        rate: 10          # Hz
        latency: 0.02     # s, from the sonar readings to the command
        args:
          seed: *seed     # the wander's stream
          avoid: true     # false: the SBC off (sbc_off.yaml)
          speed: 0.5      # m/s
          acceleration: 0.5 # m/s^2
          clearance: 0.2  # m kept free around the outline
          horizon: 3      # m of each arc checked
          memory: 1.5     # s an echo is remembered
          spread: 7.5     # degrees either side of a transducer's axis
          wander_curvature: 0.5 # 1/m
