# The hall of worlds/hall.yaml with 20 boxes at random free places and one
# MARIE cart, written by tests/examples/hall_boxes.c from seed 1.
# Lengths in m, angles in degrees; every field is described in docs/worlds.md.
name: hall_boxes_1
description: industrial hall with 20 random boxes

materials:
  concrete: {sound_reflectivity: 0.9, sound_roughness: 0.1, light_reflectivity: 0.6, friction: 0.9, color: [0.6, 0.6, 0.58]}
  floor:    {sound_reflectivity: 0.8, sound_roughness: 0.2, light_reflectivity: 0.4, friction: 0.8, color: [0.45, 0.45, 0.42]}
  steel:    {sound_reflectivity: 0.97, sound_roughness: 0.05, light_reflectivity: 0.5, friction: 0.5, color: [0.35, 0.45, 0.55]}
  paint:    {sound_reflectivity: 0.9, sound_roughness: 0.1, light_reflectivity: 0.7, friction: 0.6, color: [0.85, 0.6, 0.15]}
  glass:    {sound_reflectivity: 0.95, sound_roughness: 0.0, light_reflectivity: 0.05, friction: 0.4, color: [0.7, 0.85, 0.9]}
  wood:     {sound_reflectivity: 0.6, sound_roughness: 0.3, light_reflectivity: 0.5, friction: 0.7, color: [0.55, 0.38, 0.2]}
  oil:      {sound_reflectivity: 0.8, sound_roughness: 0.05, light_reflectivity: 0.3, friction: 0.2, color: [0.2, 0.18, 0.12]}

floor:
  extent: [[-15, -10], [15, 10]]
  material: floor
  regions:
    - {name: oil, material: oil, polygon: [[-2, -6], [1, -6], [1.5, -4.5], [-2, -4]]}

