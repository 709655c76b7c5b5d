# Parameters of the vision nodelet (ceiling_lamp_nav/VisionNodelet), loaded into its private
# namespace by launch/vision.launch. Every parameter: default, unit, meaning.
# The detector tunables (threshold ... border_margin) are also live-tunable through
# dynamic_reconfigure (cfg/Vision.cfg): `rosrun dynamic_reconfigure dynparam set /vision threshold 150`.
# Every parameter with its default, unit and valid range: doc/parameters.md.

# --- input -----------------------------------------------------------------------------------
queue_size: 5                 # (messages, default 5) image and camera_info queue and exact-stamp
                              # matching window; raise it for bag replay at high rates
# --- lamp detector (dynamic_reconfigure) ----------------------------------------------------
threshold: 160                # (grey level 1..255, default 160) fixed luminance threshold, used
                              # when adaptive_threshold is false
adaptive_threshold: true      # (bool, default true) threshold = background + adaptive_offset
adaptive_offset: 70.0         # (grey levels, default 70) above the measured background brightness
adaptive_min: 60              # (grey level, default 60) lowest adaptive threshold
adaptive_max: 230             # (grey level, default 230) highest adaptive threshold
reference_width: 352.0        # (px, default 352) image width the areas below are given for; they
                              # scale with (width / reference_width)^2
min_area: 3500.0              # (px at reference width, default 3500) smaller bright components are
                              # reflections (paper: lamps ~6300 px at 352x288)
max_area: 40000.0             # (px at reference width, default 40000) larger ones are not lamps
recovery_min_area: 4000.0     # (px at reference width, default 4000) a partial lamp with more
                              # visible pixels is completed from the known lamp shape
morphology_radius: 1          # (px, default 1) erosion then dilation radius; 0 = off
border_margin: 1.0            # (px, default 1) a component this close to the image border or the
                              # edge of the valid undistorted region is marked partial
# --- known lamp shape (partial-lamp recovery) ---------------------------------------------------
lamp_length: 1.2              # (m, default 1.2) long side of the lamps; <= 0 disables recovery
lamp_width: 0.3               # (m, default 0.3) short side of the lamps
lamp_distance: 0.0            # (m, default 0 = unknown) camera to lamp plane; without it (and
                              # without map_file) partial lamps are flagged but not recovered
map_file: ""                  # (path, default empty) when set, lamp size and ceiling_height come
                              # from this map and the camera height from tf base_frame -> the
                              # image's frame_id at the image time (base_frame on the floor)
base_frame: base_link         # (frame, default base_link) robot frame for the camera height
# --- lamp tracker (track_id in vision/lamps) ------------------------------------------------------
tracker_gate_px: 30.0         # (px, default 30) max distance between a track's prediction and a
                              # detection for them to be the same lamp
tracker_partial_gate_px: 60.0 # (px, default 60) same for partial, unrecovered lamps
tracker_max_coast_frames: 2   # (frames, default 2) a track survives this many frames unseen
# --- diagnostics ---------------------------------------------------------------------------------
diagnostic_period: 1.0        # (s, default 1) period of the /diagnostics status
expected_rate_min: 5.0        # (Hz, default 5) frame rate below this is a diagnostics warning
expected_rate_max: 60.0       # (Hz, default 60) frame rate above this is a diagnostics warning
# --- test hooks -----------------------------------------------------------------------------------
debug_report_image_address: false  # (bool, default false) publish vision/frame_address
                              # (std_msgs/UInt64MultiArray [stamp ns, address of the received
                              # sensor_msgs/Image object, address of the pixels read, 1 if read in
                              # place]) for the zero-copy rostest; leave off in production
