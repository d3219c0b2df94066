# Straight into the east wall; on the bumper, reset and back off.
world: run_world.yaml
duration: 25
log: {rate: 50}
robots:
  cart:
    script:
      - {at: 0, bicycle: {length: 12, velocity: 0.6, acceleration: 0.3, curvature: 0}}
      - {on: bumper, reset: true, bicycle: {length: 0.3, velocity: -0.2, acceleration: 0.2, curvature: 0}}
      # The reset at contact is refused while the bumper is still pressed;
      # once backed off, clear it.
      - {on: segment_complete, reset: true}
