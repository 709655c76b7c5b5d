# Parameters of the vision nodelet (ceiling_lamp_nav/VisionNodelet), loaded into its private
# namespace by launch/vision.launch. Every parameter: default, unit, meaning.
# The detector tunables (threshold ... pair_tubes) are also live-tunable through
# dynamic_reconfigure (cfg/Vision.cfg): `rosrun dynamic_reconfigure dynparam set /vision threshold 150`.
# Every parameter with its default, unit and valid range: doc/parameters.md.

# --- input -----------------------------------------------------------------------------------
queue_size: 5                 # (messages, default 5) image and camera_info queue and exact-stamp
                              # matching window; raise it for bag replay at high rates
test_processing_delay: 0.0    # (s, default 0) test only: extra time spent on every frame, a
                              # stand-in for a slow computer. A frame that a newer one overtakes
                              # while it waits is dropped as superseded (counted, announced)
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
# Area bounds from geometry: expected lamp area = length x width x fx x fy / distance^2 (rectified
# focal lengths of camera_info), from the map's lamp sizes (or lamp_length/lamp_width with
# lamp_distance) and the camera height from tf; what is not known takes the plausible_* range.
area_from_geometry: true      # (bool, default true) bounds and shape tests from the expected lamp
                              # size; false = the paper's pixel counts min_area .. recovery_min_area
min_area_factor: 0.55         # (fraction, default 0.55 = paper 3500 / 6300 px) smallest component,
                              # of the smallest expected lamp area; less of a partial lamp cannot
                              # be completed and its centroid lies up to half a lamp off
max_area_factor: 2.5          # (factor, default 2.5) largest component, times the largest expected
                              # lamp area (the thresholded blob includes the halo)
recovery_area_fraction: 0.5   # (fraction, default 0.5) a partial lamp showing at least this much of
                              # its known area is completed from the known shape
aspect_tolerance: 1.3         # (factor, default 1.3) a whole lamp's length/width must lie in the
                              # expected range widened by this factor (exit signs, skylights fail)
min_fill: 0.88                # (fraction, default 0.88) a whole lamp's area over the box of its
                              # outline (1 = rectangle, 0.75 = ellipse): blobs are no lamps
edge_slack: 2.0               # (px, default 2) slack on a whole lamp's sides in the aspect test and
                              # the size check of its reliability: soft diffuser edges and blur move
                              # each side by a pixel or so, a lot on a lamp a few px wide
pair_tubes: true              # (bool, default true) two too-small components within half a lamp
                              # width whose union has a lamp's area and shape are one lamp (two
                              # tubes with a dim gap); a cut pair only when completed (recovered)
# --- known lamp shape (partial-lamp recovery) ---------------------------------------------------
lamp_length: 1.2              # (m, default 1.2) long side of the lamps; <= 0 disables recovery;
                              # narrows the detector's size bounds only with lamp_distance
lamp_width: 0.3               # (m, default 0.3) short side of the lamps
lamp_distance: 0.0            # (m, default 0 = unknown) camera to lamp plane; without it (and
                              # without map_file) partial lamps are flagged but not recovered
map_file: ""                  # (path, default empty) when set, lamp size and ceiling_height come
                              # from this map and the camera height from tf base_frame -> the
                              # image's frame_id (at the image time when tf has it, else the latest:
                              # a rigid mount may come on /tf at a low rate; base_frame on the floor)
base_frame: base_link         # (frame, default base_link) robot frame for the camera height
odom_frame: odom              # (frame, default odom) tf odom_frame -> base_frame at the previous and
                              # current image stamps predicts the tracker's image motion (with the
                              # mount and the lamp distance); "" or no tf: image-velocity extrapolation
# --- lens: grid error map (paper's E, written by calibrate_grid) ------------------------------
error_map_url: ""             # (URL or list of URLs, default empty = camera_info only) error map
                              # file(s), file://, package:// or a path, one per resolution, e.g.
                              # [package://my_robot/calib/e_low.yaml, package://my_robot/calib/e_high.yaml]
                              # (the nodelet takes a list; the offline tools one string). A frame of
                              # a map's size is measured through E instead of camera_info's
                              # distortion; its LampArray then carries the map's ideal intrinsics
                              # ([fx, fy, cx, cy] in `intrinsics`), which localization uses instead of
                              # camera_info's P. A map that cannot be read stops the nodelet.
# --- plausible lamps: detector bounds for what is not known -----------------------------------
plausible_lamp_length_min: 0.3  # (m, default 0.3) shortest lamp when no size is known
plausible_lamp_length_max: 1.5  # (m, default 1.5) longest lamp when no size is known
plausible_lamp_width_min: 0.1   # (m, default 0.1) narrowest lamp when no size is known
plausible_lamp_width_max: 0.6   # (m, default 0.6) widest lamp when no size is known
plausible_lamp_aspect_min: 1.5  # (ratio, default 1.5) smallest length/width when no size is known;
                                # squarer blobs look like skylights (give square lamps' size)
plausible_distance_min: 1.5     # (m, default 1.5) nearest lamp plane above the camera when the
                                # distance is not known (no map + tf, no lamp_distance)
plausible_distance_max: 4.0     # (m, default 4) farthest lamp plane above the camera
# --- lamp tracker (track_id in vision/lamps) ------------------------------------------------------
tracker_gate_px: 30.0         # (px, default 30) max distance between a track's prediction and a
                              # detection for them to be the same lamp
tracker_partial_gate_px: 60.0 # (px, default 60) same for partial, unrecovered lamps
tracker_max_coast_frames: 2   # (frames, default 2) a track survives this many frames unseen
tracker_backend: lamp_tracker # (default lamp_tracker) lamp_tracker: nearest neighbour on the
                              # detections; visp_dot2: one ViSP vpDot2 per lamp on the raw image
                              # (doc/vision.md, Tracking back ends)
# --- diagnostics ---------------------------------------------------------------------------------
diagnostic_period: 1.0        # (s, default 1) period of the /diagnostics status
expected_rate_min: 5.0        # (Hz, default 5) frame rate below this is a diagnostics warning
expected_rate_max: 60.0       # (Hz, default 60) frame rate above this is a diagnostics warning
# --- test hooks -----------------------------------------------------------------------------------
debug_report_image_address: false  # (bool, default false) publish vision/frame_address
                              # (std_msgs/UInt64MultiArray [stamp ns, address of the received
                              # sensor_msgs/Image object, address of the pixels read, 1 if read in
                              # place]) for the zero-copy rostest; leave off in production
