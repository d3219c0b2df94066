# The trajectory example as a module: cart1 of the yard follows five
# waypoints past the posts, driven by trajectory_module, a program of its
# own that marie starts and runs in lockstep over the module protocol
# (docs/protocol.md), and stops on the last one. Lengths in m, times in s,
# speeds in m/s (docs/scenario.md).
world: ../trajectory/yard.yaml
duration: 40
seed: 1
sensors: {log: false}   # no sensors.jsonl
modules:
  - name: traj
    # The program beside this file; the waypoints are X,Y in m.
    command: [./trajectory_module, --speed, 0.6, --acceleration, 0.5, --lookahead, 1.2,
              "-4,0", "-2,1.2", "0,1", "3,0", "5,1.5"]
    robot: cart1
    rate: 20            # Hz
    latency: 0.02       # s, from reading the cart's pose to commanding it
    timeout: 10         # s of wall clock a tick waits for the reply
    on_fault: end
