# What one robot's world model knows at one cycle (10 Hz), in the field frame.
#
# Published on `world_model` by the simulator (sim_node) and by the real-robot bridge
# (robot_bridge) alike: one type, one topic, so the two sources are interchangeable.
#
# Field frame: origin at the centre spot; +x points towards the opponent goal (the goal this
# robot scores in), +y to the left when looking along +x, z up. Positions in metres; angles in
# radians in (-pi, pi], counter-clockwise from +x; velocities in metres (radians) per second.

# Why the previous episode ended (valid in the first cycle of a new episode).
uint8 END_NONE = 0           # no episode has ended yet
uint8 END_GOAL_FOR = 1       # the ball crossed the opponent goal line between the posts
uint8 END_GOAL_AGAINST = 2   # the ball crossed the own goal line between the posts
uint8 END_TIMEOUT = 3        # the episode's time limit ran out (a truncation, not a failure)
uint8 END_RESET = 4          # reset from outside (service call, operator, referee)

std_msgs/Header header       # stamp: time the world model refers to (sim time or robot time); frame_id "field"
string source                # who produced it: "sim/<name>" or "robot/<name>"; must not change within a run
uint64 cycle                 # world-model cycle counter of the source, +1 per cycle
uint32 episode               # episode counter of the source; a new value starts a new episode
uint8 last_episode_end       # why episode (episode - 1) ended: one of END_*

# Own robot (localisation estimate).
float64 x                    # position, metres
float64 y                    # position, metres
float64 theta                # heading, radians
float64 v                    # translational velocity along the heading, metres per second
float64 omega                # rotational velocity, radians per second, counter-clockwise positive
bool stalled                 # pushing against a wall or robot while not moving
bool ball_in_fingers         # the ball sits between the fingers, in the kicker's reach
bool kick_ready              # the kicker is charged and a kick command would fire

# Ball.
bool ball_visible            # the ball is seen this cycle; the ball_* fields below are meaningless otherwise
float64 ball_x               # position, metres
float64 ball_y               # position, metres
float64 ball_vx              # velocity, metres per second
float64 ball_vy              # velocity, metres per second

# Opponents seen this cycle (those outside the field of view are absent: the model can be incomplete).
Opponent[] opponents

# Score of the current game.
uint16 goals_for             # goals this robot's team scored
uint16 goals_against         # goals this robot's team conceded
