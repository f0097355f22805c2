"""Benchmark of the headless trainer: decision cycles per second, both levels learning.

The simulator is included; one core.

``ros2 run learner_node bench [--episodes N] [--repeats R] [--profile] [--against REV]``:
skills are pre-trained briefly first (so the game is played, not only searched), then each
repeat plays N episodes against the static goalkeeper; the median rate is reported. With
``--against REV`` the same measurement runs alternately on this tree and on git revision REV
(each in a process of its own), and the ratio of their medians is printed: a speed-up measured
side by side, on a shared machine whose speed drifts.
"""

from __future__ import annotations

import argparse
import cProfile
import io
import os
import pstats
import statistics
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path

from learner_node.hierarchy import HierarchicalAgent
from learner_node.skills import SKILL_NAMES
from learner_node.trainer import HeadlessGame, pretrain
from sim_node.world import World

PRETRAIN = 200
"""Pre-training executions per skill before the game is timed."""
PACKAGES = ('sim_node', 'worldmodel_node', 'learner_node')
"""The packages of a tree whose code the trainer runs (each a directory at the tree's root)."""
_MEASURE = """
import sys
from learner_node.bench import rate
from learner_node.hierarchy import HierarchicalAgent
from learner_node.skills import SKILL_NAMES
from learner_node.trainer import pretrain
from sim_node.world import World
agent, world = HierarchicalAgent(seed=0), World(seed=0)
pretrain(agent, world, list(SKILL_NAMES), int(sys.argv[1]), show=False)
print(rate(agent, world, int(sys.argv[2])))
"""
"""One measurement in a process of its own, through the API both trees share (this module's
``rate``, which the tree measured has too)."""


def rate(agent: HierarchicalAgent, world: World, episodes: int) -> float:
    """Decision cycles per second over ``episodes`` goalkeeper episodes."""
    game = HeadlessGame(world, agent, 'goalkeeper')
    start_steps, start = agent.total_steps, time.perf_counter()
    game.play(episodes)
    return (agent.total_steps - start_steps) / (time.perf_counter() - start)


def checkout(revision: str, into: Path) -> Path:
    """Extract the trainer's packages of a git revision of this repository into ``into``."""
    here = str(Path(__file__).resolve().parent)
    top = subprocess.run(['git', '-C', here, 'rev-parse', '--show-toplevel'],
                         capture_output=True, text=True, check=False)
    archive = subprocess.run(['git', '-C', top.stdout.strip() or here, 'archive', revision,
                              *PACKAGES], capture_output=True, check=False)
    if archive.returncode != 0:
        raise ValueError(f'--against {revision}: git archive failed: '
                         f'{archive.stderr.decode(errors="replace").strip()}')
    with tarfile.open(fileobj=io.BytesIO(archive.stdout)) as tar:
        tar.extractall(into, filter='data')
    return into


def measure_tree(tree: Path | None, episodes: int) -> float:
    """Decision cycles per second in a fresh process, on ``tree``'s packages (None: this one)."""
    env = dict(os.environ)
    if tree is not None:
        env['PYTHONPATH'] = os.pathsep.join(
            [str(tree / p) for p in PACKAGES] + [env.get('PYTHONPATH', '')])
    out = subprocess.run([sys.executable, '-c', _MEASURE, str(PRETRAIN), str(episodes)],
                         env=env, capture_output=True, text=True, check=True)
    return float(out.stdout.split()[-1])


def compare(revision: str, episodes: int, repeats: int) -> tuple[list[float], list[float]]:
    """Rates of this tree and of ``revision``, measured alternately (which goes first too)."""
    ours: list[float] = []
    theirs: list[float] = []
    with tempfile.TemporaryDirectory(prefix='bench-') as tmp:
        tree = checkout(revision, Path(tmp))
        for i in range(repeats):
            for which in ((None, tree) if i % 2 == 0 else (tree, None)):
                (ours if which is None else theirs).append(measure_tree(which, episodes))
    return ours, theirs


def main(argv: list[str] | None = None) -> int:
    """Print the median rate (and a profile, or the ratio to another revision, when asked)."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--episodes', type=int, default=40, help='episodes per repeat')
    parser.add_argument('--repeats', type=int, default=5)
    parser.add_argument('--profile', action='store_true', help='print the 20 costliest calls')
    parser.add_argument('--against', metavar='REV',
                        help='also measure git revision REV, alternately, and print the ratio')
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    if args.episodes <= 0 or args.repeats <= 0:
        parser.error('--episodes and --repeats must be positive')
    if args.against:
        try:
            ours, theirs = compare(args.against, args.episodes, args.repeats)
        except ValueError as error:
            parser.error(str(error))
        print(f'headless trainer, side by side over {args.repeats} x {args.episodes} episodes: '
              f'this tree {statistics.median(ours):,.0f}, {args.against} '
              f'{statistics.median(theirs):,.0f} decision cycles/s (medians): '
              f'{statistics.median(ours) / statistics.median(theirs):.2f}x')
        return 0
    agent, world = HierarchicalAgent(seed=0), World(seed=0)
    pretrain(agent, world, list(SKILL_NAMES), PRETRAIN, show=False)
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
