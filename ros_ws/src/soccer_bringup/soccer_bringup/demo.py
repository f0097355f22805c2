"""``make demo``: the learning graph plays against the static goalkeeper, recorded to a bag.

Pre-trains the seven skills headless when there is no checkpoint yet, then runs sim_node,
worldmodel_node and learner_node in lockstep (both levels learning), one line per finished
episode, the graph recorded into ``bags/``. It ends with a learning-curve PNG and a CSV of the
episodes, and says where everything is. Run it again and the learner carries on from its
checkpoint: learning is life-long.
"""

from __future__ import annotations

import argparse
import datetime
import math
import signal
import sys
import time
from pathlib import Path
from typing import TextIO

from learner_node.checkpoint import CheckpointError, load, save
from learner_node.driver import EpisodeSummary
from learner_node.experiments.claims import DEMO_SMOOTHING, demo_window
from learner_node.experiments.settings import (
    DEMO_EPISODE_TIMEOUT,
    DEMO_EPISODES,
    PRETRAIN_EXECUTIONS,
)
from learner_node.hierarchy import HierarchicalAgent
from learner_node.msgconv import summary_from_msg
from learner_node.plots import learning_curve
from learner_node.skills import SKILL_NAMES
from learner_node.trainer import pretrain, summary_row, write_csv
from sim_node.config import CYCLE_DT
from sim_node.world import World
from soccer_bringup.graph import GraphOptions
from soccer_bringup.launcher import Launcher, exit_reason, stop_uninterrupted
from soccer_interfaces.msg import EpisodeSummary as EpisodeSummaryMsg
from soccer_ros2cli.api.graph import cli_node
from worldmodel_node.topics import EPISODES_QOS, LEARNER_EPISODES


def stretch(episodes: list[EpisodeSummary]) -> tuple[float, float]:
    """Mean return per episode and goals scored per minute of play over some episodes."""
    minutes = sum(e.steps for e in episodes) * CYCLE_DT / 60.0
    return (sum(e.episode_return for e in episodes) / max(1, len(episodes)),
            sum(e.goals_for for e in episodes) / minutes if minutes else 0.0)


def episode_line(summary: EpisodeSummary) -> str:
    """The live line of one finished episode: number, end, return, goals, skill shares."""
    total = max(1, sum(summary.skill_use.values()))
    shares = '  '.join(f'{name} {100 * n / total:3.0f}%'
                       for name, n in summary.skill_use.most_common(3) if n)
    return (f'episode {summary.episode:4d}  {summary.reason:12s} '
            f'return {summary.episode_return:6.0f}  '
            f'goals {summary.goals_for}:{summary.goals_against}  '
            f'{summary.steps * CYCLE_DT:5.1f} s   {shares}')


def set_aside_if_unusable(checkpoint: Path) -> None:
    """Move a checkpoint this learner cannot load (an older format, damage) out of the way.

    It is kept beside, renamed, so that nothing is lost; the demo then pre-trains anew.
    """
    if not checkpoint.exists():
        return
    try:
        load(HierarchicalAgent(), checkpoint)
    except CheckpointError as exc:
        aside = checkpoint.with_name(checkpoint.name + '.unusable')
        checkpoint.replace(aside)
        print(f'demo: {exc}; kept it as {aside}', flush=True)


def _pretrain(checkpoint: Path, seed: int, executions: int) -> None:
    print(f'demo: no checkpoint at {checkpoint}: pre-training the seven skills headless '
          f'({executions} executions each)', flush=True)
    agent = HierarchicalAgent(seed=seed)
    rates = pretrain(agent, World(seed=seed), list(SKILL_NAMES), executions, show=True)
    save(agent, checkpoint)
    for name, rate in rates.items():
        print(f'demo: {name} success {rate}', flush=True)


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog='ros2 run soccer_bringup demo',
                                     description=__doc__.split('\n')[0])
    parser.add_argument('--episodes', type=int, default=DEMO_EPISODES,
                        help=f'episodes to play (default {DEMO_EPISODES})')
    parser.add_argument('--seed', type=int, default=1, help='seed of the run (default 1)')
    parser.add_argument('--out', type=Path, default=Path('out/demo'),
                        help='directory of the checkpoint, curve, CSV and log (default out/demo)')
    parser.add_argument('--bags', type=Path, default=Path('bags'),
                        help='directory the recording goes into (default bags)')
    parser.add_argument('--no-record', action='store_true', help='do not record a bag')
    parser.add_argument('--foxglove', action='store_true',
                        help='serve the game to Foxglove on ws://127.0.0.1:8765 while it runs')
    parser.add_argument('--pretrain', type=int, default=PRETRAIN_EXECUTIONS, metavar='N',
                        help=f'pre-training executions per skill (default {PRETRAIN_EXECUTIONS})')
    parser.add_argument('--episode-timeout', type=float, default=DEMO_EPISODE_TIMEOUT,
                        help=f'simulated seconds per episode (default {DEMO_EPISODE_TIMEOUT:g})')
    parser.add_argument('--timeout', type=float, default=900.0,
                        help='give up after this many wall-clock seconds (default 900)')
    return parser


