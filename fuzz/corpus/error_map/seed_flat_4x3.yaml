image_width: 4
image_height: 3
camera_matrix:
  rows: 3
  cols: 3
  data: [4, 0, 1.5, 0, 4, 1, 0, 0, 1]
grid: {rows: 9, cols: 12, spacing: 0.05, distance: 0.6, nodes_used: 108}
error_u:
  rows: 3
  cols: 4
  data: [
    -0.0000, -0.0000, 0.0000, 0.0000,
    -0.0000, -0.0000, 0.0000, 0.0000,
    -0.0000, -0.0000, 0.0000, 0.0000
  ]
error_v:
  rows: 3
  cols: 4
  data: [
    -0.0000, -0.0000, -0.0000, -0.0000,
    0.0000, 0.0000, 0.0000, 0.0000,
    0.0000, 0.0000, 0.0000, 0.0000
  ]
