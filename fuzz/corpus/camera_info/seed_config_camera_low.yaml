# Intrinsics of the ceiling webcam at the LOW resolution (176x144), camera_calibration format.
# The high-resolution calibration (camera_high.yaml) scaled by 0.5 with the pixel-centre
# convention u' + 0.5 = (u + 0.5) / 2: f' = f / 2, c' = (c + 0.5) / 2 - 0.5; the distortion
# coefficients act on normalized coordinates and do not change. Replace with a calibration made at
# this resolution when the camera bins differently (or set ~camera_info_url_low).
image_width: 176
image_height: 144
camera_name: ceiling_webcam
camera_matrix:
  rows: 3
  cols: 3
  data: [165.0, 0.0, 87.5, 0.0, 165.0, 71.5, 0.0, 0.0, 1.0]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [-0.28, 0.07, 0.0, 0.0, 0.0]
rectification_matrix:
  rows: 3
  cols: 3
  data: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
projection_matrix:
  rows: 3
  cols: 4
  data: [142.5, 0.0, 87.5, 0.0, 0.0, 142.5, 71.5, 0.0, 0.0, 0.0, 1.0, 0.0]
