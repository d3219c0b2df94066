name: t
materials:
  stone: {friction: 0.5}
floor:
  extent: [[0, 0], [10, 10]]
  material: stone
