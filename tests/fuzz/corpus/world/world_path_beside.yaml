# A world with no robots/ beside it: its types come from MARIE_PATH or the
# data folder (test_world, test_search_path).
name: path
materials:
  stone: {color: [0.5, 0.5, 0.5]}
floor:
  extent: [[0, 0], [10, 10]]
  material: stone
robots:
  - {name: big, type: marie, pose: [2, 2, 0]}
  - {name: small, type: world_tiny, pose: [5, 5, 0]}
