# Parameters of the learner, with their defaults. The launcher and the
# launch file pass it to the node; their own settings come after it and win.
#   ros2 run learner_node learner_node --ros-args --params-file <this file>
# Copy it to change a deployment's values. A test checks it against the parameters
# the node declares.
learner_node:
  ros__parameters:
    # Seed of the learner (exploration, tie-breaking). Read-only: set at start only.
    seed: 0
    # Learn inside the skills (Sarsa(lambda)).
    learn_skills: true
    # Learn the skill selection (SMDP Q(lambda)).
    learn_selection: true
    # Choose skills uniformly at random.
    random_selection: false
    # Exploration rate inside the skills.
    skill_epsilon: 0.05
    # Exploration rate of the skill selection.
    selection_epsilon: 0.3
    # Checkpoint file to load at start and save to; empty: none.
    checkpoint: ''
    # Save every N finished episodes (0: only on shutdown and request).
    checkpoint_every: 10
    # Wall-clock seconds between diagnostics messages.
    diagnostics_period: 1.0
