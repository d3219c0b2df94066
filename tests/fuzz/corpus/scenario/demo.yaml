# The default scenario: two MARIE carts in the industrial hall.
# cart1 drives east, turns a quarter circle to the left and drives north;
# cart2 drives north until its front bumper meets the north wall, then backs
# off. Both carry the 24-transducer sonar ring, the laser and the detectors of
# worlds/robots/marie.yaml. Fields: docs/scenario.md. Lengths m, speeds m/s,
# angles degrees, times s.
world: hall.yaml
duration: 30
seed: 1
physics: {rate: 1000}
log: {rate: 50}
frames: {rate: 10, size: [640, 480], view: chase, robot: cart1}
sensors: {log: true, echoes: false}
robots:
  cart1:
    # The plant's left rear wheel is 1 % larger than the control model
    # believes: dead reckoning drifts to the right, as it would on the cart.
    plant: {rear_left_wheel_radius: 0.101}
    script:
      - {at: 0, bicycle: {length: 4, velocity: 0.5, acceleration: 0.25, curvature: 0}}
      - {at: 9, bicycle: {length: 3.14, velocity: 0.4, acceleration: 0.25, curvature: 0.5}}
      - {at: 18, bicycle: {length: 3, velocity: 0.5, acceleration: 0.25, curvature: 0}}
      - {on: bumper, reset: true, bicycle: {length: 0.3, velocity: -0.2, acceleration: 0.2, curvature: 0}}
  cart2:
    script:
      - {at: 0, bicycle: {length: 10, velocity: 0.6, acceleration: 0.3, curvature: 0}}
      # The reset at contact is refused while the bumper is pressed; backing
      # away is allowed, and once free the exception is cleared.
      - {on: bumper, reset: true, bicycle: {length: 0.3, velocity: -0.2, acceleration: 0.2, curvature: 0}}
      - {on: segment_complete, reset: true}
