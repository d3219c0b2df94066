materials:
  stone: {color: [1, 1, 1]}
floor:
  extent: [[0, 0], [1, 1]]
  material: stone
obstacles:
robots: ~
