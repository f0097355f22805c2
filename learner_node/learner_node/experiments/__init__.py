"""``ros2 run learner_node experiment NAME``: the paper's experiments, headless, over seeds.

- ``fig1``: against the static goalkeeper, learning inside the skills and the selection at the
  same time versus learning the selection only, both from skills pre-trained alone; the
  hand-coded player's return as the baseline.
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

Each (variant, seed) is one task, run in worker processes (``--workers``), each from its own
seeds (pre-training world ``seed``, game world ``seed + 1000``, agent ``seed``), so a run is
reproducible whatever the number of workers. Outputs in ``--out/NAME/``: one CSV per task
(``trainer.CSV_FIELDS``), written as the task ends; ``run.json`` (what the episodes are of,
the finished tasks and their seconds, so ``--resume`` can go on after a stop); ``summary.json``
(every claim, its numbers, the test used, whether it holds, the paper's numbers, and how each
learner's skills fare in the game); and a PNG in the paper's style (mean over seeds of the
100-episode moving mean, shaded 95 % confidence band, the baseline as a line; bars with 95 %
intervals for table1 and goals).
"""

from __future__ import annotations

import argparse
import csv
import json
import multiprocessing
import sys
import time
import traceback
from collections import Counter
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from learner_node.driver import EpisodeSummary
from learner_node.hierarchy import AgentConfig, HierarchicalAgent, cycle_reward
from learner_node.plots import save_episode_plot, save_png
from learner_node.skills import SKILL_NAMES
from learner_node.stats import (
    TestResult,
    band,
    greater_paired,
    greater_welch,
    mean_interval,
    smoothed,
    smoothed_ratio,
)
from learner_node.trainer import CSV_FIELDS, pretrain, summary_row, train, write_csv
from sim_node.config import CYCLE_DT, NORMAL_KICKER, STRONG_KICKER, KickerConfig, WorldConfig
from sim_node.handcoded import HandCodedPlayer
from sim_node.scenarios import reset
from sim_node.world import World
from worldmodel_node.atomic import atomic_path
from worldmodel_node.model import EpisodeEnd

SMOOTHING = 100
"""Episodes in the moving mean of the plots (the paper's)."""
WINDOW = 100
"""Episodes at the start and at the end compared by the claims of fig1 and fig3."""
LONG_WINDOW = 1000
"""The same for the 6000 episodes of fig2, and table1's final episodes."""
GAME_SEED_OFFSET = 1000
"""The game world of seed k is seeded k + 1000, apart from the pre-training world k."""
OFFENSIVE_SKILLS = ('dribbleBall', 'shootGoal', 'shootAway', 'turnBall')
"""The skills of Table 1."""

Table = dict[str, np.ndarray]
"""One task's episodes: a column of ``CSV_FIELDS`` each."""
Results = dict[tuple[str, int], Table]
"""An experiment's episodes by (variant, seed)."""


@dataclass(frozen=True)
class Task:
    """One variant of one experiment with one seed."""

    experiment: str
    variant: str
    seed: int
    episodes: int
    pretrain: int


@dataclass(frozen=True)
class Setting:
    """Who plays one variant, in which scenario, with which kicker in the game and before it."""

    scenario: str
    agent: AgentConfig | None = None
    """The learner's configuration; None: the hand-coded player drives the learner's robot."""
    speed: float = 1.0
    """The hand-coded player's speed relative to the robot's limits (no learner)."""
    kicker: KickerConfig = NORMAL_KICKER
    """The learner's kicker in the game."""
    pretrain_kicker: KickerConfig = NORMAL_KICKER
    """The learner's kicker while its skills are pre-trained alone."""
    greedy_after: bool = False
    """After the task's episodes of learning, play as many again greedily (no exploration, no
    learning, at either level) and report only those."""


