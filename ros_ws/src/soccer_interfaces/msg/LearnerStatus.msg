# What the learner is doing, for people watching and for plots. Published on `learner_status`
# by learner_node, once per decision cycle.

std_msgs/Header header
uint64 cycle                 # the world-model cycle of the latest decision
uint32 episode               # the learner's own episode counter (continues across restarts and sources)
string source                # source of the world state being followed

string active_skill          # name of the running skill; empty when none (stopped, waiting)
uint32 skill_age             # cycles the active skill has run
string[] skill_names         # the selector's options, in a fixed order
float64[] selector_q         # the selector's Q-values in the current state, one per skill_names entry

float64 episode_return       # reward accumulated in the current episode so far (selection level)
uint32 episode_steps         # decision cycles in the current episode so far
float64 last_episode_return  # return of the last finished episode
uint64 total_steps           # decision cycles since the learner's very first start

bool learn_skills            # learning inside the skills is on
bool learn_selection         # learning of the skill selection is on
bool random_selection        # the selector picks skills uniformly at random
float64 skill_epsilon        # exploration rate inside the skills
float64 selection_epsilon    # exploration rate of the selector
uint64 refused_updates       # TD updates refused because their error was NaN or infinite
