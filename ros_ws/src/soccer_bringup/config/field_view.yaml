# Parameters of the field view, with their defaults. The launcher and the
# launch file pass it to the node; their own settings come after it and win.
#   ros2 run worldmodel_node field_view --ros-args --params-file <this file>
# Copy it to change a deployment's values. A test checks it against the parameters
# the node declares.
field_view:
  ros__parameters:
    # Seconds an unseen ball is still drawn (faint) where it is believed.
    ball_memory: 1.0
    # Most world models drawn per wall-clock second (the newest is drawn, those in
    # between skipped); 0: every one. For lockstep, which runs many times faster than 10 Hz.
    max_rate: 0.0
