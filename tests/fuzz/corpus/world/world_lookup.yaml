# Robot types found three ways from a world outside worlds/.
name: lookup
materials:
  stone: {color: [0.5, 0.5, 0.5]}
floor:
  extent: [[0, 0], [20, 20]]
  material: stone
  grid: {spacing: 1, orientation: 30}
obstacles:
  - name: clockwise
    polygon: [[10, 10], [10, 12], [13, 12], [13, 10]]
    z: [0, 2]
    material: stone
robots:
  - {name: big, type: marie, pose: [2, 2, 90]}
  - {name: small, type: world_tiny, pose: [5, 2, -45]}
  - {name: small2, type: robots/world_tiny.yaml, pose: [7, 2, 30]}
