"""Where the learner stalls in the goalkeeper game: the skill running, and what the robot is near.

A diagnostic for fig1 (README, "What does not hold"): it plays fig1's learner of one seed (its
pre-training, its game world) and, at each cycle the robot's world model says it is stalled,
counts the running skill and what is within ``NEAR`` of the robot's true position: the
goalkeeper, an end wall or goal, a side wall, or nothing ("open"). It also counts the skill
whose end handed over to freeFromStall. Run it from the repository root:

    .venv/bin/python tools/stall_contexts.py --seed 0 --episodes 500 [--selection-only]

(``--pretrain N`` as the experiments' option; 1000 by default, as theirs.)
"""

from __future__ import annotations

import argparse
import math
from collections import Counter

from learner_node.driver import DriverCommand
from learner_node.experiments.settings import (
    PRETRAIN_EXECUTIONS,
    VARIANTS,
    Task,
    game_world,
    pretrained,
)
from learner_node.trainer import HeadlessGame
from sim_node.world import World
from worldmodel_node.processing import WorldStateData

NEAR = 0.9
"""Metres from the robot's centre within which an obstacle counts as what it stalled on."""


def near(world: World) -> str:
    """What is within ``NEAR`` of the learner robot: '+'-joined, or 'open'."""
    x, y, _ = world.learner.pose
    f = world.config.field
    found = [name for name, close in (
        ('keeper', any(math.hypot(o.pose[0] - x, o.pose[1] - y) < NEAR
                       for o in world.opponents)),
        ('end wall/goal', abs(x) > f.half_length - NEAR / 2),
        ('side wall', abs(y) > f.half_width - NEAR / 2)) if close]
    return '+'.join(found) or 'open'


def watch(seed: int, episodes: int, variant: str,
          pretrain: int = PRETRAIN_EXECUTIONS) -> tuple[Counter, Counter, float]:
    """Stalled cycles per (skill, surroundings), what freeFromStall followed, the mean return.

    The episodes are those of fig1's CSV of the seed and variant.
    """
    setting = VARIANTS['fig1'][variant]
    task = Task('fig1', variant, seed, episodes, pretrain, None)
    agent = pretrained(task, setting.agent, setting.pretrain_kicker)
    game = HeadlessGame(game_world(setting, task), agent, setting.scenario,
                        setting.episode_timeout)
    stalls, handed = Counter(), Counter()
    on_state = game.driver.on_state

    def look(state: WorldStateData) -> DriverCommand:
        before = agent.active
        if state.features.stalled:
            stalls[before, near(game.world)] += 1
        command = on_state(state)
        if agent.active == 'freeFromStall' and before != 'freeFromStall':
            handed[before] += 1
        return command

    game.driver.on_state = look
    summaries = game.play(episodes)
    return stalls, handed, sum(s.episode_return for s in summaries) / episodes


def main() -> None:
    """Print the counts of one seed's learner."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument('--episodes', type=int, default=500)
    parser.add_argument('--pretrain', type=int, default=PRETRAIN_EXECUTIONS,
                        help='pre-training executions a skill (as the experiments take them)')
    parser.add_argument('--selection-only', action='store_true',
                        help="fig1's selection-only learner (skills frozen in the game)")
    args = parser.parse_args()
    if args.seed < 0 or args.episodes < 1 or args.pretrain < 1:
        parser.error('--seed must not be negative, --episodes and --pretrain positive')
    variant = 'selection_only' if args.selection_only else 'skills_and_selection'
    stalls, handed, mean = watch(args.seed, args.episodes, variant, args.pretrain)
    print(f'{variant}, seed {args.seed}, {args.episodes} episodes (mean return {mean:+.2f}): '
          f'{sum(stalls.values())} stalled cycles; freeFromStall chosen after: '
          f'{dict(handed.most_common())}')
    skills = sorted({skill for skill, _ in stalls}, key=lambda s: (s is None, s or ''))
    for skill in skills:
        where = {place: n for (s, place), n in stalls.most_common() if s == skill}
        print(f'  {skill}: {sum(where.values())} stalled cycles, {where}')


if __name__ == '__main__':
    main()
