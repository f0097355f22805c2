"""The paper's experiments, headless, over seeds (``ros2 run learner_node experiment NAME``).

- ``fig1``: against the static goalkeeper, learning inside the skills and the selection at the
  same time versus learning the selection only, both from skills pre-trained alone; the
  hand-coded player's return as the baseline.
- ``crossed``: fig1's two learners after their game episodes, played greedily as many
  episodes again, and crossed: each one's selector over the other's skills. Whether learning
  inside the skills in the game made the skills better, with either selector held fixed, and
  whether the selector learned beside them is better.
- ``swapped``: fig1's both-levels learner after its game episodes, played greedily as many
  episodes again, once as it is and once per skill with only that skill's weights from before
  the game: which skill's learning in the game pays, and which costs.
- ``fig2``: the normal versus the strong kicker against the hand-coded player slowed to 1/3 of
  its speed, skills pre-trained with the strong kicker; the hand-coded player (full speed,
  normal kicker) in the learner's place as the baseline.
- ``table1``: from fig2's last episodes, the share of each offensive skill chosen while owning
  the ball, per kicker (fig2's tasks already in ``--out`` from a run of the same seeds, episodes
  and pre-training are kept; the others are played first).
- ``fig3``: the skill-level return of shootGoal per execution in the static-goalkeeper game,
  with both levels learning, with the skills learning under random selection, and with the
  selection learning only (all from pre-trained skills).
- ``goals``: goals per minute of game time against the static goalkeeper: the learner while it
  learns (``--episodes``), the same learner playing as many episodes greedily afterwards (no
  exploration, no learning), the hand-coded player at full speed and at 1/3 speed.
- ``demo``: ``make demo``'s game over seeds, headless: the learner (both levels learning,
  pre-trained as the demo is) in 150 static-goalkeeper episodes of 20 s, its last 50 episodes
  against its first 50 in return and in goals per minute.

Each (variant, seed) is one task, run in worker processes (``--workers``) or as a Ray task
(``--ray``: this machine's own Ray or a cluster's), each from its own seeds (pre-training
world ``seed``, game world ``seed + 1000``, agent ``seed``), so a run is reproducible whatever
runs it and however many workers there are. Outputs in ``--out/NAME/``: one CSV per task
(``trainer.CSV_FIELDS``), written as the task ends; ``run.json`` (what the episodes are of,
the finished tasks of every set of seeds and their seconds, so ``--resume`` can go on after a
stop); ``summary.json`` (every claim, its numbers, the test used, whether it holds, the
paper's numbers, and how each learner's skills fare in the game); and a PNG in the paper's
style (mean over seeds of the 100-episode moving mean, shaded 95 % confidence band, the
baseline as a line; bars with 95 % intervals for table1 and goals). Seeds from N > 0 on name
their summary and PNG with ``_seed_base<N>``, beside those of seeds 0 on.

The package along those seams: ``settings`` (what each experiment plays), ``pretraining``
(pre-trained agents shared between the tasks of a seed, in ``--out/pretrained/``), ``runner``
(tasks, resume and outputs), ``executors`` (local processes or Ray), ``progress`` (its display),
``results`` (the episodes as tables), ``claims`` (statistics and summaries), ``plots`` (the
figures), ``cli`` (the command) and ``report`` (summaries as one table of claims).
"""

from learner_node.experiments.claims import summarise_fig2, summarise_fig3, summarise_table1
from learner_node.experiments.results import Table, read_results
from learner_node.experiments.runner import ExperimentError, chosen_variants, run_experiment
from learner_node.experiments.settings import (
    DERIVED,
    EXPERIMENTS,
    VARIANTS,
    Setting,
    Task,
    freeze,
    handcoded_episode,
    pretrained,
)

__all__ = [
    'DERIVED', 'EXPERIMENTS', 'VARIANTS', 'ExperimentError', 'Setting', 'Table', 'Task',
    'chosen_variants', 'freeze', 'handcoded_episode', 'pretrained', 'read_results',
    'run_experiment', 'summarise_fig2', 'summarise_fig3', 'summarise_table1',
]
