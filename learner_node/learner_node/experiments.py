"""``ros2 run learner_node experiment NAME``: the paper's experiments, headless, over seeds.

Implemented so far:

- ``fig1``: against the static goalkeeper, learning inside the skills and the selection at the
  same time versus learning the selection only, both from skills pre-trained alone; the
  hand-coded player's return as the baseline.
- ``goals``: goals per minute of game time against the static goalkeeper: the learner (after
  ``--episodes`` of learning), the hand-coded player at full speed and at 1/3 speed.

Each (variant, seed) is one task, run in worker processes (``--workers``), each from its own
seeds (pre-training world ``seed``, game world ``seed + 1000``, agent ``seed``), so a run is
reproducible whatever the number of workers. Outputs in ``--out/NAME/``: one CSV per task
(``trainer.CSV_FIELDS``), ``summary.json`` (every claim, its numbers, the test used and
whether it holds), and a PNG in the paper's style (mean over seeds of the 100-episode moving
mean, shaded 95 % confidence band, the baseline as a line).
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import sys
import time
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from learner_node.driver import EpisodeSummary
from learner_node.hierarchy import AgentConfig, HierarchicalAgent, cycle_reward
from learner_node.plots import save_episode_plot
from learner_node.skills import SKILL_NAMES
from learner_node.stats import band, greater_paired, greater_welch, mean_interval, smoothed
from learner_node.trainer import CSV_FIELDS, pretrain, summary_row, train, write_csv
from sim_node.config import CYCLE_DT
from sim_node.handcoded import HandCodedPlayer
from sim_node.scenarios import reset
from sim_node.world import World
from worldmodel_node.atomic import atomic_path
from worldmodel_node.model import EpisodeEnd

SMOOTHING = 100
"""Episodes in the moving mean of the plots (the paper's)."""
WINDOW = 100
"""Episodes at the start and at the end compared by the claims."""
GAME_SEED_OFFSET = 1000
"""The game world of seed k is seeded k + 1000, apart from the pre-training world k."""


@dataclass(frozen=True)
class Task:
    """One variant of one experiment with one seed."""

    experiment: str
    variant: str
    seed: int
    episodes: int
    pretrain: int


def handcoded_episode(world: World, scenario: str, speed: float = 1.0) -> EpisodeSummary:
    """One episode of the hand-coded player driving the learner robot at ``speed`` x its limits.

    The return is counted as the learner's selection level counts it (-1 a cycle, +-100 a goal).
    """
    robot = world.config.robot
    player = HandCodedPlayer(world.config.field, replace(
        robot, max_v=robot.max_v * speed, max_omega=robot.max_omega * speed))
    model = reset(world, scenario, world.done or EpisodeEnd.NONE)
    start = score = (model.goals_for, model.goals_against)
    episode_return, steps, use = 0.0, 0, Counter()
    while world.done is None:
        model = world.step(*player(model))
        use[player.skill] += 1
        steps += 1
        now = (model.goals_for, model.goals_against)
        episode_return += cycle_reward(score, now)
        score = now
    return EpisodeSummary(0, episode_return, steps, world.done.name, score[0] - start[0],
                          score[1] - start[1], use)


def pretrained(task: Task, config: AgentConfig) -> HierarchicalAgent:
    """An agent whose skills were pre-trained alone, then switched to ``config`` for the game.

    Pre-training always learns, whatever ``config.learn_skills`` says for the game after it.
    """
    agent = HierarchicalAgent(replace(config, learn_skills=True), seed=task.seed)
    pretrain(agent, World(seed=task.seed), list(SKILL_NAMES), task.pretrain, show=False)
    agent.config.learn_skills = config.learn_skills
    agent.apply_switches()
    return agent


def _learner_run(config: AgentConfig) -> Callable[[Task], list[EpisodeSummary]]:
    def run(task: Task) -> list[EpisodeSummary]:
        agent = pretrained(task, config)
        return train(agent, World(seed=task.seed + GAME_SEED_OFFSET), 'goalkeeper',
                     task.episodes)
    return run


def _handcoded_run(speed: float) -> Callable[[Task], list[EpisodeSummary]]:
    def run(task: Task) -> list[EpisodeSummary]:
        world = World(seed=task.seed + GAME_SEED_OFFSET)
        results = []
        for i in range(task.episodes):
            summary = handcoded_episode(world, 'goalkeeper', speed)
            results.append(replace(summary, episode=i + 1))
        return results
    return run


VARIANTS: dict[str, dict[str, Callable[[Task], list[EpisodeSummary]]]] = {
    'fig1': {
        'skills_and_selection': _learner_run(AgentConfig()),
        'selection_only': _learner_run(AgentConfig(learn_skills=False)),
        'handcoded': _handcoded_run(1.0),
    },
    'goals': {
        'learner': _learner_run(AgentConfig()),
        'handcoded_full_speed': _handcoded_run(1.0),
        'handcoded_third_speed': _handcoded_run(1.0 / 3.0),
    },
}
DEFAULT_EPISODES = {'fig1': 500, 'goals': 500}


def run_task(task: Task) -> tuple[Task, list[list]]:
    """Run one task (in a worker); its CSV rows."""
    return task, [summary_row(s) for s in VARIANTS[task.experiment][task.variant](task)]


def _returns(rows: list[list]) -> np.ndarray:
    return np.array([r[CSV_FIELDS.index('return')] for r in rows], dtype=float)


def _curves(results: dict[tuple[str, int], list[list]], variant: str) -> np.ndarray:
    return np.array([_returns(rows) for (v, _), rows in sorted(results.items()) if v == variant])


def summarise_fig1(results: dict[tuple[str, int], list[list]]) -> dict:
    """The claims of figure 1 with their numbers and tests."""
    both, selection = _curves(results, 'skills_and_selection'), _curves(results, 'selection_only')
    baseline = float(np.mean(_curves(results, 'handcoded')))
    window = min(WINDOW, both.shape[1] // 2)
    last = {'skills_and_selection': both[:, -window:].mean(axis=1),
            'selection_only': selection[:, -window:].mean(axis=1)}
    first = {'skills_and_selection': both[:, :window].mean(axis=1),
             'selection_only': selection[:, :window].mean(axis=1)}
    claims = [{
        'claim': f'learning inside the skills gives a higher mean return than selection-only '
                 f'learning over the last {window} episodes',
        'numbers': {k: mean_interval(v).as_dict() for k, v in last.items()},
        'test': greater_welch(last['skills_and_selection'], last['selection_only']).as_dict(),
    }]
    for variant, last_values in last.items():
        claims.append({
            'claim': f'{variant} beats its own first {window} episodes',
            'numbers': {'first': mean_interval(first[variant]).as_dict(),
                        'last': mean_interval(last_values).as_dict()},
            'test': greater_paired(last_values, first[variant]).as_dict(),
        })
    claims.append({
        'claim': 'where the learners stand against the hand-coded baseline (descriptive)',
        'numbers': {'handcoded_mean_return': baseline,
                    **{k: mean_interval(v).as_dict() for k, v in last.items()}},
        'test': None,
    })
    for claim in claims:
        claim['holds'] = None if claim['test'] is None else claim['test']['holds']
    return {'claims': claims}


def summarise_goals(results: dict[tuple[str, int], list[list]]) -> dict:
    """Goals per minute of game time of each player, with confidence intervals."""
    steps_at, goals_at = CSV_FIELDS.index('steps'), CSV_FIELDS.index('goals_for')
    per_minute: dict[str, list[float]] = {}
    for (variant, _), rows in sorted(results.items()):
        minutes = sum(r[steps_at] for r in rows) * CYCLE_DT / 60.0
        per_minute.setdefault(variant, []).append(sum(r[goals_at] for r in rows) / minutes)
    claim = {'claim': 'goals per minute of game time against the static goalkeeper',
             'numbers': {k: mean_interval(v).as_dict() for k, v in per_minute.items()},
             'test': greater_welch(per_minute['learner'],
                                   per_minute['handcoded_third_speed']).as_dict()
             if len(per_minute.get('learner', [])) > 1 else None}
    claim['holds'] = None if claim['test'] is None else claim['test']['holds']
    claim['test_compares'] = 'learner > hand-coded at 1/3 speed'
    return {'claims': [claim]}


SUMMARIES = {'fig1': summarise_fig1, 'goals': summarise_goals}


def plot_curves(results: dict[tuple[str, int], list[list]], variants: list[str],
                baseline: str | None, path: Path, title: str) -> Path:
    """Mean over seeds of the smoothed returns, a 95 % band, the baseline as a line."""
    fig = Figure(figsize=(8, 4.5), dpi=100)
    ax = fig.subplots()
    for i, variant in enumerate(variants):
        curves = smoothed(_curves(results, variant), SMOOTHING)
        mean, low, high = band(curves)
        x = np.arange(1, mean.size + 1)
        ax.plot(x, mean, color=f'C{i}', label=variant.replace('_', ' '))
        ax.fill_between(x, low, high, color=f'C{i}', alpha=0.25, linewidth=0)
    if baseline is not None:
        ax.axhline(float(np.mean(_curves(results, baseline))), color='k', linestyle='--',
                   label=baseline.replace('_', ' '))
    return save_episode_plot(fig, ax, f'return (mean of {SMOOTHING} episodes)', title, path)


def run_experiment(name: str, seeds: int, episodes: int, workers: int, out: Path,
                   pretrain_executions: int) -> dict:
    """Run every task of an experiment, write its outputs, return the summary."""
    tasks = [Task(name, variant, seed, episodes, pretrain_executions)
             for variant in VARIANTS[name] for seed in range(seeds)]
    directory = out / name
    start = time.monotonic()
    results: dict[tuple[str, int], list[list]] = {}
    with multiprocessing.get_context('fork').Pool(workers) as pool:
        for task, rows in pool.imap_unordered(run_task, tasks):
            write_csv(directory / f'{task.variant}_seed{task.seed}.csv', rows)
            results[(task.variant, task.seed)] = rows
            print(f'{name}: {task.variant} seed {task.seed} done '
                  f'({len(results)}/{len(tasks)}, {time.monotonic() - start:.0f} s)',
                  file=sys.stderr, flush=True)
    summary = SUMMARIES[name](results)
    summary.update(experiment=name, seeds=seeds, episodes=episodes, workers=workers,
                   pretrain_executions=pretrain_executions,
                   wall_seconds=round(time.monotonic() - start, 1))
    if name == 'fig1':
        summary['plot'] = str(plot_curves(
            results, ['skills_and_selection', 'selection_only'], 'handcoded',
            directory / 'fig1.png', 'Static goalkeeper: learning inside skills or not'))
    with atomic_path(directory / 'summary.json') as tmp:
        tmp.write_text(json.dumps(summary, indent=2) + '\n')
    return summary


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``ros2 run learner_node experiment``."""
    parser = argparse.ArgumentParser(prog='ros2 run learner_node experiment',
                                     description=__doc__.split('\n')[0])
    parser.add_argument('name', choices=[*VARIANTS, 'all'])
    parser.add_argument('--seeds', type=int, default=5, help='seeds per variant (default 5)')
    parser.add_argument('--episodes', type=int, help='episodes per task (default: per '
                        'experiment, ' + ', '.join(f'{k} {v}' for k, v in
                                                   DEFAULT_EPISODES.items()) + ')')
    parser.add_argument('--workers', type=int, default=max(1, multiprocessing.cpu_count()),
                        help='worker processes (default: one per CPU)')
    parser.add_argument('--pretrain', type=int, default=1000,
                        help='pre-training executions per skill (default 1000)')
    parser.add_argument('--out', type=Path, default=Path('out/experiments'),
                        help='output directory (default out/experiments)')
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    if args.seeds < 1 or args.workers < 1 or args.pretrain < 1 or (
            args.episodes is not None and args.episodes < 2):
        parser.error('--seeds, --workers and --pretrain must be positive, --episodes >= 2')
    for name in (list(VARIANTS) if args.name == 'all' else [args.name]):
        summary = run_experiment(name, args.seeds, args.episodes or DEFAULT_EPISODES[name],
                                 args.workers, args.out, args.pretrain)
        for claim in summary['claims']:
            verdict = {True: 'HOLDS', False: 'does not hold', None: '(descriptive)'}[
                claim['holds']]
            print(f"{name}: {claim['claim']}: {verdict}")
        print(f'{name}: {summary["wall_seconds"]} s; outputs in {args.out / name}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
