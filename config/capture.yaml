# Parameters of the CaptureNodelet (ceiling_lamp_nav/CaptureNodelet, src/ros/capture_ros.cpp), loaded
# into its private namespace by launch/capture.launch. The device policy they tune (reconnects,
# stalls, controls, exposure, mode switches) is CaptureSession's (src/capture/capture_session.cpp),
# which also validates them. Topics (relative, remappable):
#   out: camera/image_raw (sensor_msgs/Image), camera/camera_info (one per image, same stamp)
#   service: camera/set_resolution (ceiling_lamp_nav/SetResolution: mode "low" or "high")
#   /diagnostics: "camera capture" (frame rate, drops, device errors, exposure, background)
#   ~low/set_camera_info, ~high/set_camera_info: camera_info_manager's calibration services

# V4L2 device node (`ls /dev/video*`, `v4l2-ctl --list-devices`). When it is missing or fails the
# nodelet keeps running, reports the error on /diagnostics and retries every reconnect_period.
device: /dev/video0
# frame_id of the image and camera_info headers (the camera's optical frame in tf: x right, y down,
# z along the optical axis, REP-103). robot.launch publishes base_link -> this frame.
frame_id: camera_optical_frame
# camera_name given to camera_info_manager (must match the name in the calibration files).
camera_name: ceiling_webcam
# Pixel formats asked of the device, in order of preference (the first the device offers is used):
# yuyv (YUYV 4:2:2, what most webcams and the paper's CPiA deliver), uyvy, grey (8-bit luminance).
# Compressed formats (MJPG) are not supported.
pixel_formats: [yuyv, uyvy, grey]
# true: publish the luminance only, as mono8, extracted in the one pass that copies the frame out of
# the driver's buffer (the paper uses only Y; saves the vision nodelet a pass). false: publish the
# device's format unchanged: yuv422_yuy2 (YUYV), yuv422 (UYVY) or mono8 (GREY).
output_mono8: true
# Number of mmap buffers the driver fills (2..32); more absorbs longer processing hiccups, fewer
# gives lower latency. Frames the driver drops show as sequence gaps on /diagnostics.
buffers: 4

# The two resolutions (paper, section II): "low" while travelling, "high" near the goal. Sizes in
# pixels (width even), frame rates in frames/s asked of the driver (0 = driver default; the paper's
# CPiA webcam gave about 6 and 3 fps). Switched at run time by camera/set_resolution: streaming stops,
# the format is set, streaming restarts (about 0.1-0.5 s on a UVC webcam).
initial_mode: low
low_width: 176
low_height: 144
low_frame_rate: 6.0
high_width: 352
high_height: 288
high_frame_rate: 3.0
# camera_calibration-format intrinsics per mode (camera_info_manager URL: package://, file://).
# A calibration made at another size with the same aspect ratio is scaled (with a warning).
camera_info_url_low: package://ceiling_lamp_nav/config/camera_low.yaml
camera_info_url_high: package://ceiling_lamp_nav/config/camera_high.yaml
# (s, max wait of a camera/set_resolution call for the camera to restart in the new mode)
mode_switch_timeout: 5.0

# Time stamps: the V4L2 buffer time when the driver stamps with CLOCK_MONOTONIC (uvcvideo does: the
# start of the frame), converted to ROS time; otherwise the dequeue time minus timestamp_latency (s).
timestamp_latency: 0.05
# (s) largest plausible least delay between the driver's stamp and the dequeue (exposure + readout
# + USB transfer of the quickest recent frame; >= timestamp_latency, <= 2). When even the least
# delayed of the last 32 frames is older than this, or stamped in the future, the driver's clock is
# offset (the classic UVC stamp bug, hundreds of ms): the offset is estimated and removed, the least
# delayed frame being given timestamp_latency; /diagnostics shows "time stamps" and the offset.
timestamp_max_latency: 0.25
# (s) no frame for this long: warning on /diagnostics; for 3x this long: the device is reopened.
frame_timeout: 2.0
# (s) period of the attempts to (re)open a missing or failed device.
reconnect_period: 1.0

# Controls set when the device opens (paper, section II): brightness to its minimum and contrast to
# its maximum, which reduce the lamps' reflections on the ceiling. false = leave the device's value.
brightness_to_min: true
contrast_to_max: true

# Exposure from the measured background brightness (paper, section II). true: auto exposure is
# switched off (V4L2_CID_EXPOSURE_AUTO = manual) and V4L2_CID_EXPOSURE_ABSOLUTE (else
# V4L2_CID_EXPOSURE) is set every frame by a damped PI law with hysteresis; false: exposure untouched.
exposure_control: true
# Exposure written at start (device units, clamped to the control's range); -1 = keep the device's.
initial_exposure: -1
# (levels 0..255) background (ceiling) luminance the controller aims at. Low enough that lamps do not
# bloom into the ceiling, high enough that the ceiling is not black noise.
exposure_target_background: 60.0
# (0..1) background = this quantile of the sampled luminance below exposure_lamp_threshold.
exposure_background_quantile: 0.5
# (levels) samples at or above this are lamps (or saturated) and are not background.
exposure_lamp_threshold: 200
# (0..1) fewer non-lamp samples than this fraction of all: the view is overexposed (exposure cut).
exposure_min_background_fraction: 0.2
# (pixels) sample every Nth pixel in u and v for the measurement (4: 1/16 of the pixels).
exposure_sample_stride: 4
# (levels) hysteresis: an adjustment stops within +-deadband of the target; a settled controller
# starts again only beyond +-resume_band. Keeps the exposure still under noise and flicker.
exposure_deadband: 6.0
exposure_resume_band: 15.0
# Gains of the PI law on log(target / background) -> log(exposure) (per frame; kp <= 1 is damped).
exposure_kp: 0.6
exposure_ki: 0.15
# Largest relative exposure change per frame (0.5: at most x1.5 or /1.5).
exposure_max_step_ratio: 0.5
# Frames skipped after a change (webcams apply a new exposure a frame or two later).
exposure_settle_frames: 1

# diagnostic_updater's own period (s) for /diagnostics ("camera capture").
diagnostic_period: 1.0
