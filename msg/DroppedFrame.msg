# A camera frame the vision nodelet received but did not process (an extension of the contract,
# published on vision/dropped): header is the image's header, so that a consumer waiting for that
# image's vision/lamps (the replay player's lock-step, a recorder) knows at once that none will come.
std_msgs/Header header
# Why, one of: "bad encoding", "malformed image", "bad camera_info", "size differs from camera_info",
# "detector error", "superseded" (a newer image arrived while this one waited: processing is
# slower than the camera) (the same names as the vision nodelet's /diagnostics "Dropped: ..." counters).
string cause
# The full reason, as logged (e.g. "encoding 'bayer_rggb8' is not supported").
string reason
