# All lamps measured in one image; header is the image's header.
std_msgs/Header header
Lamp[] lamps
