# Parameters of the world-model node, with their defaults. The launcher and the
# launch file pass it to the node; their own settings come after it and win.
#   ros2 run worldmodel_node worldmodel_node --ros-args --params-file <this file>
# Copy it to change a deployment's values. A test checks it against the parameters
# the node declares.
worldmodel_node:
  ros__parameters:
    # Source to follow: 'auto' (the first live one) or a source id.
    source: 'auto'
    # Seconds without an accepted world model before the state is stale.
    stale_timeout: 0.3
    # Metres outside the walls still accepted (localisation noise).
    field_margin: 0.3
    # Seconds an unseen ball is remembered.
    ball_memory: 1.0
    # Wall-clock seconds between diagnostics messages.
    diagnostics_period: 1.0