obstacles:
  # Outer walls, 0.3 m thick, 4 m high.
  - {name: wall_south, polygon: [[-15, -10], [15, -10], [15, -9.7], [-15, -9.7]], z: [0, 4], material: concrete}
  - {name: wall_north, polygon: [[-15, 9.7], [15, 9.7], [15, 10], [-15, 10]], z: [0, 4], material: concrete}
  - {name: wall_west, polygon: [[-15, -9.7], [-14.7, -9.7], [-14.7, 9.7], [-15, 9.7]], z: [0, 4], material: concrete}
  - {name: wall_east, polygon: [[14.7, -9.7], [15, -9.7], [15, 9.7], [14.7, 9.7]], z: [0, 4], material: concrete}
  # Pillars, 0.5 m square, 3 m high.
  - {name: pillar1, polygon: [[-7.75, -5.25], [-7.25, -5.25], [-7.25, -4.75], [-7.75, -4.75]], z: [0, 3], material: concrete}
  - {name: pillar2, polygon: [[-0.25, -5.25], [0.25, -5.25], [0.25, -4.75], [-0.25, -4.75]], z: [0, 3], material: concrete}
  - {name: pillar3, polygon: [[7.25, -5.25], [7.75, -5.25], [7.75, -4.75], [7.25, -4.75]], z: [0, 3], material: concrete}
  - {name: pillar4, polygon: [[-7.75, 4.75], [-7.25, 4.75], [-7.25, 5.25], [-7.75, 5.25]], z: [0, 3], material: concrete}
  - {name: pillar5, polygon: [[-0.25, 4.75], [0.25, 4.75], [0.25, 5.25], [-0.25, 5.25]], z: [0, 3], material: concrete}
  - {name: pillar6, polygon: [[7.25, 4.75], [7.75, 4.75], [7.75, 5.25], [7.25, 5.25]], z: [0, 3], material: concrete}
  # Machines of different heights; the press is L-shaped (concave).
  - {name: lathe, polygon: [[8, -8.5], [11, -8.5], [11, -7], [8, -7]], z: [0, 1.2], material: steel}
  - {name: press, polygon: [[-12, 6], [-9, 6], [-9, 7], [-11, 7], [-11, 9], [-12, 9]], z: [0, 2.5], material: steel}
  - {name: conveyor, polygon: [[2, -2], [9, -2], [9, -1.4], [2, -1.4]], z: [0, 0.9], material: steel}
  - {name: cabinet, polygon: [[12, -3], [14, -3], [14, -2.4], [12, -2.4]], z: [0, 2], material: paint}
  - {name: crate, polygon: [[-4, -8], [-3.2, -8.3], [-2.9, -7.5], [-3.7, -7.2]], z: [0, 0.4], material: wood}
  # A glass partition in front of the offices: nearly invisible to the laser.
  - {name: glass_wall, polygon: [[10, 2], [14.7, 2], [14.7, 2.05], [10, 2.05]], z: [0, 3], material: glass}
  # A table: its top 0.70..0.75 m, above the carts, on four legs.
  - {name: table_top, polygon: [[-3, 6.5], [-1, 6.5], [-1, 7.5], [-3, 7.5]], z: [0.70, 0.75], material: wood}
  - {name: table_leg1, polygon: [[-3, 6.5], [-2.95, 6.5], [-2.95, 6.55], [-3, 6.55]], z: [0, 0.70], material: wood}
  - {name: table_leg2, polygon: [[-1.05, 6.5], [-1, 6.5], [-1, 6.55], [-1.05, 6.55]], z: [0, 0.70], material: wood}
  - {name: table_leg3, polygon: [[-1.05, 7.45], [-1, 7.45], [-1, 7.5], [-1.05, 7.5]], z: [0, 0.70], material: wood}
  - {name: table_leg4, polygon: [[-3, 7.45], [-2.95, 7.45], [-2.95, 7.5], [-3, 7.5]], z: [0, 0.70], material: wood}

  # 20 boxes at random free places (tests/examples/hall_boxes.c, seed 1).
  - {name: box1, polygon: [[-1.1010, 0.1522], [-0.9059, 0.7342], [-1.3527, 0.8841], [-1.5479, 0.3021]], z: [0, 0.842], material: wood}
  - {name: box2, polygon: [[-1.3837, -4.6022], [-1.1911, -4.3389], [-1.9163, -3.8082], [-2.1090, -4.0715]], z: [0, 0.952], material: steel}
  - {name: box3, polygon: [[-11.5780, 4.0033], [-11.5345, 4.6661], [-11.9270, 4.6918], [-11.9704, 4.0290]], z: [0, 1.125], material: concrete}
  - {name: box4, polygon: [[1.7263, -6.9384], [2.2877, -6.6742], [1.9760, -6.0117], [1.4145, -6.2758]], z: [0, 0.622], material: paint}
  - {name: box5, polygon: [[-0.4093, 1.9063], [-0.3923, 2.3030], [-1.1855, 2.3371], [-1.2026, 1.9404]], z: [0, 1.015], material: wood}
  - {name: box6, polygon: [[9.8972, 5.6888], [9.9366, 6.2202], [9.5795, 6.2467], [9.5401, 5.7153]], z: [0, 0.958], material: concrete}
  - {name: box7, polygon: [[-5.3567, -1.1823], [-5.0790, -1.0185], [-5.2664, -0.7009], [-5.5441, -0.8647]], z: [0, 1.155], material: concrete}
  - {name: box8, polygon: [[-2.4703, -1.5547], [-2.1727, -1.3562], [-2.4398, -0.9557], [-2.7375, -1.1542]], z: [0, 0.856], material: wood}
  - {name: box9, polygon: [[2.7222, 0.9924], [3.0726, 1.7075], [2.7623, 1.8595], [2.4120, 1.1444]], z: [0, 0.800], material: steel}
  - {name: box10, polygon: [[11.7266, 3.4656], [12.4183, 3.9634], [12.2141, 4.2472], [11.5224, 3.7493]], z: [0, 0.898], material: paint}
  - {name: box11, polygon: [[11.7565, 7.6463], [11.9274, 8.0622], [11.3477, 8.3004], [11.1768, 7.8845]], z: [0, 0.857], material: concrete}
  - {name: box12, polygon: [[2.5989, 3.2493], [3.0476, 3.4358], [2.7525, 4.1456], [2.3039, 3.9592]], z: [0, 1.060], material: steel}
  - {name: box13, polygon: [[-8.7590, 2.8680], [-8.5089, 3.6364], [-9.3618, 3.9140], [-9.6119, 3.1456]], z: [0, 1.017], material: wood}
  - {name: box14, polygon: [[-8.9600, -7.8781], [-8.4534, -7.2303], [-9.1331, -6.6987], [-9.6397, -7.3466]], z: [0, 0.919], material: concrete}
  - {name: box15, polygon: [[4.9420, 5.5730], [5.2860, 5.7085], [4.9947, 6.4478], [4.6508, 6.3123]], z: [0, 0.930], material: wood}
  - {name: box16, polygon: [[-0.0872, -2.8786], [0.1796, -2.3669], [-0.5143, -2.0052], [-0.7810, -2.5168]], z: [0, 1.128], material: steel}
  - {name: box17, polygon: [[-4.7550, 5.4389], [-4.1632, 5.7132], [-4.5044, 6.4494], [-5.0962, 6.1751]], z: [0, 0.679], material: concrete}
  - {name: box18, polygon: [[-5.0349, -4.7326], [-4.9382, -4.1955], [-5.7397, -4.0512], [-5.8364, -4.5882]], z: [0, 0.986], material: concrete}
  - {name: box19, polygon: [[-7.6464, 1.2360], [-7.3462, 1.4400], [-7.7783, 2.0758], [-8.0785, 1.8718]], z: [0, 0.729], material: steel}
  - {name: box20, polygon: [[6.5980, 1.9041], [6.8257, 2.6353], [6.4570, 2.7501], [6.2294, 2.0189]], z: [0, 1.046], material: steel}

robots:
  - {name: cart1, type: marie, pose: [-10.0000, -2.0000, 0.0000]}
