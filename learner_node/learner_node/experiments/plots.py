"""Each experiment's figure in the paper's style.

Curves: the mean over seeds of the 100-episode moving mean, a shaded 95 % confidence band and
the baseline as a line; bars with 95 % intervals (table1, goals) and the paper's numbers as marks.
"""

from __future__ import annotations

import textwrap
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from learner_node.experiments.claims import (
    DEMO_SMOOTHING,
    FIG3_VARIANTS,
    PAPER_GOALS,
    PAPER_TABLE1,
    SMOOTHING,
    handcoded_baseline,
    shoot_goal_curves,
)
from learner_node.experiments.results import Results, seed_curves
from learner_node.experiments.settings import DEMO_EPISODE_TIMEOUT
from learner_node.plots import save_episode_plot, save_png
from learner_node.stats import band, smoothed, smoothed_ratio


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
    # two lines per label at most, so that six bars' names do not run into each other
    ax.set_xticks(np.arange(len(keys)), [textwrap.fill(k.replace('_', ' '), 14) for k in keys])
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(alpha=0.3, axis='y')
    ax.legend()
    return save_png(fig, path)


def _smoothed_returns(results: Results, variants: Sequence[str]) -> dict[str, np.ndarray]:
    return {v: smoothed(seed_curves(results, v), SMOOTHING) for v in variants}


RETURN_LABEL = f'return (mean of {SMOOTHING} episodes)'
GREEDY_TITLES = {'crossed': "fig1's learners crossed: whose skills, whose selector",
                 'swapped': "fig1's both-levels learner, one skill as after pre-training"}
"""The experiments drawn as bars of their variants' greedy return, with their titles."""


def plot_experiment(name: str, results: Results, summary: dict, directory: Path,
                    suffix: str = '') -> Path:
    """The experiment's PNG in the paper's style, ``directory/<name><suffix>.png``."""
    path = directory / f'{name}{suffix}.png'
    if name == 'fig1':
        return plot_curves(_smoothed_returns(results, ['skills_and_selection', 'selection_only']),
                           handcoded_baseline(results), RETURN_LABEL, path,
                           'Static goalkeeper: learning inside skills or not')
    if name == 'fig2':
        return plot_curves(_smoothed_returns(results, ['normal_kicker', 'strong_kicker']),
                           handcoded_baseline(results), RETURN_LABEL, path,
                           'Against the hand-coded player at 1/3 speed: normal vs strong kicker')
    if name == 'fig3':
        series = {v: smoothed_ratio(*shoot_goal_curves(results, v), SMOOTHING)
                  for v in FIG3_VARIANTS}
        return plot_curves(series, None, f'shootGoal return per execution ({SMOOTHING} '
                           f'episodes)', path, 'Skill shootGoal in the goalkeeper game')
    if name == 'demo':
        return plot_curves({'learner': smoothed(seed_curves(results, 'learner'), DEMO_SMOOTHING)},
                           None, f'return (mean of {DEMO_SMOOTHING} episodes)', path,
                           f'make demo over seeds: the static goalkeeper, '
                           f'{DEMO_EPISODE_TIMEOUT:g} s episodes')
    if name == 'table1':
        return plot_bars(summary['table_percent'], PAPER_TABLE1,
                         '% of the choices while owning the ball', path,
                         f'Skills chosen while owning the ball (last {summary["window"]} '
                         f'episodes of fig2)')
    numbers = summary['claims'][0]['numbers']
    if name in GREEDY_TITLES:
        return plot_bars({'greedy return': numbers}, {}, 'return per episode (greedy)', path,
                         GREEDY_TITLES[name])
    if name == 'ablation':
        return plot_bars({'goals per minute': numbers}, {}, 'goals per minute of game time',
                         path, f'Ablation: each change taken back, or a design tried\n(last '
                         f'{summary["window"]} of the goalkeeper episodes)')
    return plot_bars({'goals per minute': numbers}, {'goals per minute': PAPER_GOALS},
                     'goals per minute of game time', path,
                     'Goals against the static goalkeeper')
