# One finished episode of the learner. Published on `learner_episodes` by learner_node when an
# episode ends (reliable, transient local: a late subscriber still gets the recent ones).

std_msgs/Header header       # stamp of the world state that ended the episode
uint32 episode               # the learner's episode counter (continues across restarts and sources)
string source                # source of the world states of the episode
string end_reason            # GOAL_FOR, GOAL_AGAINST, TIMEOUT or RESET
float64 episode_return       # reward of the selection level summed over the episode (reward units)
uint32 steps                 # decision cycles of the episode
uint32 goals_for             # goals scored by the learner in the episode
uint32 goals_against         # goals conceded in the episode
string[] skill_names         # the skills, in the selector's fixed order
uint32[] skill_executions    # executions started per skill in the episode, one per skill_names entry
