"""``ros2 run learner_node experiment NAME``: the paper's experiments, headless, over seeds.

Runs one experiment (or ``all``) with ``run_experiment`` and prints whether each claim holds;
``learner_node.experiments`` says what each experiment plays and what it writes. The tasks run
in local worker processes, or with ``--ray`` as Ray tasks (this machine's own Ray, or a
cluster's). Ctrl-C or SIGTERM stops the run and its workers at once (exit status 130); the
tasks that finished are kept for ``--resume``.
"""

from __future__ import annotations

import argparse
import multiprocessing
import signal
import sys
from pathlib import Path

from learner_node.experiments.executors import (
    LOCAL,
    Executor,
    ExperimentError,
    PoolExecutor,
    RayExecutor,
    ray_address,
)
from learner_node.experiments.runner import chosen_variants, run_experiment
from learner_node.experiments.settings import (
    DEFAULT_EPISODES,
    EXPERIMENTS,
    PRETRAIN_EXECUTIONS,
)
from learner_node.experiments.skills import GAME_EPISODES, SCENARIO_EXECUTIONS, run_skills
from learner_node.stop import INTERRUPTED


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
    parser.add_argument('--pretrain', type=int, default=PRETRAIN_EXECUTIONS,
                        help=f'pre-training executions per skill (default {PRETRAIN_EXECUTIONS})')
    parser.add_argument('--out', type=Path, default=Path('out/experiments'),
                        help='output directory (default out/experiments)')
    parser.add_argument('--resume', action='store_true',
                        help='keep the tasks an earlier run of the same seeds, episodes and '
                        'pre-training finished in --out, play only the others (a stopped run '
                        'goes on; a finished one is summarised and plotted again)')
    parser.add_argument('--variants', type=_names, metavar='A,B',
                        help='ablation only: play these of its variants (comma-separated), '
                        'beside all_changes, which each is compared with')
    parser.add_argument('--ray', nargs='?', const=LOCAL, type=_ray_address, metavar='ADDRESS',
                        help='run the tasks as Ray tasks: alone (or local), on a Ray instance '
                        'of this machine with --workers CPUs; with auto, HOST:PORT (e.g. '
                        'head:6379) or ray://HOST:PORT, on that running cluster (--workers is '
                        'then unused)')
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    if args.seeds < 1 or args.workers < 1 or args.pretrain < 1 or args.seed_base < 0 or (
            args.episodes is not None and args.episodes < 2):
        parser.error('--seeds, --workers and --pretrain must be positive, --seed-base not '
                     'negative, --episodes >= 2')
    if args.variants is not None:
        try:
            chosen_variants(args.name, args.variants)
        except ValueError as error:
            parser.error(f'--variants: {error}')
    executor: Executor = (PoolExecutor(args.workers) if args.ray is None
                          else RayExecutor(args.ray, args.workers))
    previous = signal.signal(signal.SIGTERM, signal.default_int_handler)  # stops it as Ctrl-C
    try:
        with executor:
            for name in (['skills', *EXPERIMENTS] if args.name == 'all' else [args.name]):
                _report(name, _run(name, args, executor), args.out)
    except ExperimentError as error:
        print(f'experiment: {error}', file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f'experiment: stopped; the tasks that finished are kept in {args.out}, and '
              f'--resume plays only what is missing', file=sys.stderr)
        return INTERRUPTED
    finally:
        signal.signal(signal.SIGTERM, previous)
    return 0


def _names(text: str) -> list[str]:
    """``--variants``' comma-separated names (argparse exits on an empty one)."""
    names = [n.strip() for n in text.split(',')]
    if not all(names):
        raise argparse.ArgumentTypeError(f'an empty name in {text!r}')
    return names


def _ray_address(text: str) -> str:
    """``--ray``'s address, checked (argparse prints the message and exits on a bad one)."""
    try:
        return ray_address(text)
    except ValueError as error:
        raise argparse.ArgumentTypeError(str(error)) from None


def _run(name: str, args: argparse.Namespace, executor: Executor) -> dict:
    """Run one experiment (``skills`` or one of ``EXPERIMENTS``) on ``executor``; its summary."""
    if name == 'skills':
        return run_skills(list(range(args.seed_base, args.seed_base + args.seeds)),
                          args.pretrain, SCENARIO_EXECUTIONS, args.episodes or GAME_EPISODES,
                          args.workers, args.out, executor)
    return run_experiment(name, args.seeds, args.episodes or DEFAULT_EPISODES[name],
                          args.workers, args.out, args.pretrain, args.resume, args.seed_base,
                          executor, variants=args.variants)


def _report(name: str, summary: dict, out: Path) -> None:
    """Print whether each claim holds, the wall time and where the outputs are."""
    for claim in summary['claims']:
        verdict = {True: 'HOLDS', False: 'does not hold', None: '(descriptive)'}[claim['holds']]
        print(f"{name}: {claim['claim']}: {verdict}")
    print(f'{name}: {summary["wall_seconds"]} s ({summary.get("resumed_tasks", 0)} tasks kept '
          f'from an earlier run); outputs in {out / name}')


if __name__ == '__main__':
    sys.exit(main())
