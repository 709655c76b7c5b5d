# All lamps measured in one image; header is the image's header.
std_msgs/Header header
Lamp[] lamps
# [fx, fy, cx, cy] (px) of the pixel frame of every lamp's u, v, theta, length and width, when
# the vision nodelet measured them through a grid error map (~error_map_url; its ideal pinhole
# intrinsics). Empty: the frame of camera_info's projection matrix P (the contract's frame).
float64[] intrinsics
