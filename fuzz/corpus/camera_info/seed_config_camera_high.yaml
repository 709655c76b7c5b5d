# Intrinsics of the ceiling webcam at the HIGH resolution (352x288), camera_calibration format
# (as written by `rosrun camera_calibration cameracalibrator.py`; read by camera_info_manager).
# These are the simulator's reference lens (a cheap wide-angle webcam): replace them with your own
# camera's calibration (keep the file name or set ~camera_info_url_high).
image_width: 352
image_height: 288
camera_name: ceiling_webcam
camera_matrix:
  rows: 3
  cols: 3
  data: [330.0, 0.0, 175.5, 0.0, 330.0, 143.5, 0.0, 0.0, 1.0]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [-0.28, 0.07, 0.0, 0.0, 0.0]
rectification_matrix:
  rows: 3
  cols: 3
  data: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
# P: a smaller focal length than K so that the rectified image keeps the wide field of view.
projection_matrix:
  rows: 3
  cols: 4
  data: [285.0, 0.0, 175.5, 0.0, 0.0, 285.0, 143.5, 0.0, 0.0, 0.0, 1.0, 0.0]