def handcoded_episode(world: World, scenario: str, speed: float = 1.0) -> EpisodeSummary:
    """One episode of the hand-coded player driving the learner robot at ``speed`` x its limits.

    The return is counted as the learner's selection level counts it (-1 a cycle, +-100 a goal).
    """
    robot = world.config.robot
    player = HandCodedPlayer(world.config.field, replace(
        robot, max_v=robot.max_v * speed, max_omega=robot.max_omega * speed))
    model = reset(world, scenario, world.done or EpisodeEnd.NONE)
    start = score = (model.goals_for, model.goals_against)
    episode_return, steps, use, last_kick = 0.0, 0, Counter(), ''
    while world.done is None:
        command = player(model)
        if command[2] and model.ball_in_fingers:
            last_kick = player.skill
        model = world.step(*command)
        use[player.skill] += 1
        steps += 1
        now = (model.goals_for, model.goals_against)
        episode_return += cycle_reward(score, now)
        score = now
    return EpisodeSummary(0, episode_return, steps, world.done.name, score[0] - start[0],
                          score[1] - start[1], use, last_kick=last_kick)


def pretrained(task: Task, config: AgentConfig,
               kicker: KickerConfig = NORMAL_KICKER) -> HierarchicalAgent:
    """An agent whose skills were pre-trained alone (with ``kicker``), then switched to ``config``.

    Pre-training always learns, whatever ``config.learn_skills`` says for the game after it.
    """
    agent = HierarchicalAgent(replace(config, learn_skills=True), seed=task.seed)
    pretrain(agent, World(WorldConfig(kicker=kicker), seed=task.seed), list(SKILL_NAMES),
             task.pretrain, show=False)
    agent.config.learn_skills = config.learn_skills
    agent.apply_switches()
    return agent


def play(setting: Setting, task: Task) -> list[EpisodeSummary]:
    """The episodes of one task: the learner (pre-trained first) or the hand-coded player."""
    world = World(WorldConfig(kicker=setting.kicker), seed=task.seed + GAME_SEED_OFFSET)
    if setting.agent is None:
        return [replace(handcoded_episode(world, setting.scenario, setting.speed), episode=i + 1)
                for i in range(task.episodes)]
    agent = pretrained(task, setting.agent, setting.pretrain_kicker)
    episodes = train(agent, world, setting.scenario, task.episodes)
    if not setting.greedy_after:
        return episodes
    freeze(agent)
    return train(agent, world, setting.scenario, task.episodes)


def freeze(agent: HierarchicalAgent) -> None:
    """Make an agent act greedily at both levels and learn nothing (to evaluate its policy)."""
    agent.config.learn_skills = agent.config.learn_selection = False
    agent.config.random_selection = False
    for learner in (agent.selector, *(r.learner for r in agent.skills.values())):
        learner.params = replace(learner.params, epsilon=0.0)
    agent.apply_switches()


VARIANTS: dict[str, dict[str, Setting]] = {
    'fig1': {
        'skills_and_selection': Setting('goalkeeper', AgentConfig()),
        'selection_only': Setting('goalkeeper', AgentConfig(learn_skills=False)),
        'handcoded': Setting('goalkeeper'),
    },
    'fig2': {
        'normal_kicker': Setting('handcoded', AgentConfig(), kicker=NORMAL_KICKER,
                                 pretrain_kicker=STRONG_KICKER),
        'strong_kicker': Setting('handcoded', AgentConfig(), kicker=STRONG_KICKER,
                                 pretrain_kicker=STRONG_KICKER),
        'handcoded': Setting('handcoded'),
    },
    'fig3': {
        'skills_and_selection': Setting('goalkeeper', AgentConfig()),
        'skills_only_random_selection': Setting(
            'goalkeeper', AgentConfig(learn_selection=False, random_selection=True)),
        'selection_only': Setting('goalkeeper', AgentConfig(learn_skills=False)),
    },
    'goals': {
        'learner': Setting('goalkeeper', AgentConfig()),
        'learner_greedy': Setting('goalkeeper', AgentConfig(), greedy_after=True),
        'handcoded_full_speed': Setting('goalkeeper'),
        'handcoded_third_speed': Setting('goalkeeper', speed=1.0 / 3.0),
    },
}
"""The tasks of each experiment that plays games: variant name -> setting."""
DERIVED = {'table1': 'fig2'}
"""Experiments computed from another's episodes: name -> the experiment that plays them."""
EXPERIMENTS = ('fig1', 'fig2', 'table1', 'fig3', 'goals')
DEFAULT_EPISODES = {'fig1': 500, 'fig2': 6000, 'table1': 6000, 'fig3': 500, 'goals': 500}


