# demo_monitor (launch/demo.launch): prints what the stack does and ends the demo when the tour is
# over. Times in sim seconds unless marked wall.
max_duration: 0.0      # (s) end after this much sim time from the first frame; 0 = no limit
idle_timeout: 5.0      # (wall s) end when no new vision/lamps came for this long (the simulator stopped)
stop_after: 3.0        # (s) end when ground_truth/pose stood still this long after having moved (tour done); 0 = off
print_period: 2.0      # (s) interval of the progress lines
max_pose_error: 1.0    # (m) a larger position error against ground truth marks the run failed (exit 1)
verbose_frames: false  # print every frame's lamps (otherwise only when the lamps in view change, vision-only)
status_file: ""        # write the exit status and the summary line to this file ("" = none)
