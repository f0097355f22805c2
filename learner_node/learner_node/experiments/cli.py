"""``ros2 run learner_node experiment NAME``: the paper's experiments, headless, over seeds.

Runs one experiment (or ``all``) with ``run_experiment`` and prints whether each claim holds;
``learner_node.experiments`` says what each experiment plays and what it writes.
"""

from __future__ import annotations

import argparse
import multiprocessing
import sys
from pathlib import Path

from learner_node.experiments.runner import ExperimentError, run_experiment
from learner_node.experiments.settings import DEFAULT_EPISODES, EXPERIMENTS
from learner_node.experiments.skills import GAME_EPISODES, SCENARIO_EXECUTIONS, run_skills


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``ros2 run learner_node experiment``."""
    parser = argparse.ArgumentParser(prog='ros2 run learner_node experiment',
                                     description=__doc__.split('\n')[0])
    parser.add_argument('name', choices=['skills', *EXPERIMENTS, 'all'])
    parser.add_argument('--seeds', type=int, default=5, help='seeds per variant (default 5)')
    parser.add_argument('--seed-base', type=int, default=0,
                        help='first seed (default 0): seeds --seed-base .. + --seeds - 1, so a '
                        'result can be checked on seeds never looked at')
    parser.add_argument('--episodes', type=int, help='episodes per task (default: per '
                        'experiment, ' + ', '.join(f'{k} {v}' for k, v in
                                                   DEFAULT_EPISODES.items())
                        + f'; skills {GAME_EPISODES} per game variant)')
    parser.add_argument('--workers', type=int, default=max(1, multiprocessing.cpu_count()),
                        help='worker processes (default: one per CPU)')
    parser.add_argument('--pretrain', type=int, default=1000,
                        help='pre-training executions per skill (default 1000)')
    parser.add_argument('--out', type=Path, default=Path('out/experiments'),
                        help='output directory (default out/experiments)')
    parser.add_argument('--resume', action='store_true',
                        help='keep the tasks an earlier run of the same seeds, episodes and '
                        'pre-training finished in --out, play only the others (a stopped run '
                        'goes on; a finished one is summarised and plotted again)')
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    if args.seeds < 1 or args.workers < 1 or args.pretrain < 1 or args.seed_base < 0 or (
            args.episodes is not None and args.episodes < 2):
        parser.error('--seeds, --workers and --pretrain must be positive, --seed-base not '
                     'negative, --episodes >= 2')
    for name in (['skills', *EXPERIMENTS] if args.name == 'all' else [args.name]):
        if name == 'skills':
            summary = run_skills(list(range(args.seed_base, args.seed_base + args.seeds)),
                                 args.pretrain, SCENARIO_EXECUTIONS,
                                 args.episodes or GAME_EPISODES, args.workers, args.out)
            _report(name, summary, args.out)
            continue
        try:
            summary = run_experiment(name, args.seeds, args.episodes or DEFAULT_EPISODES[name],
                                     args.workers, args.out, args.pretrain, args.resume,
                                     args.seed_base)
        except ExperimentError as error:
            print(f'experiment: {error}', file=sys.stderr)
            return 1
        _report(name, summary, args.out)
    return 0


def _report(name: str, summary: dict, out: Path) -> None:
    """Print whether each claim holds, the wall time and where the outputs are."""
    for claim in summary['claims']:
        verdict = {True: 'HOLDS', False: 'does not hold', None: '(descriptive)'}[claim['holds']]
        print(f"{name}: {claim['claim']}: {verdict}")
    print(f'{name}: {summary["wall_seconds"]} s ({summary.get("resumed_tasks", 0)} tasks kept '
          f'from an earlier run); outputs in {out / name}')


if __name__ == '__main__':
    sys.exit(main())
