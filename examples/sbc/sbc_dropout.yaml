# The SBC example with the ring's five forward transducers dropped out
# (docs/faults.md): the same cart, world, seed and wander as sbc.yaml, but
# sonar22, sonar23, sonar0, sonar1 and sonar2 return nothing for the whole
# run, so that the SBC sees an obstacle ahead only when a side transducer
# does: it drives closer to what it meets (examples/sbc/README.md).
# Lengths in m, times in s, speeds in m/s, angles in degrees
# (docs/scenario.md).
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
          avoid: true
          speed: 0.5      # m/s
          acceleration: 0.5 # m/s^2
          clearance: 0.2  # m kept free around the outline
          horizon: 3      # m of each arc checked
          memory: 1.5     # s an echo is remembered
          spread: 7.5     # degrees either side of a transducer's axis
          wander_curvature: 0.5 # 1/m
faults:                   # from t = 0 (at: 0), for ever (no until)
  - {robot: cart1, target: sonar22, kind: dropout}
  - {robot: cart1, target: sonar23, kind: dropout}
  - {robot: cart1, target: sonar0, kind: dropout}
  - {robot: cart1, target: sonar1, kind: dropout}
  - {robot: cart1, target: sonar2, kind: dropout}
