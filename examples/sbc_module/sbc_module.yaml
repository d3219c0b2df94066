# The SBC example as a module: cart1 wanders through the hall among 20
# boxes for two minutes, driven by sbc_module.py, a process of its own that
# marie starts and runs in lockstep (examples/sbc_module/README.md). The
# same world, seed, rate, latency and arguments as examples/sbc/sbc.yaml,
# the in-process plugin. Lengths in m, times in s, speeds in m/s, angles in
# degrees (docs/scenario.md).
world: ../sbc/hall_boxes.yaml
duration: 120
seed: 1                 # the sensors' noise and, through the welcome, the wander
log: {rate: 50}
sensors: {log: false}   # no sensors.jsonl
modules:
  - name: sbc
    # Started by marie: the first word beside this file, run by the python3
    # that PATH finds (it must have pyzmq and the marie package).
    command: [./sbc_module.py, --speed, 0.5, --acceleration, 0.5, --clearance, 0.2,
              --horizon, 3, --memory, 1.5, --spread, 7.5, --wander-curvature, 0.5]
    robot: cart1
    rate: 10            # Hz
    latency: 0.02       # s, from the sonar readings to the command
    timeout: 10         # s of wall clock a tick waits for the reply
    on_fault: end       # a crash of the module ends the run as a failure
