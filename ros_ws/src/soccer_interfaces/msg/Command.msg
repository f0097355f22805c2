# One motion command for the robot, answering one world-model cycle. Published on `command`
# by learner_node; consumed by sim_node and by robot_bridge. Exactly one command per cycle, and
# all of it at once (velocities and kick are never split across messages).

std_msgs/Header header       # stamp: the stamp of the world state it answers
string source                # source of the world state it answers (a consumer ignores another source's commands)
uint64 cycle                 # the world-model cycle it answers
float64 v                    # translational velocity along the heading, metres per second (forward positive)
float64 omega                # rotational velocity, radians per second (counter-clockwise positive)
bool kick                    # fire the kicker in this cycle (acts only when the ball is in reach and the kicker charged)
bool safety_stop             # true when this is a stop ordered for safety (stale or invalid input), not a learned action