class ExperimentError(RuntimeError):
    """Tasks of an experiment failed (the others' outputs are kept for ``--resume``)."""


def run_task(task: Task) -> tuple[Task, list[list] | str, float]:
    """Run one task (in a worker): its CSV rows, or the traceback of its failure; its seconds.

    A failure is returned rather than raised, so that one task cannot take the others down.
    """
    start = time.monotonic()
    try:
        rows = [summary_row(s) for s in play(VARIANTS[task.experiment][task.variant], task)]
    except Exception:  # any failure of a task: reported with its traceback
        return task, traceback.format_exc(), time.monotonic() - start
    return task, rows, time.monotonic() - start


TEXT_FIELDS = ('reason', 'last_kick')
OPTIONAL_FIELDS = ('last_kick',)
"""Columns that CSVs of the previous version lack; their summaries leave out what needs them."""
KNOWN_HEADERS = (CSV_FIELDS, tuple(f for f in CSV_FIELDS if f not in OPTIONAL_FIELDS))


def _table(rows: Sequence[Sequence], header: Sequence[str] = CSV_FIELDS) -> Table:
    """A task's rows (as written or as read back from its CSV) as one array per column."""
    columns = list(zip(*rows, strict=True)) if rows else [()] * len(header)
    return {name: np.array(column, dtype=str if name in TEXT_FIELDS else float)
            for name, column in zip(header, columns, strict=True)}


def _task_file(variant: str, seed: int) -> str:
    """The CSV file name of a task's episodes."""
    return f'{variant}_seed{seed}.csv'


def read_results(directory: Path, experiment: str, seeds: int) -> Results:
    """The episodes of an experiment's tasks from their CSVs; ValueError naming a bad file."""
    results: Results = {}
    for variant in VARIANTS[experiment]:
        for seed in range(seeds):
            path = directory / _task_file(variant, seed)
            with path.open(newline='') as f:
                rows = list(csv.reader(f))
            if not rows or tuple(rows[0]) not in KNOWN_HEADERS:
                raise ValueError(f'{path}: not an episode CSV of this version (header differs)')
            try:
                results[(variant, seed)] = _table(rows[1:], rows[0])
            except ValueError as error:
                raise ValueError(f'{path}: {error}') from None
    return results


def _curves(results: Results, variant: str, column: str = 'return') -> np.ndarray:
    """One row per seed of a variant: ``column`` per episode."""
    return np.array([t[column] for (v, _), t in sorted(results.items()) if v == variant])


def _variants(results: Results) -> list[str]:
    return sorted({v for v, _ in results})


def _first_last(curves: np.ndarray, window: int) -> tuple[np.ndarray, np.ndarray]:
    """Per seed, the mean of the first and of the last ``window`` episodes."""
    return curves[:, :window].mean(axis=1), curves[:, -window:].mean(axis=1)


def _claim(text: str, numbers: dict, test: TestResult | None, **extra: object) -> dict:
    """A claim of the summary; ``holds`` is the test's verdict (None: descriptive)."""
    return {'claim': text, 'numbers': numbers, 'test': None if test is None else test.as_dict(),
            'holds': None if test is None else test.holds, **extra}


def _intervals(values: dict[str, np.ndarray]) -> dict:
    """Each key's mean and 95 % interval over seeds (all null when no seed has a value)."""
    empty = {'mean': None, 'low': None, 'high': None, 'n': 0}
    return {k: mean_interval(v).as_dict() if len(v) else empty for k, v in values.items()}


