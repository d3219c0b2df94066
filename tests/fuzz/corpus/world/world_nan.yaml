name: t
materials:
  stone: {color: [0.5, 0.5, 0.5]}
floor:
  extent: [[0, 0], [10, 10]]
  material: stone
obstacles:
  - name: box
    polygon: [[1, 1], [2, 1], [2, 2], [1, 2]]
    z: [0, .nan]
    material: stone
