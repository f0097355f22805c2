"""Benchmark of the headless trainer: decision cycles per second, both levels learning.

The simulator is included; one core.

``ros2 run learner_node bench [--episodes N] [--repeats R] [--profile]``: skills are
pre-trained briefly first (so the game is played, not only searched), then each repeat plays N
episodes against the static goalkeeper; the median rate is reported.
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
import statistics
import sys
import time

from learner_node.hierarchy import HierarchicalAgent
from learner_node.skills import SKILL_NAMES
from learner_node.trainer import HeadlessGame, pretrain
from sim_node.world import World


def rate(agent: HierarchicalAgent, world: World, episodes: int) -> float:
    """Decision cycles per second over ``episodes`` goalkeeper episodes."""
    game = HeadlessGame(world, agent, 'goalkeeper')
    start_steps, start = agent.total_steps, time.perf_counter()
    game.play(episodes)
    return (agent.total_steps - start_steps) / (time.perf_counter() - start)


def main(argv: list[str] | None = None) -> int:
    """Print the median rate (and a profile when asked)."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--episodes', type=int, default=40, help='episodes per repeat')
    parser.add_argument('--repeats', type=int, default=5)
    parser.add_argument('--profile', action='store_true', help='print the 20 costliest calls')
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    if args.episodes <= 0 or args.repeats <= 0:
        parser.error('--episodes and --repeats must be positive')
    agent, world = HierarchicalAgent(seed=0), World(seed=0)
    pretrain(agent, world, list(SKILL_NAMES), 200, show=False)
    rates = [rate(agent, world, args.episodes) for _ in range(args.repeats)]
    print(f'headless trainer, both levels learning, goalkeeper game: median '
          f'{statistics.median(rates):,.0f} decision cycles/s over {args.repeats} x '
          f'{args.episodes} episodes (min {min(rates):,.0f}, max {max(rates):,.0f})')
    if args.profile:
        profiler = cProfile.Profile()
        profiler.runcall(rate, agent, world, args.episodes)
        pstats.Stats(profiler).sort_stats('tottime').print_stats(20)
    return 0


if __name__ == '__main__':
    sys.exit(main())
