name: t
materials:
  stone:
    color: [0.5, 0.5, 0.5]
    light_reflectivity: 1.5
floor:
  extent: [[0, 0], [10, 10]]
  material: stone
