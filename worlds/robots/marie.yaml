# The MARIE cart: a tricycle-like cart with two driven rear wheels and a
# steered front axle (trapezoidal linkage), controlled by a Philips Motion
# Controller board (three LM628 axes). Robot frame: origin on the floor at
# the midpoint of the rear axle, x forward, y left. Lengths in m, masses in
# kg, angles in degrees, rates in Hz. See docs/worlds.md for every field.
name: marie
description: MARIE cart, two driven rear wheels, trapezoid-steered front axle

# Chassis outline in the robot frame: 1.0 m long (0.2 m behind the rear
# axle to 0.8 m ahead of it) and 0.6 m wide.
shape: [[-0.2, -0.3], [0.8, -0.3], [0.8, 0.3], [-0.2, 0.3]]
shape_bottom: 0.08        # m, underside of the chassis above the floor
shape_top: 0.5            # m, top of the body

chassis:
  wheelbase: 0.65         # m, rear axle to front axle
  rear_track: 0.50        # m, between the rear wheel centres
  kingpin_track: 0.44     # m, between the two kingpin axes
  rear_wheel_radius: 0.10 # m, both driven wheels
  front_wheel_radius: 0.075 # m, steered wheels
  wheel_width: 0.04       # m
  rear_wheel_mass: 1.5    # kg each
  front_wheel_mass: 0.6   # kg each
  knuckle_offset: 0.03    # m, kingpin axis to front wheel centre
  steer_arm_length: 0.07  # m, kingpin to tie-rod ball joint
  steer_arm_angle: 18.698982804181117 # deg, atan((0.44 / 2) / 0.65): arms aim at the rear axle centre
  max_steer_angle: 45     # deg, mechanical stop of the driven knuckle
  mass: 60                # kg, chassis without wheels
  com: [0.25, 0]          # m, centre of mass in the robot frame
  com_height: 0.25        # m above the floor

# Each rear wheel has its own drive motor; frictions are at the wheel.
drive_motor:
  resistance: 1.2         # ohm, armature
  inductance: 0.0005      # H (0.5 mH)
  torque_constant: 0.06   # N m / A
  emf_constant: 0.06      # V s / rad
  rotor_inertia: 1.0e-5   # kg m^2 at the motor shaft
  gear_ratio: 16          # motor turns per wheel turn
  gear_efficiency: 0.85
  supply_voltage: 24      # V at full output
  static_friction: 0.8    # N m, breakaway
  kinetic_friction: 0.5   # N m, while turning
  viscous_friction: 0.01  # N m s / rad
  encoder_ticks: 2000     # counts per motor turn (after quadrature)

# One motor drives the steering linkage; frictions are at the knuckle.
steer_motor:
  resistance: 2.0         # ohm
  inductance: 0.001       # H (1 mH)
  torque_constant: 0.04   # N m / A
  emf_constant: 0.04      # V s / rad
  rotor_inertia: 5.0e-6   # kg m^2
  gear_ratio: 60          # motor turns per knuckle turn
  gear_efficiency: 0.7
  supply_voltage: 24      # V
  static_friction: 1.0    # N m
  kinetic_friction: 0.6   # N m
  viscous_friction: 0.05  # N m s / rad
  encoder_ticks: 2000     # counts per motor turn

# The PMC board. The PID tuning is not repeated here: the built-in tuning
# of the program applies (drives kp 160 ki 2 kd 200 il 1000 ds 4, steering
# kp 200 ki 1 kd 600 il 1000 ds 1: docs/pmc.md tells how they were tuned). To retune one cart type,
# add for example  pid: {drive: {kp: 50}, steer: {kd: 500}}.
pmc:
  clock: 8.0e6            # Hz; servo sample 2048 / clock = 256 us
  dac_bits: 12            # 12-bit DAC output (the LM628's 12-bit mode)
  position_error_limit: 2000 # ticks before "excessive position error"

# What the virtual cart believes the cart to be. Its geometry (wheelbase,
# tracks, wheel radius, steering arms, gear ratios, encoder counts) and its
# largest curvature (tan(35 deg) / wheelbase, inside what the linkage
# reaches: 1.18 left, 1.22 right, docs/plant.md) follow the chassis and the
# motors above, so that a copy of this file with another chassis stays
# consistent; give one here (wheelbase: 0.65, ...) to study a deliberate
# mismatch, which `marie check` then lists.
model:
  control_rate: 100       # Hz, control cycle
  max_speed: 1.5          # m/s
  max_acceleration: 1.0   # m/s^2
  max_curvature_rate: 2.0 # 1/(m s)
  max_steer_rate: 57.29577951308232 # deg/s (1 rad/s)
  following_error: 0.10   # m

sensors:
  # Scanning laser range finder at the front, 0.5 degree steps.
  - name: laser
    type: laser
    pose: [0.75, 0, 0.3, 0]   # x, y, z in m, yaw in deg
    fov: 180                  # deg
    beams: 361
    min_range: 0.05           # m
    max_range: 20             # m
    range_noise: 0.01         # m, standard deviation
    intensity_threshold: 0.001 # weakest return kept (reflectivity cos(i) / r^2, r in m)
    rate: 10                  # Hz
  # An exact single-ray range finder looking ahead, for reference runs.
  - name: front_range
    type: ideal
    pose: [0.8, 0, 0.2, 0]
    min_range: 0
    max_range: 10             # m
    rate: 10
  # Bumpers: one zone per side of the outline, margin 0 = touch.
  - {name: bumper_front, type: collision, zone: front, margin: 0, rate: 100}
  - {name: bumper_rear, type: collision, zone: rear, margin: 0, rate: 100}
  - {name: bumper_left, type: collision, zone: left, margin: 0, rate: 100}
  - {name: bumper_right, type: collision, zone: right, margin: 0, rate: 100}
  # Floor line detector under the chassis, between the axles.
  - name: gridline
    type: gridline
    pose: [0.3, 0, 0.02, 0]
    width: 0.1                # m, across the detector's x axis
    rate: 100
  # Transponder reader under the chassis.
  - name: transponder
    type: transponder
    pose: [0.3, 0, 0.05, 0]
    radius: 0.3               # m, detection radius
    rate: 100

# 24 Polaroid 6500 transducers, 15 degrees apart, on the body outline as
# seen from its centre, fired in 4 interleaved groups (i mod 4).
sonar_ring:
  name: sonar                 # sensors sonar0 (straight ahead) .. sonar23
  count: 24
  centre: [0.3, 0]            # m, middle of the outline
  z: 0.4                      # m
  yaw: 0                      # deg, heading of sonar0
  groups: 4
  # Hz, pings per transducer: a group listens 62 ms for echoes from 10.7 m,
  # so 4 groups cycle in 250 ms (a whole ring scan 4 times a second).
  rate: 4
  params:
    frequency: 49400          # Hz
    radius: 0.0192            # m, piston radius of the transducer
    min_range: 0.15           # m, blanking after transmit
    max_range: 10.7           # m
    threshold: -60            # dB re the echo of a perfect reflector normal at 1 m
    rays: 64                  # rays per ping
    max_reflections: 3        # specular bounces followed
    temperature: 20           # deg C
    humidity: 0.5             # relative humidity, 0..1
