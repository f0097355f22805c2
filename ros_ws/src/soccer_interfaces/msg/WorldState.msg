# The learner's view of one world-model cycle: validated, tracked and turned into egocentric
# features by worldmodel_node. Published on `world_state`, one per accepted `world_model` cycle,
# plus one with valid=false and stale=true when the input falls silent.
#
# Egocentric features: distances in metres from the robot's centre; angles in radians in
# (-pi, pi] relative to the robot's heading, 0 straight ahead, positive to the left.

# Event bits of `events` (several can be set in the same cycle).
uint16 EVENT_NONE = 0
uint16 EVENT_GOAL_FOR = 1            # a goal was scored in this cycle
uint16 EVENT_GOAL_AGAINST = 2        # a goal was conceded in this cycle
uint16 EVENT_EPISODE_START = 4       # this cycle is the first of a new episode
uint16 EVENT_SOURCE_CHANGED = 8      # this cycle comes from another source than the previous one
uint16 EVENT_TIMEOUT = 16            # the previous episode ended by its time limit
uint16 EVENT_STALE_END = 32          # input is flowing again after a stale gap

std_msgs/Header header               # stamp copied from the world model it was computed from
string source                        # the world model's source
uint64 cycle                         # the world-model cycle it was computed from (commands answer it)
uint32 episode                       # the source's episode counter
bool valid                           # false: nothing below may be acted on or learned from
bool stale                           # no world model arrived for the stale timeout (0.3 s)
uint16 events                        # EVENT_* bits

# Own robot.
float64 x                            # field frame, metres (for wall-distance style features)
float64 y                            # field frame, metres
float64 theta                        # field frame, radians
float64 v                            # metres per second
float64 omega                        # radians per second
bool stalled
bool ball_in_fingers                 # possession
bool kick_ready

# Ball.
bool ball_visible                    # seen in this cycle
bool ball_remembered                 # not seen, but remembered from a recent sighting (values below are the memory)
float64 ball_dist                    # metres
float64 ball_angle                   # radians
float64 ball_vx                      # field frame, metres per second (tracked estimate)
float64 ball_vy                      # field frame, metres per second

# Nearest opponent.
bool opp_visible
float64 opp_dist                     # metres
float64 opp_angle                    # radians

# Opponent goal (the one this robot scores in) and own goal, to their centres.
float64 goal_dist                    # metres
float64 goal_angle                   # radians
float64 goal_left_angle              # angle to the opponent goal's left post, radians
float64 goal_right_angle             # angle to the opponent goal's right post, radians
float64 own_goal_dist                # metres
float64 own_goal_angle               # radians

uint16 goals_for
uint16 goals_against
