# Parameters of ceiling_lamp_nav/ImageSequenceNodelet: a camera made of image files (or, with no
# files, synthetic ceiling frames). Every parameter: default, unit, meaning.
files: []                     # (list of paths, default empty) images published in this order
pattern: ""                   # (glob, default empty) e.g. /data/ceiling/*.png, sorted, appended
                              # to files; with neither, synthetic frames are published
camera_info_file: ""          # (path, default empty) camera_calibration YAML (or ViSP's camera
                              # XML, *.xml: vpXmlParserCamera, kud = k1) published as
                              # camera_info; empty: a distortion-free model (focal_px)
focal_px: 0.0                 # (px, default 0 = 0.8 x width) focal length without camera_info_file
encoding: mono8               # (string, default mono8) mono8, yuv422, yuv422_yuy2, rgb8 or bgr8
row_padding: 0                # (bytes, default 0) extra bytes per row (step > width x bpp)
frame_id: camera_optical_frame  # (frame, default camera_optical_frame) header.frame_id
rate: 10.0                    # (Hz, default 10) publishing rate
loop: false                   # (bool, default false) start again after the last file
max_frames: 0                 # (frames, default 0 = no limit) stop after this many frames
wait_for_subscribers: false   # (bool, default false) publish only once camera/image_raw has a
                              # subscriber (no frame lost at start-up)
seed: 1                       # (integer, default 1) noise seed of the synthetic frames
synthetic_width: 352          # (px, default 352) synthetic frame size
synthetic_height: 288         # (px, default 288)
synthetic_speed: 9.0          # (px per frame, default 9) scroll speed of the synthetic ceiling
synthetic_noise: 2.0          # (grey levels, default 2) sensor noise of the synthetic frames
report_address: false         # (bool, default false) publish ~published_address
                              # (std_msgs/UInt64MultiArray [stamp ns, address of the published
                              # sensor_msgs/Image object, address of its pixels, 0]) for the
                              # zero-copy rostest
