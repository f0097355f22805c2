"""``experiment skills``: the learned skills against the hand-coded ones, without the selector.

Per seed, ``decomposition.measure``: the skills pre-trained alone, then frozen, in their own
scenarios (success rate, cycles to success, speed) and in the static-goalkeeper game under the
hand-coded choice of skill (all hand-coded, all learned, each learned skill alone) with how each
skill's executions went there (``game_executions``), each seed a job on the experiments'
executor (local processes or Ray). Outputs in ``--out/skills/``:
``seed<k>.json`` per seed as it ends (written by the driver, not the worker), ``summary.json``
(the numbers with 95 % intervals over seeds, the issue's targets with their one-sided paired
tests), ``skills.png``.
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import fields
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from learner_node.experiments.decomposition import GameExecutions, measure
from learner_node.experiments.executors import Executor, ExperimentError, PoolExecutor
from learner_node.experiments.pretraining import shared_pretraining
from learner_node.experiments.results import seed_set_suffix, summary_file
from learner_node.experiments.runner import run_jobs
from learner_node.plots import save_png
from learner_node.skills import SKILL_NAMES
from learner_node.stats import greater_paired, mean_interval
from worldmodel_node.atomic import atomic_path

SCENARIO_EXECUTIONS = 100
"""Executions of each skill in its scenario, learned and hand-coded, per seed."""
GAME_EPISODES = 200
"""Default goalkeeper episodes per seed of each variant of the game under the hand-coded choice."""
ALL_LEARNED_MARGIN = 30.0
"""Target: all learned skills return within this of all hand-coded ones (reward units)."""
ONE_SKILL_MARGIN = 10.0
"""Target: each learned skill swapped in alone returns within this of all hand-coded ones."""
APPROACH_CYCLES_RATIO = 1.15
"""Target: approachBall's cycles to success at most this times the hand-coded skill's."""
SHOOT_SUCCESS_RATIO = 0.9
"""Target: shootGoal's success rate at least this times the hand-coded skill's."""


def _write_json(path: Path, data: dict) -> None:
    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(data, indent=1, allow_nan=False) + '\n')


def _measure(job: tuple[int, int, int, int, str | None]) -> dict:
    """``decomposition.measure`` of one job: seed, budgets, where pre-trained agents are shared."""
    seed, pretrain, executions, episodes, shared = job
    return measure(seed, pretrain, executions, episodes, pretrained_dir=shared)


def _interval(values: list[float | None]) -> dict:
    """Mean and 95 % interval over the seeds that have a value (None: no success to time)."""
    known = [v for v in values if v is not None]
    if not known:
        return {'mean': None, 'low': None, 'high': None, 'values': values}
    i = mean_interval(known)
    return {'mean': i.mean, 'low': i.low, 'high': i.high, 'values': values}


EXECUTION_MEASURES = tuple(f.name for f in fields(GameExecutions))
"""What ``decomposition.GameExecutions`` reports of each skill's executions in the game."""


def _game_executions(results: list[dict]) -> dict:
    """Each variant's skill executions in the game, each measure over the seeds that had one."""
    variants = results[0]['game_executions']
    out: dict = {}
    for variant in variants:
        skills = sorted({name for r in results for name in r['game_executions'][variant]},
                        key=SKILL_NAMES.index)
        out[variant] = {name: {key: _interval([r['game_executions'][variant].get(name, {})
                                               .get(key) for r in results])
                               for key in EXECUTION_MEASURES} for name in skills}
    return out