def summarise_fig1(results: Results) -> dict:
    """The claims of figure 1 with their numbers and tests."""
    both, selection = _curves(results, 'skills_and_selection'), _curves(results, 'selection_only')
    window = min(WINDOW, both.shape[1] // 2)
    first, last = {}, {}
    for variant, curves in (('skills_and_selection', both), ('selection_only', selection)):
        first[variant], last[variant] = _first_last(curves, window)
    claims = [_claim(
        f'learning inside the skills gives a higher mean return than selection-only learning '
        f'over the last {window} episodes', _intervals(last),
        greater_welch(last['skills_and_selection'], last['selection_only']),
        paper='learning inside the skills is noticeably better')]
    for variant, last_values in last.items():
        claims.append(_claim(
            f'{variant} beats its own first {window} episodes',
            {'first': mean_interval(first[variant]).as_dict(),
             'last': mean_interval(last_values).as_dict()},
            greater_paired(last_values, first[variant])))
    claims.append(_claim(
        'where the learners stand against the hand-coded baseline (descriptive)',
        {'handcoded_mean_return': _baseline(results)[1],
         **_intervals(last)}, None))
    return {'claims': claims}


def _crossing(above: np.ndarray, below: np.ndarray) -> int | None:
    """The first episode from which the smoothed mean of ``above`` stays over ``below``'s."""
    over = band(smoothed(above, SMOOTHING))[0] > band(smoothed(below, SMOOTHING))[0]
    if not over[-1]:
        return None
    under = np.flatnonzero(~over)
    return int(under[-1] + 2) if under.size else 1


def summarise_fig2(results: Results) -> dict:
    """Figure 2: the normal kicker trails the strong one early and overtakes it late."""
    normal, strong = _curves(results, 'normal_kicker'), _curves(results, 'strong_kicker')
    window = min(LONG_WINDOW, normal.shape[1] // 2)
    (normal_first, normal_last), (strong_first, strong_last) = (
        _first_last(normal, window), _first_last(strong, window))
    return {'claims': [
        _claim(f'the normal kicker trails the strong one over the first {window} episodes',
               _intervals({'normal_kicker': normal_first, 'strong_kicker': strong_first}),
               greater_welch(strong_first, normal_first),
               paper='the normal kicker first trails'),
        _claim(f'the normal kicker overtakes the strong one over the last {window} episodes',
               _intervals({'normal_kicker': normal_last, 'strong_kicker': strong_last}),
               greater_welch(normal_last, strong_last),
               paper='then overtakes (over about 6000 episodes)'),
        _claim('where the curves cross and stand against the hand-coded baseline (descriptive)',
               {'normal_stays_above_strong_from_episode': _crossing(normal, strong),
                'handcoded_mean_return': _baseline(results)[1]}, None),
    ]}


PAPER_TABLE1 = {'normal_kicker': {'dribbleBall': 48.9, 'shootGoal': 37.0},
                'strong_kicker': {'dribbleBall': 30.3, 'shootGoal': 57.6}}
"""Table 1 of the paper: per cent of the choices while owning the ball."""


def owning_shares(results: Results, variant: str, window: int) -> dict[str, np.ndarray]:
    """Per seed, the per cent of the owning-the-ball choices of each offensive skill.

    Over the last ``window`` episodes; the choices of every skill count in the whole.
    """
    owned = {name: _curves(results, variant, f'own_{name}')[:, -window:].sum(axis=1)
             for name in SKILL_NAMES}
    total = np.maximum(1.0, sum(owned.values()))
    return {name: 100.0 * owned[name] / total for name in OFFENSIVE_SKILLS}


def summarise_table1(results: Results) -> dict:
    """Table 1: the normal kicker dribbles more and shoots at the goal less than the strong."""
    window = min(LONG_WINDOW, _curves(results, 'normal_kicker').shape[1] // 2)
    shares = {k: owning_shares(results, k, window) for k in ('normal_kicker', 'strong_kicker')}
    normal, strong = shares['normal_kicker'], shares['strong_kicker']
    table = {k: _intervals(v) for k, v in shares.items()}
    return {'window': window, 'table_percent': table, 'paper_percent': PAPER_TABLE1, 'claims': [
        _claim(f'the normal kicker chooses dribbleBall more than the strong kicker while owning '
               f'the ball (last {window} episodes)',
               {k: table[k]['dribbleBall'] for k in table},
               greater_welch(normal['dribbleBall'], strong['dribbleBall']),
               paper={k: PAPER_TABLE1[k]['dribbleBall'] for k in PAPER_TABLE1}),
        _claim(f'the normal kicker chooses shootGoal less than the strong kicker while owning '
               f'the ball (last {window} episodes)',
               {k: table[k]['shootGoal'] for k in table},
               greater_welch(strong['shootGoal'], normal['shootGoal']),
               paper={k: PAPER_TABLE1[k]['shootGoal'] for k in PAPER_TABLE1}),
    ]}


def shoot_goal_curves(results: Results, variant: str) -> tuple[np.ndarray, np.ndarray]:
    """Per seed and episode: shootGoal's return summed over its ended executions; how many."""
    ended = (_curves(results, variant, 'success_shootGoal')
             + _curves(results, variant, 'failure_shootGoal'))
    return _curves(results, variant, 'skill_return_shootGoal'), ended


FIG3_VARIANTS = ('skills_and_selection', 'skills_only_random_selection', 'selection_only')


def summarise_fig3(results: Results) -> dict:
    """Figure 3: the return of shootGoal is highest with both levels learning."""
    window = min(WINDOW, _curves(results, FIG3_VARIANTS[0]).shape[1] // 2)
    last, executions = {}, {}
    for variant in FIG3_VARIANTS:
        returns, ended = shoot_goal_curves(results, variant)
        sums, counts = returns[:, -window:].sum(axis=1), ended[:, -window:].sum(axis=1)
        last[variant] = sums[counts > 0] / counts[counts > 0]
        executions[variant] = counts / window
    claims = [_claim(
        f'both levels learning gives shootGoal a higher return per execution than {other} '
        f'(last {window} episodes)',
        _intervals({'skills_and_selection': last['skills_and_selection'],
                    other: last[other]}),
        greater_welch(last['skills_and_selection'], last[other]),
        paper='both levels about +50, the others -25 or less')
        for other in FIG3_VARIANTS[1:]]
    claims.append(_claim('shootGoal executions that ended, per episode (descriptive)',
                         _intervals(executions), None))
    return {'claims': claims}


PAPER_GOALS = {'learner': 0.75, 'handcoded_third_speed': 0.94, 'handcoded_full_speed': 1.37}
"""Goals per minute in the paper (the learner on the real robot; whether it still explored
there the paper does not say, so it stands beside both of ours)."""


def summarise_goals(results: Results) -> dict:
    """Goals per minute of game time of each player, with confidence intervals.

    The claims are the paper's ordering: the hand-coded player scores more at full speed than
    at 1/3 speed, and at 1/3 speed more than the learner (while learning, and greedy after).
    """
    per_minute: dict[str, list[float]] = {}
    for (variant, _), t in sorted(results.items()):
        minutes = t['steps'].sum() * CYCLE_DT / 60.0
        per_minute.setdefault(variant, []).append(float(t['goals_for'].sum() / minutes))
    rates = {k: np.array(v) for k, v in per_minute.items()}
    numbers = _intervals(rates)
    claims = [_claim('goals per minute of game time against the static goalkeeper '
                     '(descriptive)', numbers, None, paper=PAPER_GOALS),
              _claim("mean return per episode of each player (descriptive; fig1's measure)",
                     _intervals({v: _curves(results, v).mean(axis=1) for v in rates}), None)]
    for better, worse in (('handcoded_full_speed', 'handcoded_third_speed'),
                          ('handcoded_third_speed', 'learner'),
                          ('handcoded_third_speed', 'learner_greedy')):
        claims.append(_claim(
            f'{better} scores more goals per minute than {worse}',
            {better: numbers[better], worse: numbers[worse]},
            greater_welch(rates[better], rates[worse]),
            paper={k: PAPER_GOALS.get(k) for k in (better, worse)}))
    return {'claims': claims}


def diagnostics(results: Results, settings: dict[str, Setting], window: int) -> dict:
    """How each learner's skills fare in the game over its last ``window`` episodes.

    Per skill: executions started per episode and the share of those that ended which
    succeeded; per variant: the share of episodes ending in a goal for and against, and which
    skill had last kicked the ball from the fingers when each kind of goal fell.
    """
    out = {}
    for variant in _variants(results):
        if settings[variant].agent is None:
            continue

        def last(column: str, variant: str = variant) -> np.ndarray:
            return _curves(results, variant, column)[:, -window:]

        reasons = last('reason').ravel()
        skills = {}
        for name in SKILL_NAMES:
            ok, bad = last(f'success_{name}').sum(), last(f'failure_{name}').sum()
            skills[name] = {'executions_per_episode': round(float(last(f'use_{name}').mean()), 3),
                            'success_share': round(float(ok / (ok + bad)), 3)
                            if ok + bad else None}
        out[variant] = {'episodes_goal_for': round(float(np.mean(reasons == 'GOAL_FOR')), 3),
                        'episodes_goal_against': round(float(np.mean(
                            reasons == 'GOAL_AGAINST')), 3),
                        'skills': skills}
        if all('last_kick' in t for (v, _), t in results.items() if v == variant):
            kicks = last('last_kick').ravel()
            for reason in ('GOAL_FOR', 'GOAL_AGAINST'):
                by = Counter(kicks[reasons == reason])
                total = max(1, sum(by.values()))
                out[variant][f'{reason.lower()}_by_last_kick'] = {
                    k or 'no kick': round(n / total, 3) for k, n in by.most_common()}
    return out


SUMMARIES: dict[str, Callable[[Results], dict]] = {
    'fig1': summarise_fig1, 'fig2': summarise_fig2, 'table1': summarise_table1,
    'fig3': summarise_fig3, 'goals': summarise_goals}


def plot_curves(series: dict[str, np.ndarray], baseline: tuple[str, float] | None,
                ylabel: str, path: Path, title: str) -> Path:
    """Mean over seeds of each variant's smoothed curves with a 95 % band; the baseline a line."""
    fig = Figure(figsize=(8, 4.5), dpi=100)
    ax = fig.subplots()
    for i, (label, curves) in enumerate(series.items()):
        mean, low, high = band(curves)
        x = np.arange(1, mean.size + 1)
        ax.plot(x, mean, color=f'C{i}', label=label.replace('_', ' '))
        ax.fill_between(x, low, high, color=f'C{i}', alpha=0.25, linewidth=0)
    if baseline is not None:
        ax.axhline(baseline[1], color='k', linestyle='--', label=baseline[0].replace('_', ' '))
    return save_episode_plot(fig, ax, ylabel, title, path)


def plot_bars(groups: dict[str, dict[str, dict]], paper: dict[str, dict[str, float]],
              ylabel: str, path: Path, title: str) -> Path:
    """Grouped bars of intervals (``Interval.as_dict``), 95 % error bars; the paper's as marks."""
    fig = Figure(figsize=(8, 4.5), dpi=100)
    ax = fig.subplots()
    keys = list(next(iter(groups.values())))
    width = 0.8 / len(groups)
    for i, (group, values) in enumerate(groups.items()):
        x = np.arange(len(keys)) + (i - (len(groups) - 1) / 2) * width
        means = np.array([values[k]['mean'] for k in keys])
        errors = np.array([[values[k]['mean'] - values[k]['low'] for k in keys],
                           [values[k]['high'] - values[k]['mean'] for k in keys]])
        ax.bar(x, means, width, yerr=errors, capsize=3, color=f'C{i}',
               label=group.replace('_', ' '))
        marks = [(xi, paper[group][k]) for xi, k in zip(x, keys, strict=True)
                 if k in paper.get(group, {})]
        if marks:
            ax.plot(*zip(*marks, strict=True), 'k_', markersize=18, markeredgewidth=2,
                    label='paper' if i == 0 else None)
    ax.set_xticks(np.arange(len(keys)), [k.replace('_', ' ') for k in keys])
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(alpha=0.3, axis='y')
    ax.legend()
    return save_png(fig, path)


def _smoothed_returns(results: Results, variants: Sequence[str]) -> dict[str, np.ndarray]:
    return {v: smoothed(_curves(results, v), SMOOTHING) for v in variants}


def _baseline(results: Results) -> tuple[str, float]:
    return 'handcoded', float(np.mean(_curves(results, 'handcoded')))


RETURN_LABEL = f'return (mean of {SMOOTHING} episodes)'


def plot_experiment(name: str, results: Results, summary: dict, directory: Path) -> Path:
    """The experiment's PNG in the paper's style."""
    path = directory / f'{name}.png'
    if name == 'fig1':
        return plot_curves(_smoothed_returns(results, ['skills_and_selection', 'selection_only']),
                           _baseline(results), RETURN_LABEL, path,
                           'Static goalkeeper: learning inside skills or not')
    if name == 'fig2':
        return plot_curves(_smoothed_returns(results, ['normal_kicker', 'strong_kicker']),
                           _baseline(results), RETURN_LABEL, path,
                           'Against the hand-coded player at 1/3 speed: normal vs strong kicker')
    if name == 'fig3':
        series = {v: smoothed_ratio(*shoot_goal_curves(results, v), SMOOTHING)
                  for v in FIG3_VARIANTS}
        return plot_curves(series, None, f'shootGoal return per execution ({SMOOTHING} '
                           f'episodes)', path, 'Skill shootGoal in the goalkeeper game')
    if name == 'table1':
        return plot_bars(summary['table_percent'], PAPER_TABLE1,
                         '% of the choices while owning the ball', path,
                         f'Skills chosen while owning the ball (last {summary["window"]} '
                         f'episodes of fig2)')
    numbers = summary['claims'][0]['numbers']
    return plot_bars({'goals per minute': numbers}, {'goals per minute': PAPER_GOALS},
                     'goals per minute of game time', path,
                     'Goals against the static goalkeeper')


RUN_FILE = 'run.json'
"""What a directory's episodes are of (seeds, episodes, pre-training) and each task's seconds."""




def _load_run(directory: Path, run: dict) -> dict[str, float | None]:
    """The finished tasks (CSV file -> seconds it took) of an earlier run of the same kind."""
    try:
        done = json.loads((directory / RUN_FILE).read_text())
    except (OSError, ValueError):
        return {}
    if not isinstance(done, dict) or {k: done.get(k) for k in run} != run:
        return {}
    tasks = done.get('task_seconds')
    return {k: v for k, v in tasks.items() if (directory / k).is_file()} if isinstance(
        tasks, dict) else {}


def _save_run(directory: Path, run: dict, task_seconds: dict[str, float | None]) -> None:
    directory.mkdir(parents=True, exist_ok=True)
    with atomic_path(directory / RUN_FILE) as tmp:
        tmp.write_text(json.dumps({**run, 'task_seconds': task_seconds}, indent=2) + '\n')


def _run_tasks(name: str, seeds: int, episodes: int, workers: int, directory: Path,
               pretrain_executions: int, resume: bool) -> tuple[Results, dict]:
    """Play the tasks of an experiment in worker processes, writing each one's CSV as it ends.

    With ``resume``, the tasks an earlier run of the same seeds, episodes and pre-training
    finished (``run.json``) are read back instead. Returns the episodes and the run record.
    """
    run = {'experiment': name, 'seeds': seeds, 'episodes': episodes,
           'pretrain_executions': pretrain_executions}
    task_seconds = _load_run(directory, run) if resume else {}
    tasks = [Task(name, variant, seed, episodes, pretrain_executions)
             for variant in VARIANTS[name] for seed in range(seeds)]
    todo = [t for t in tasks if _task_file(t.variant, t.seed) not in task_seconds]
    _save_run(directory, run, task_seconds)
    start = time.monotonic()
    failed = []
    with multiprocessing.get_context('fork').Pool(workers) as pool:
        for task, rows, seconds in pool.imap_unordered(run_task, todo):
            if isinstance(rows, str):
                failed.append(_task_file(task.variant, task.seed))
                print(f'{name}: {task.variant} seed {task.seed} FAILED after {seconds:.0f} s:\n'
                      f'{rows}', file=sys.stderr, flush=True)
                continue
            file = _task_file(task.variant, task.seed)
            write_csv(directory / file, rows)
            task_seconds[file] = round(seconds, 1)
            _save_run(directory, run, task_seconds)
            print(f'{name}: {task.variant} seed {task.seed} done in {seconds:.0f} s '
                  f'({len(task_seconds)}/{len(tasks)}, {time.monotonic() - start:.0f} s)',
                  file=sys.stderr, flush=True)
    if failed:
        raise ExperimentError(f'{name}: {len(failed)} of {len(tasks)} tasks failed '
                              f'({", ".join(failed)}); the others are kept in {directory}, '
                              f'--resume plays only what is missing')
    return read_results(directory, name, seeds), {
        'resumed_tasks': len(tasks) - len(todo),
        'task_seconds_total': round(sum(v or 0.0 for v in task_seconds.values()), 1)}


def run_experiment(name: str, seeds: int, episodes: int, workers: int, out: Path,
                   pretrain_executions: int, resume: bool = False) -> dict:
    """Run an experiment's tasks, write its outputs, return its summary.

    A derived experiment reads its source's episodes, playing only the source's tasks that no
    earlier run of the same seeds, episodes and pre-training finished in ``out``; with
    ``resume`` every experiment does so (a run that stopped goes on; a finished one is only
    summarised and plotted again).
    """
    start = time.monotonic()
    source = DERIVED.get(name, name)
    results, record = _run_tasks(source, seeds, episodes, workers, out / source,
                                 pretrain_executions, resume or name in DERIVED)
    summary = SUMMARIES[name](results)
    summary['diagnostics'] = diagnostics(results, VARIANTS[source],
                                         min(WINDOW, max(1, episodes // 2)))
    summary.update(experiment=name, seeds=seeds, episodes=episodes, workers=workers,
                   pretrain_executions=pretrain_executions, episodes_from=str(out / source),
                   **record)
    directory = out / name
    directory.mkdir(parents=True, exist_ok=True)
    summary['plot'] = str(plot_experiment(name, results, summary, directory))
    summary['wall_seconds'] = round(time.monotonic() - start, 1)
    with atomic_path(directory / 'summary.json') as tmp:
        tmp.write_text(json.dumps(summary, indent=2) + '\n')
    return summary


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``ros2 run learner_node experiment``."""
    parser = argparse.ArgumentParser(prog='ros2 run learner_node experiment',
                                     description=__doc__.split('\n')[0])
    parser.add_argument('name', choices=[*EXPERIMENTS, 'all'])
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
    parser.add_argument('--resume', action='store_true',
                        help='keep the tasks an earlier run of the same seeds, episodes and '
                        'pre-training finished in --out, play only the others (a stopped run '
                        'goes on; a finished one is summarised and plotted again)')
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    if args.seeds < 1 or args.workers < 1 or args.pretrain < 1 or (
            args.episodes is not None and args.episodes < 2):
        parser.error('--seeds, --workers and --pretrain must be positive, --episodes >= 2')
    for name in (EXPERIMENTS if args.name == 'all' else [args.name]):
        try:
            summary = run_experiment(name, args.seeds, args.episodes or DEFAULT_EPISODES[name],
                                     args.workers, args.out, args.pretrain, args.resume)
        except ExperimentError as error:
            print(f'experiment: {error}', file=sys.stderr)
            return 1
        for claim in summary['claims']:
            verdict = {True: 'HOLDS', False: 'does not hold', None: '(descriptive)'}[
                claim['holds']]
            print(f"{name}: {claim['claim']}: {verdict}")
        print(f'{name}: {summary["wall_seconds"]} s ({summary["resumed_tasks"]} tasks kept '
              f'from an earlier run); outputs in {args.out / name}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
