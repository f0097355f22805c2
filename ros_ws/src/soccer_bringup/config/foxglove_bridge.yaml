# Parameters of the Foxglove bridge, with their defaults. Start the bridge with it as below.
#   ros2 run soccer_bringup foxglove_bridge --ros-args --params-file <this file>
# Copy it to change a deployment's values. A test checks it against the parameters
# the node declares.
foxglove_bridge:
  ros__parameters:
    # Address to listen on (0.0.0.0: every interface). Read-only: set at start only.
    address: '127.0.0.1'
    # TCP port of the WebSocket. Read-only: set at start only.
    port: 8765
    # Topics to forward; empty: every topic. Read-only: set at start only.
    topics: []
    # Regular expressions; a forwarded topic matches one as a whole (absolute name). Read-only:
    # set at start only.
    topic_whitelist: ['.*']
