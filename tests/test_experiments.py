"""Experiments: statistics on known data, and smoke runs with the outputs' shape."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from learner_node.experiments import VARIANTS, Task, handcoded_episode, pretrained, run_experiment
from learner_node.hierarchy import AgentConfig
from learner_node.stats import band, greater_paired, greater_welch, mean_interval, smoothed
from learner_node.trainer import CSV_FIELDS
from sim_node.world import World


def test_mean_interval_is_the_t_interval() -> None:
    interval = mean_interval([1.0, 2.0, 3.0, 4.0, 5.0])
    # mean 3, sd sqrt(2.5), t(0.975, 4) = 2.776445: half width 1.963243
    assert interval.mean == 3.0 and interval.n == 5
    assert interval.high - 3.0 == pytest.approx(2.776445 * math.sqrt(2.5) / math.sqrt(5),
                                                rel=1e-6)
    assert mean_interval([7.0]).low == 7.0
    with pytest.raises(ValueError):
        mean_interval([])


def test_one_sided_tests_on_known_samples() -> None:
    a, b = [5.1, 4.9, 5.3, 5.0, 5.2], [4.0, 4.2, 3.9, 4.1, 4.3]
    welch = greater_welch(a, b)
    # t = (5.1 - 4.1) / sqrt(0.025/5 + 0.025/5) = 10
    assert welch.statistic == pytest.approx(10.0) and welch.holds
    assert not greater_welch(b, a).holds
    paired = greater_paired([2.0, 3.0, 4.0], [1.0, 1.5, 3.5])
    # differences 1, 1.5, 0.5: mean 1, sd 0.5, t = 1 / (0.5 / sqrt 3) = 3.4641
    assert paired.statistic == pytest.approx(3.4641016) and paired.holds
    assert greater_welch([1.0, 1.0], [1.0, 1.0]).as_dict()['p_value'] is None


def test_smoothing_and_bands() -> None:
    curves = np.array([[0.0, 2.0, 4.0], [2.0, 4.0, 6.0]])
    assert smoothed(curves, 2).tolist() == [[0.0, 1.0, 3.0], [2.0, 3.0, 5.0]]
    mean, low, high = band(curves)
    assert mean.tolist() == [1.0, 3.0, 5.0] and np.all(low < mean) and np.all(high > mean)


def test_handcoded_returns_count_like_the_learner() -> None:
    summary = handcoded_episode(World(seed=1), 'goalkeeper')
    goals = summary.goals_for - summary.goals_against
    assert summary.episode_return == pytest.approx(-summary.steps + 100.0 * goals)
    slow = handcoded_episode(World(seed=1), 'goalkeeper', speed=1.0 / 3.0)
    assert slow.steps != summary.steps


@pytest.mark.parametrize('name', list(VARIANTS))
def test_smoke_runs_write_their_outputs(name: str, tmp_path: Path) -> None:
    summary = run_experiment(name, seeds=2, episodes=4, workers=2, out=tmp_path,
                             pretrain_executions=10)
    directory = tmp_path / name
    for variant in VARIANTS[name]:
        for seed in (0, 1):
            with (directory / f'{variant}_seed{seed}.csv').open() as f:
                rows = list(csv.DictReader(f))
            assert len(rows) == 4 and list(rows[0]) == list(CSV_FIELDS)
    saved = json.loads((directory / 'summary.json').read_text())
    assert saved['experiment'] == name and saved['seeds'] == 2
    assert saved['claims'] and all({'claim', 'numbers', 'test', 'holds'} <= set(c)
                                   for c in saved['claims'])
    assert saved == json.loads(json.dumps(summary))
    if name == 'fig1':
        with Image.open(directory / 'fig1.png') as png:
            assert png.format == 'PNG'
    # Reproducible: the same seeds give the same episodes, whatever the workers.
    again = run_experiment(name, seeds=2, episodes=4, workers=1, out=tmp_path / 'again',
                           pretrain_executions=10)
    assert again['claims'] == summary['claims']


def test_skills_are_pre_trained_even_when_the_game_does_not_learn_them() -> None:
    agent = pretrained(Task('fig1', 'selection_only', 0, 1, 20), AgentConfig(learn_skills=False))
    assert all(np.count_nonzero(r.learner.weights) for r in agent.skills.values())
    assert not any(r.learner.learning for r in agent.skills.values())
    assert agent.selector.learning