def summarise(results: list[dict]) -> dict:
    """Means with intervals over seeds, and each target with its paired one-sided test."""
    game = {v: [r['game'][v] for r in results] for v in results[0]['game']}
    game_intervals = {v: _interval(values) for v, values in game.items()}
    hand = np.array(game['all_handcoded'])
    scenarios = {name: {who: {k: _interval([r['scenarios'][name][who][k] for r in results])
                              for k in ('success_rate', 'cycles_to_success', 'speed')}
                        for who in ('learned', 'handcoded')} for name in SKILL_NAMES}

    def scenario(name: str, who: str, key: str) -> np.ndarray:
        """Per seed (nan where a seed has no value, so that no test can hold on it)."""
        return np.array([math.nan if v is None else v
                         for v in scenarios[name][who][key]['values']])

    def sides(**intervals: dict) -> dict:
        """A claim's numbers: its sides' means and 95 % intervals, as computed above."""
        return {k: {f: i[f] for f in ('mean', 'low', 'high')} for k, i in intervals.items()}

    def in_scenario(name: str, key: str) -> dict:
        return sides(**{who: scenarios[name][who][key] for who in ('learned', 'handcoded')})

    learned = np.array(game['all_learned'])
    targets = [{
        'claim': f'all learned skills return within {ALL_LEARNED_MARGIN:g} of all hand-coded',
        'numbers': sides(all_learned=game_intervals['all_learned'],
                         all_handcoded=game_intervals['all_handcoded']),
        'test': greater_paired(learned + ALL_LEARNED_MARGIN, hand).as_dict()}]
    for name in SKILL_NAMES:
        alone = f'only_{name}'
        targets.append({
            'claim': f'{name} alone returns within {ONE_SKILL_MARGIN:g} of all hand-coded',
            'numbers': sides(**{alone: game_intervals[alone],
                                'all_handcoded': game_intervals['all_handcoded']}),
            'test': greater_paired(np.array(game[alone]) + ONE_SKILL_MARGIN, hand).as_dict()})
    targets += [{
        'claim': f'approachBall takes at most {APPROACH_CYCLES_RATIO:g}x the hand-coded cycles',
        'numbers': in_scenario('approachBall', 'cycles_to_success'),
        'test': greater_paired(APPROACH_CYCLES_RATIO * scenario(
            'approachBall', 'handcoded', 'cycles_to_success'),
            scenario('approachBall', 'learned', 'cycles_to_success')).as_dict()}, {
        'claim': f'shootGoal succeeds at least {SHOOT_SUCCESS_RATIO:g}x as often as hand-coded',
        'numbers': in_scenario('shootGoal', 'success_rate'),
        'test': greater_paired(scenario('shootGoal', 'learned', 'success_rate'),
                               SHOOT_SUCCESS_RATIO * scenario('shootGoal', 'handcoded',
                                                              'success_rate')).as_dict()}]
    for target in targets:
        target['holds'] = target['test']['holds']
    return {'experiment': 'skills', 'seeds': [r['seed'] for r in results],
            'game': game_intervals,
            'game_executions': _game_executions(results),
            'scenarios': scenarios, 'claims': targets,
            'task_seconds': {str(r['seed']): r['seconds'] for r in results}}


def plot(summary: dict, path: Path) -> Path:
    """Game returns per variant (95 % intervals) beside the all-hand-coded line."""
    fig = Figure(figsize=(9, 4.5))
    ax = fig.add_subplot()
    names = list(summary['game'])
    means = [summary['game'][n]['mean'] for n in names]
    errors = [[m - summary['game'][n]['low'] for n, m in zip(names, means, strict=True)],
              [summary['game'][n]['high'] - m for n, m in zip(names, means, strict=True)]]
    ax.bar(range(len(names)), means, yerr=errors, capsize=3, color='tab:blue')
    ax.axhline(summary['game']['all_handcoded']['mean'], color='black', ls='--',
               label='all hand-coded')
    ax.set_xticks(range(len(names)), [n.replace('only_', '') for n in names], rotation=35,
                  ha='right')
    ax.set_ylabel('return per episode')
    ax.set_title('Static-goalkeeper game under the hand-coded choice of skill')
    ax.grid(alpha=0.3, axis='y')
    ax.legend(loc='lower left')
    return save_png(fig, path)


def run_skills(seeds: list[int], pretrain: int, executions: int, episodes: int, workers: int,
               out: Path, executor: Executor | None = None) -> dict:
    """Measure every seed, then summarise and plot; the summary.

    The summary and figure of a set of seeds from k > 0 on carry the suffix ``_seed_base<k>``
    (``seed_set_suffix``), beside those of seeds 0 on.

    The seeds run on ``executor`` (entered by the caller), by default ``workers`` local
    processes. ExperimentError naming the seeds that failed, after the others ended.
    """
    directory = out / 'skills'
    directory.mkdir(parents=True, exist_ok=True)
    started = time.monotonic()
    measured: dict[int, dict] = {}

    def keep(job: tuple[int, ...], result: dict, seconds: float) -> None:
        result['seconds'] = round(seconds, 1)
        _write_json(directory / f'seed{job[0]}.json', result)
        measured[job[0]] = result

    executor = PoolExecutor(workers) if executor is None else executor
    shared = shared_pretraining(out, executor)
    failed = run_jobs('skills', executor, _measure,
                      [(seed, pretrain, executions, episodes, shared) for seed in seeds],
                      lambda job: f'seed {job[0]}', keep)
    if failed:
        raise ExperimentError(f'skills: {len(failed)} of {len(seeds)} seeds failed '
                              f'({", ".join(str(job[0]) for job in failed)}); the others are '
                              f'kept in {directory}')
    summary = summarise([measured[seed] for seed in seeds])
    summary.update(pretrain_executions=pretrain, scenario_executions=executions,
                   game_episodes=episodes, executor=executor.description,
                   wall_seconds=round(time.monotonic() - started, 1))
    _write_json(directory / summary_file(seeds[0]), summary)
    plot(summary, directory / f'skills{seed_set_suffix(seeds[0])}.png')
    return summary
