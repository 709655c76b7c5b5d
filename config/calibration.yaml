# Parameters of ceiling_lamp_nav/CalibrationNodelet (calibrate.launch): live grid calibration,
# the paper's section III-A. Every parameter: default, unit, meaning.
rows: 8                       # (lines, default 8) horizontal dark lines of the grid (paper: 8)
cols: 12                      # (lines, default 12) vertical dark lines of the grid (paper: 12)
spacing: 0.0                  # (m, required) line spacing S; 0 refuses to start
distance: 0.0                 # (m, required) camera to board Z (board fronto-parallel); 0 refuses
max_images: 10                # (views, default 10) good views kept per resolution; when full, a
                              # view with at least as many nodes replaces the poorest kept one
min_nodes: 12                 # (nodes, default 12) fewer found: the view is not kept (the core's
                              # GridCalibrationOptions::min_nodes, same meaning)
detect_rate: 2.0              # (Hz, default 2) at most this many frames a second go to the grid
                              # detector (a worker thread); the others are skipped, so the
                              # camera's rate is kept whatever detection costs. detectGrid takes
                              # 60-90 ms at 640x480 here: 2 Hz is under a fifth of one core and
                              # still follows a hand-held board
calibrate_period: 5.0         # (s, default 5) the kept views are calibrated again (from their
                              # nodes, calibrateDetections, without the ViSP fit) at most this
                              # often, for the running residuals on calibration/status and the
                              # error vectors; 10 views at 640x480 took 2-2.5 s here, so 5 s
                              # leaves the worker half its time or more for the live frames
arrow_scale: 10.0             # (factor, default 10) error vectors drawn this many times their
                              # length (calibration/image and calibration/nodes)
error_map_path: ""            # (path, default $ROS_HOME/ceiling_lamp_nav/error_map_{size}.yaml)
                              # where calibrate/save writes E; {size} becomes WIDTHxHEIGHT (one
                              # file per resolution; required in the path when views of several
                              # resolutions are kept)
plumb_bob_path: ""            # (path, default $ROS_HOME/ceiling_lamp_nav/camera_plumb_bob_{size}.yaml)
                              # the plumb_bob fit of the same nodes, camera_calibration YAML
visp_camera_path: ""          # (path, default $ROS_HOME/ceiling_lamp_nav/camera_visp_{size}.xml)
                              # ViSP's one-coefficient model of the same nodes (vpXmlParserCamera)
diagnostic_period: 1.0        # (s, default 1) /diagnostics period
