name: t
materials:
  stone: {color: [0.5, 0.5, 0.5]}
floor:
  extent: [[0, 0], [10, 10]]
  material: stone
robots:
  - name: cart
    type: world_bad_sensor
    pose: [5, 5, 0]