class _Run:
    """The graph's finished episodes as they arrive."""

    def __init__(self, out: TextIO) -> None:
        self.episodes: list[EpisodeSummary] = []
        self._out = out

    def on_episode(self, message: EpisodeSummaryMsg) -> None:
        summary = summary_from_msg(message)
        self.episodes.append(summary)
        mean, rate = stretch(self.episodes[-DEMO_SMOOTHING:])
        print(f'{episode_line(summary)}   last {min(DEMO_SMOOTHING, len(self.episodes))}: return '
              f'{mean:5.0f}, {rate:4.2f} goals/min', file=self._out, flush=True)


def main(argv: list[str] | None = None) -> int:
    """Run the demo; exit 1 when a node failed or no episode finished in time."""
    parser = _parser()
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    if args.episodes <= 0 or args.pretrain <= 0 or args.timeout <= 0:
        parser.error('--episodes, --pretrain and --timeout must be positive')
    if not (math.isfinite(args.episode_timeout) and args.episode_timeout > 0):
        parser.error(f'--episode-timeout must be a positive number of seconds, not '
                     f'{args.episode_timeout:g}')
    checkpoint = args.out / 'learner.npz'
    set_aside_if_unusable(checkpoint)
    if not checkpoint.exists():
        _pretrain(checkpoint, args.seed, args.pretrain)
    stamp = datetime.datetime.now().strftime('%Y_%m_%d-%H_%M_%S')
    bag = None if args.no_record else args.bags / f'demo_{stamp}'
    options = GraphOptions(mode='lockstep', scenario='goalkeeper', seed=args.seed,
                           checkpoint=str(checkpoint), checkpoint_every=10,
                           episode_timeout=args.episode_timeout,
                           record=str(bag) if bag else '', foxglove=args.foxglove)
    args.out.mkdir(parents=True, exist_ok=True)
    log_path = args.out / 'graph.log'
    print(f'demo: the graph learns against the static goalkeeper in lockstep for '
          f'{args.episodes} episodes (node logs in {log_path}); Ctrl-C stops it', flush=True)
    signal.signal(signal.SIGTERM, signal.default_int_handler)
    run = _Run(sys.stdout)
    culprit, failed_to_start = None, False
    start = time.monotonic()
    with log_path.open('w') as log, cli_node() as graph:
        launcher = Launcher(options, out=log, colour=False)
        graph.node.create_subscription(EpisodeSummaryMsg, LEARNER_EPISODES, run.on_episode,
                                       EPISODES_QOS)
        try:
            launcher.start(graph)
            graph.wait_for(lambda: (len(run.episodes) >= args.episodes
                                    or launcher.failed() is not None), args.timeout)
            culprit = launcher.failed()
        except KeyboardInterrupt:
            print('demo: interrupted', flush=True)
        except (RuntimeError, OSError) as exc:
            print(f'demo: FAILED: {exc}', file=sys.stderr, flush=True)
            failed_to_start = True
        finally:
            stopped = stop_uninterrupted(launcher)
            signal.signal(signal.SIGTERM, signal.SIG_DFL)
    wall = time.monotonic() - start
    if culprit is not None:
        print(f'demo: FAILED: {culprit.name} stopped by itself '
              f'({exit_reason(stopped[culprit.name])}); its log is in {log_path}',
              file=sys.stderr)
        return 1
    if failed_to_start:
        return 1
    if not run.episodes:
        print(f'demo: FAILED: no episode finished; see {log_path}', file=sys.stderr)
        return 1
    return _report(run.episodes, args.out, bag, checkpoint, log_path, wall)


def _report(episodes: list[EpisodeSummary], out: Path, bag: Path | None, checkpoint: Path,
            log_path: Path, wall: float) -> int:
    """Write the CSV and the curve; say what happened and where everything is."""
    csv_path = out / 'episodes.csv'
    write_csv(csv_path, [summary_row(e) for e in episodes])
    curve = learning_curve([e.episode for e in episodes], [e.episode_return for e in episodes],
                           out / 'learning_curve.png',
                           'Learner against the static goalkeeper (graph, lockstep)')
    goals = sum(e.goals_for for e in episodes)
    against = sum(e.goals_against for e in episodes)
    cycles = sum(e.steps for e in episodes)
    n = demo_window(len(episodes))
    (first, first_rate), (last, last_rate) = stretch(episodes[:n]), stretch(episodes[-n:])
    print(f'demo: {len(episodes)} episodes (learner episodes {episodes[0].episode}-'
          f'{episodes[-1].episode}), {goals} goals for, {against} against; first {n}: mean '
          f'return {first:.0f}, {first_rate:.2f} goals/min; last {n}: mean return {last:.0f}, '
          f'{last_rate:.2f} goals/min; {cycles / wall:.0f} cycles/s through the graph '
          f'({cycles * CYCLE_DT / wall:.0f}x real time)')
    print(f'demo: learning curve {curve}\n'
          f'demo: episodes       {csv_path}\n'
          f'demo: checkpoint     {checkpoint} (the next run carries on from it)\n'
          f'demo: node logs      {log_path}')
    if bag is not None:
        print(f'demo: bag          {bag} (ros2 bag info {bag}; opens in Foxglove)')
    return 0


if __name__ == '__main__':
    sys.exit(main())
