# Parameters of the simulator (sim_node), with their defaults. The launcher and the
# launch file pass it to the node; their own settings come after it and win.
#   ros2 run sim_node sim_node --ros-args --params-file <this file>
# Copy it to change a deployment's values. A test checks it against the parameters
# the node declares.
sim_node:
  ros__parameters:
    # Seed of the world (placements, noise, kicks). Read-only: set at start only.
    seed: 0
    # Name of the simulated robot; the source id is sim/<robot_name>. Read-only: set at start
    # only.
    robot_name: 'learner'
    # frame_id of the published world models. Read-only: set at start only.
    frame_id: 'field'
    # Scenario of the next episodes: approachBall, searchBall, turnBall, dribbleBall, shootGoal,
    # shootAway, freeFromStall, goalkeeper, handcoded.
    scenario: 'goalkeeper'
    # Kicker of the learner robot: normal, strong.
    kicker: 'normal'
    # Speed of the hand-coded opponent relative to the robot limits.
    opponent_speed_factor: 0.3333333333333333
    # Simulated seconds until an episode times out; 0 uses the scenario default.
    episode_timeout: 0.0
    # Start a new episode by itself when one ends.
    auto_reset: true
    # realtime (10 Hz wall clock) or lockstep (wait for each answer).
    mode: 'realtime'
    # Simulated seconds per wall-clock second in realtime mode.
    real_time_factor: 1.0
    # Realtime: seconds of simulated time without a command before the robot stops.
    command_timeout: 0.3
    # Lockstep: wall-clock seconds to wait for a cycle's command before stopping.
    lockstep_timeout: 1.0
    # world_model subscribers to wait for before the first cycle, and in lockstep before every
    # cycle (the world-model node; 2 with a recorder that must see all).
    min_subscribers: 1
    # Also drive the robot from geometry_msgs/Twist on cmd_vel. Read-only: set at start only.
    use_cmd_vel: false
