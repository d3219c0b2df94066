name: t
materials:
  stone: {color: [0.5, 0.5, 0.5]}
floor:
  extent: [[0, 0], [10, 10]]
  material: stone
obstacles:
  - name: box
    polygon: [[1, 1], [2, 1], [2, 2], [1, 2]]
    z: [0, 1]
    material: stone
  - name: shelf
    polygon: [[4, 4], [6, 4], [6, 6], [4, 6]]
    z: [0.6, 0.7]
    material: stone
robots:
  - name: cart
    type: marie
    pose: [2.5, 1.5, 0]
  - name: under_shelf
    type: marie
    pose: [4.5, 5, 0]
