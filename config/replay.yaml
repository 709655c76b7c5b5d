# replay_player (launch/replay.launch): plays a bag into the stack in lock-step with its outputs.
# Topic names are relative (resolved in the player's namespace); bag topics match with or
# without a leading '/'. replay.launch sets bag, rate, publish_ground_truth, wait_for_node,
# required_topics, wait_for_subscribers and sync_topics from its arguments.

# bag: ""                     # (path) bag to play; required
rate: 1.0                     # (bag s per wall s) playback speed; <= 0: as fast as lock-step allows
publish_ground_truth: false   # (bool) also publish the bag's ground_truth/* topics (for recording and scoring)
input_topics: [camera/image_raw, camera/camera_info, joint_states, odom, tf, tf_static]  # topics played from the bag
image_topic: camera/image_raw # the lock-stepped topic: an image is published only once the previous one's outputs came
required_topics: [camera/image_raw, camera/camera_info]  # the bag must hold these (else exit 1 naming them)
wait_for_subscribers: [camera/image_raw, camera/camera_info]  # play only once each has a subscriber (topics not in the bag are skipped)
sync_topics: [vision/lamps]   # outputs expected once per image with the image's stamp (first field a std_msgs/Header)
drop_topics: [vision/dropped] # announcements of dropped images (image's header): such an image is answered at once, no sync_timeout wait
wait_for_node: ""             # (node name) play only once this node (the recorder) subscribes to every sync topic; "" = none
wait_timeout: 60.0            # (wall s) to wait for subscribers/publishers/recorder; then exit 2 naming what is missing
sync_timeout: 5.0             # (wall s) to wait for one image's outputs; then a warning and the next image
max_consecutive_missing: 5    # this many images in a row without outputs: the stack is broken, exit 3 (0 = never)
settle_time: 0.5              # (wall s) pause between "all connected" and the first message (third-party connections)
linger_time: 0.5              # (wall s) pause after the last outputs, before exiting (recorders receive them)
clock_period: 0.01            # (sim s) /clock interval while waiting for the next bag message
odom_frame: odom              # transforms whose child is this frame (a recorded map -> odom) are not played
