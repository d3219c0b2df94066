name: slippy
drive_motor:
  static_friction: 0.5
  kinetic_friction: 0.9
