# Parameters of the robot bridge, with their defaults. Start the bridge with it as below.
#   ros2 run robot_bridge robot_bridge --ros-args --params-file <this file>
# Copy it to change a deployment's values. A test checks it against the parameters
# the node declares.
robot_bridge:
  ros__parameters:
    # The robot's IP address or host name. Read-only: set at start only.
    robot_address: '127.0.0.1'
    # The robot's UDP port. Read-only: set at start only.
    robot_port: 7401
    # Local address to listen on (0.0.0.0: every interface). Read-only: set at start only.
    local_address: '127.0.0.1'
    # Local UDP port the robot sends to. Read-only: set at start only.
    local_port: 7400
    # Name of the robot; the source id is robot/<robot_name>. Read-only: set at start only.
    robot_name: 'learner'
    # frame_id of the world models. Read-only: set at start only.
    frame_id: 'field'
    # Seconds without a command before the robot is sent stop commands.
    command_timeout: 0.3
    # Seconds without a world model before the link is reported stale.
    link_timeout: 0.5
    # Wall-clock seconds between diagnostics messages.
    diagnostics_period: 1.0
