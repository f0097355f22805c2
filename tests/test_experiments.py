"""Experiments: statistics on known data, and smoke runs with the outputs' shape."""

from __future__ import annotations

import csv
import io
import json
import math
import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from conftest import wait_until
from PIL import Image

from learner_node import trainer
from learner_node.experiments import (
    DERIVED,
    EXPERIMENTS,
    VARIANTS,
    ExperimentError,
    Setting,
    Table,
    Task,
    chosen_variants,
    decomposition,
    freeze,
    handcoded_episode,
    pretrained,
    read_results,
    run_experiment,
    summarise_fig2,
    summarise_fig3,
    summarise_table1,
)
from learner_node.experiments.claims import demo_window, selector_calibration, summarise_demo
from learner_node.experiments.decomposition import (
    handcoded_choice_returns,
    measure,
    scenario_stats,
)
from learner_node.experiments.pretraining import pretrained_agent
from learner_node.experiments.progress import Progress
from learner_node.experiments.settings import play
from learner_node.experiments.skills import run_skills
from learner_node.hierarchy import SELECTION_STEP_REWARD, AgentConfig, HierarchicalAgent
from learner_node.skill_variants import APPROACH_LOOSE_STARTS
from learner_node.skills import SKILL_NAMES
from learner_node.stats import (
    band,
    greater_paired,
    greater_than,
    greater_welch,
    mean_interval,
    smoothed,
    smoothed_ratio,
)
from learner_node.trainer import CSV_FIELDS, play_episode
from sim_node.config import NORMAL_KICKER, WorldConfig
from sim_node.world import World
from soccer_bringup.processes import Child
from worldmodel_node.features import Features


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
    above = greater_than([1.0, 2.0, 3.0], 0.0)
    # mean 2, sd 1: t = 2 / (1 / sqrt 3) = 3.4641
    assert above.statistic == pytest.approx(3.4641016) and above.holds
    assert not greater_than([1.0, 2.0, 3.0], 2.5).holds and not greater_than([4.0], 0.0).holds
    assert greater_welch([1.0, 1.0], [1.0, 1.0]).as_dict()['p_value'] is None
    assert not greater_welch([9.0], [1.0, 2.0]).holds  # one value: no test


def test_smoothing_and_bands() -> None:
    curves = np.array([[0.0, 2.0, 4.0], [2.0, 4.0, 6.0]])
    assert smoothed(curves, 2).tolist() == [[0.0, 1.0, 3.0], [2.0, 3.0, 5.0]]
    mean, low, high = band(curves)
    assert mean.tolist() == [1.0, 3.0, 5.0] and np.all(low < mean) and np.all(high > mean)
    # Return per execution over the last 2 episodes: (returns) / (executions).
    ratio = smoothed_ratio(np.array([[10.0, 0.0, 30.0, 0.0]]), np.array([[1.0, 0.0, 2.0, 0.0]]), 2)
    assert ratio[0, :3].tolist() == [10.0, 10.0, 15.0] and ratio[0, 3] == 15.0
    assert np.isnan(smoothed_ratio(np.zeros((1, 2)), np.zeros((1, 2)), 2)).all()


def test_handcoded_returns_count_like_the_learner() -> None:
    summary = handcoded_episode(World(seed=1), 'goalkeeper')
    goals = summary.goals_for - summary.goals_against
    assert summary.episode_return == pytest.approx(SELECTION_STEP_REWARD * summary.steps
                                                   + 100.0 * goals)
    slow = handcoded_episode(World(seed=1), 'goalkeeper', speed=1.0 / 3.0)
    assert slow.steps != summary.steps


@pytest.mark.parametrize('name', EXPERIMENTS)
def test_smoke_runs_write_their_outputs(name: str, tmp_path: Path) -> None:
    summary = run_experiment(name, seeds=2, episodes=4, workers=2, out=tmp_path,
                             pretrain_executions=10)
    directory, played = tmp_path / name, tmp_path / DERIVED.get(name, name)
    for variant in VARIANTS[DERIVED.get(name, name)]:
        for seed in (0, 1):
            with (played / f'{variant}_seed{seed}.csv').open() as f:
                rows = list(csv.DictReader(f))
            assert len(rows) == 4 and list(rows[0]) == list(CSV_FIELDS)
    saved = json.loads((directory / 'summary.json').read_text())
    assert saved['experiment'] == name and saved['seeds'] == 2
    assert saved['claims'] and all({'claim', 'numbers', 'test', 'holds'} <= set(c)
                                   for c in saved['claims'])
    assert saved == json.loads(json.dumps(summary))
    with Image.open(directory / f'{name}.png') as png:
        assert png.format == 'PNG'
    # Reproducible: the same seeds give the same episodes, whatever the workers.
    again = run_experiment(name, seeds=2, episodes=4, workers=1, out=tmp_path / 'again',
                           pretrain_executions=10)
    assert again['claims'] == summary['claims']


def test_the_skills_experiment_writes_its_measures_and_targets(tmp_path: Path) -> None:
    summary = run_skills([3, 4], pretrain=5, executions=3, episodes=2, workers=2,
                         out=tmp_path)
    directory = tmp_path / 'skills'
    assert summary['seeds'] == [3, 4]
    assert {f.name for f in directory.iterdir()} == {  # seeds 3 on, beside any of 0 on
        'seed3.json', 'seed4.json', 'summary_seed_base3.json', 'skills_seed_base3.png'}
    assert set(summary['game']) == {'all_handcoded', 'all_learned',
                                    *(f'only_{n}' for n in SKILL_NAMES)}
    assert len(summary['claims']) == 3 + len(SKILL_NAMES)
    assert all(isinstance(c['holds'], bool) for c in summary['claims'])
    # Each target carries its two sides' numbers, for `ros2 run learner_node claims`.
    sides = summary['claims'][0]['numbers']
    assert sides['all_learned']['mean'] == summary['game']['all_learned']['mean']
    assert sides['all_handcoded']['high'] == summary['game']['all_handcoded']['high']
    assert set(summary['claims'][1]['numbers']) == {f'only_{SKILL_NAMES[0]}', 'all_handcoded'}
    rates = summary['scenarios']['approachBall']['handcoded']['success_rate']
    assert all(0.0 <= r <= 1.0 for r in rates['values'])
    assert json.loads((directory / 'summary_seed_base3.json').read_text()) == json.loads(
        json.dumps(summary))
    # A seed fixes its measures, in any process.
    again = run_skills([4], pretrain=5, executions=3, episodes=2, workers=1,
                       out=tmp_path / 'again')
    assert again['game']['all_learned']['values'] == summary['game']['all_learned'][
        'values'][1:]
    executions = summary['game_executions']
    assert set(executions) == set(summary['game'])
    assert set(executions['only_shootGoal']) <= {'shootGoal'}
    assert all(set(m) == {'per_episode', 'success_rate', 'cycles_to_success',
                          'cycles_per_episode', 'stalled_failures', 'timeouts',
                          'own_goals_per_episode', 'starts_at_opponent', 'starts_at_wall',
                          'success_at_opponent', 'success_at_wall', 'success_in_open'}
               for skills in executions.values() for m in skills.values())


def test_approach_is_measured_where_its_target_was_set_whatever_it_pre_trains_in(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """The skills experiment's yardstick stays: approachBall timed from balls in view anywhere.

    Also for the approach tried with loose balls in its pre-training scenario.
    """
    started = []
    reset = trainer.reset
    monkeypatch.setattr(trainer, 'reset', lambda world, name, reason: (
        started.append(name), reset(world, name, reason))[1])
    agent = HierarchicalAgent(AgentConfig(skill_overrides=(
        ('approachBall', APPROACH_LOOSE_STARTS),)), seed=0)
    stats = scenario_stats(World(seed=0), agent, 'approachBall', 4)
    assert started == ['approachBall'] * 4 and stats.executions == 4
    trainer.run_skill(World(seed=0), agent, 'approachBall')
    assert started[-1] == 'approachBallLoose'


def test_the_game_under_the_handcoded_choice_tells_how_each_skills_executions_went() -> None:
    agent = HierarchicalAgent(seed=1)
    freeze(agent)
    returns, played = handcoded_choice_returns(World(seed=7), agent, (), 20)
    assert len(returns) == 20
    # The hand-coded approach, as measured in the game: it mostly gets the ball, mostly
    # from close by, and every execution started is one of the 20 episodes' own.
    approach = played['approachBall']
    assert approach.success_rate > 0.75 and approach.cycles_to_success < 20
    assert approach.per_episode * 20 == pytest.approx(round(approach.per_episode * 20))
    assert approach.stalled_failures + approach.timeouts <= 1 - approach.success_rate + 1e-9
    # The cycles of the ended executions fit into the episodes (600 cycles at most each).
    assert 0 < sum(e.cycles_per_episode for e in played.values()) <= 600
    # Untrained learned skills swapped in do worse at their job than the hand-coded ones.
    _, learned = handcoded_choice_returns(World(seed=7), agent, ('approachBall',), 20)
    assert set(learned) >= {'approachBall'}
    assert learned['approachBall'].cycles_per_episode > approach.cycles_per_episode


def test_the_game_tells_where_each_skills_executions_began_and_how_they_fared(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """At the opponent, at a wall or in the open: shares and success rates that add up."""
    agent = HierarchicalAgent(seed=1)
    freeze(agent)
    world, places = World(seed=7), []
    place = decomposition.place
    monkeypatch.setattr(decomposition, 'place', lambda f, field: (
        places.append(place(f, field)), places[-1])[1])
    _, played = handcoded_choice_returns(world, agent, (), 20)
    assert len(places) == round(sum(e.per_episode for e in played.values()) * 20)
    assert {'opponent', 'wall', 'open'} <= set(places)  # the keeper's goal mouth, the walls
    for e in played.values():
        assert 0.0 <= e.starts_at_opponent + e.starts_at_wall <= 1.0
        rates = [(r, share) for r, share in (
            (e.success_at_opponent, e.starts_at_opponent), (e.success_at_wall, e.starts_at_wall),
            (e.success_in_open, 1 - e.starts_at_opponent - e.starts_at_wall))
            if r is not None]
        assert all(0.0 <= r <= 1.0 for r, _ in rates)
        assert min(r for r, _ in rates) - 1e-9 <= e.success_rate <= max(
            r for r, _ in rates) + 1e-9
    field = world.config.field
    assert decomposition.place(Features(x=0.0, y=field.half_width - 0.1), field) == 'wall'
    assert decomposition.place(Features(x=field.half_length - 0.1), field) == 'wall'
    assert decomposition.place(Features(opp_visible=True, opp_dist=0.6), field) == 'opponent'
    assert decomposition.place(Features(opp_visible=False, opp_dist=0.6), field) == 'open'


def test_each_game_variant_of_the_skills_experiment_plays_as_if_alone() -> None:
    """A variant's episodes are those it plays on a fresh agent: none draws what another left.

    Barely pre-trained skills tie often, and their ties are the agent generator's draws.
    """
    seed, executions, episodes = 2, 6, 2
    result = measure(seed, executions, 3, episodes)
    for variant, learned in (('only_turnBall', ('turnBall',)), ('all_learned', SKILL_NAMES)):
        agent = pretrained_agent(seed, executions, AgentConfig(), NORMAL_KICKER)
        freeze(agent)
        world = World(WorldConfig(kicker=NORMAL_KICKER), seed=seed + 2000)
        returns, _ = handcoded_choice_returns(world, agent, learned, episodes)
        assert result['game'][variant] == float(returns.mean()), variant


def test_every_own_goal_in_the_game_is_put_down_to_the_skill_that_ran() -> None:
    """Also those of skills whose terms do not end on one (only the two kicks' do)."""
    agent = HierarchicalAgent(seed=1)
    freeze(agent)
    world = World(seed=4)
    learned = [name for name in SKILL_NAMES if name != 'shootAway']
    _, played = handcoded_choice_returns(world, agent, learned, 40)
    # The untrained turn carries the ball into its own goal once in these 40 episodes.
    assert played['turnBall'].own_goals_per_episode * 40 == pytest.approx(1)
    assert sum(e.own_goals_per_episode for e in played.values()) * 40 == pytest.approx(
        world.goals_against)


def test_a_learned_skill_is_chosen_only_inside_its_domain(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """Where the hand-coded player would clear facing its own goal, a learned turnBall turns."""
    agent = HierarchicalAgent(seed=1)
    freeze(agent)
    runner, starts = agent.skills['shootAway'], []
    start = runner.start

    def recorded(f: Features) -> object:
        starts.append(f)
        return start(f)

    monkeypatch.setattr(runner, 'start', recorded)
    _, played = handcoded_choice_returns(World(seed=4), agent, ('shootAway',), 40)
    assert starts and all(runner.skill.applicable(f) for f in starts)
    # The hand-coded clearance runs six times as often (1.05 an episode against 0.175): there
    # the own goal was ahead, and turnBall took over.
    _, handcoded = handcoded_choice_returns(World(seed=4), agent, (), 40)
    assert handcoded['shootAway'].per_episode > played['shootAway'].per_episode


def test_no_skill_starts_on_an_episodes_last_world_model(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """Its start would be counted as an execution that never ran a cycle."""
    world, started = World(seed=4), []
    start = decomposition._ChosenSkill.start

    def recorded(self: object, f: Features) -> object:
        started.append(world.done)
        return start(self, f)

    monkeypatch.setattr(decomposition._ChosenSkill, 'start', recorded)
    agent = HierarchicalAgent(seed=1)
    freeze(agent)
    _, played = handcoded_choice_returns(world, agent, (), 20)
    assert started and all(done is None for done in started)
    assert sum(e.per_episode for e in played.values()) * 20 == len(started)


def test_an_episode_whose_first_world_model_is_refused_is_played_on(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """The simulator stops the robot for it, as in the graph, before any skill was chosen."""
    perceive, calls = decomposition.perceive, []

    def refuse_the_first(processor: object, model: object) -> object:
        calls.append(model)
        return None if len(calls) == 1 else perceive(processor, model)

    monkeypatch.setattr(decomposition, 'perceive', refuse_the_first)
    agent = HierarchicalAgent(seed=1)
    freeze(agent)
    returns, played = handcoded_choice_returns(World(seed=4), agent, (), 2)
    assert len(returns) == 2 and len(calls) > 2 and sum(e.per_episode for e in played.values())


def test_skills_are_pre_trained_even_when_the_game_does_not_learn_them() -> None:
    agent = pretrained(Task('fig1', 'selection_only', 0, 1, 20), AgentConfig(learn_skills=False))
    assert all(np.count_nonzero(r.learner.weights) for r in agent.skills.values())
    assert not any(r.learner.learning for r in agent.skills.values())
    assert agent.selector.learning


def synthetic(episodes: int, **columns: np.ndarray | float) -> Table:
    """A task's episodes: zeros except the given columns."""
    table = {name: np.zeros(episodes) for name in CSV_FIELDS}
    table['reason'] = np.full(episodes, 'TIMEOUT')
    for name, values in columns.items():
        table[name] = np.broadcast_to(np.asarray(values, dtype=float), (episodes,)).copy()
    return table


def test_table1_shares_on_known_choices() -> None:
    results = {}
    for seed in range(5):
        results[('normal_kicker', seed)] = synthetic(
            10, own_dribbleBall=5 + seed % 2, own_shootGoal=3, own_turnBall=2)
        results[('strong_kicker', seed)] = synthetic(
            10, own_dribbleBall=2, own_shootGoal=6 + seed % 2, own_turnBall=2)
    summary = summarise_table1(results)
    assert summary['window'] == 5
    normal = summary['table_percent']['normal_kicker']
    # seeds 0, 2, 4: 5 of 10 dribbles; seeds 1, 3: 6 of 11.
    assert normal['dribbleBall']['mean'] == pytest.approx((3 * 50.0 + 2 * 600 / 11) / 5)
    assert summary['table_percent']['strong_kicker']['shootAway']['mean'] == 0.0
    assert [c['holds'] for c in summary['claims']] == [True, True]
    swapped = {(('strong_kicker' if v == 'normal_kicker' else 'normal_kicker'), s): t
               for (v, s), t in results.items()}
    assert [c['holds'] for c in summarise_table1(swapped)['claims']] == [False, False]


def test_demo_claims_compare_each_seeds_last_episodes_with_its_first() -> None:
    results = {}
    for seed in range(4):
        # 150 episodes of 200 cycles (20 s): 5 goals in the first 50, 10 + seed in the last 50.
        goals = np.zeros(150)
        goals[:5], goals[100:110 + seed] = 1.0, 1.0
        returns = np.where(goals > 0, 80.0, -20.0)
        results[('learner', seed)] = synthetic(150, steps=200.0, goals_for=goals,
                                               goals_against=float(seed == 0), **{
                                                   'return': returns})
    summary = summarise_demo(results)
    assert summary['window'] == 50 == demo_window(150) and demo_window(30) == 10
    returns, rates, described = summary['claims']
    # first: 5 goals of +80 and 45 timeouts of -20 = -10 an episode; last: 10 + seed goals.
    assert returns['numbers']['first']['mean'] == pytest.approx(-10.0)
    assert returns['numbers']['last']['mean'] == pytest.approx(-20.0 + 100.0 * 11.5 / 50)
    assert returns['holds'] is True and rates['holds'] is True
    # 5 goals in 50 x 20 s = 1000 s: 0.3 a minute.
    assert rates['numbers']['first']['mean'] == pytest.approx(0.3)
    assert described['numbers']['against_per_episode']['mean'] == pytest.approx(0.25)
    assert described['test'] is None
    results = {k: {**t, 'return': t['return'][::-1].copy()} for k, t in results.items()}
    assert summarise_demo(results)['claims'][0]['holds'] is False  # worse late: fails


def test_a_setting_cuts_its_episodes_at_its_own_timeout() -> None:
    setting = VARIANTS['demo']['learner']
    episodes = play(setting, Task('demo', 'learner', 0, 6, pretrain=5))
    # 20 s at 10 Hz, and the state the time limit is seen in (counted in every episode)
    assert max(e.steps for e in episodes) <= 201 and 'TIMEOUT' in {e.reason for e in episodes}
    with pytest.raises(ValueError, match='episode_timeout needs a learner'):
        Setting('goalkeeper', episode_timeout=20.0)
    with pytest.raises(ValueError, match='positive'):
        Setting('goalkeeper', AgentConfig(), episode_timeout=0.0)


def test_fig2_claims_on_crossing_curves() -> None:
    episodes, rng = 400, np.random.default_rng(0)
    results = {}
    for seed in range(5):
        # The normal kicker scores every 2nd episode and concedes every 4th (every 8th in seed
        # 1); the strong one scores and concedes as often, in seed 0 twice as often.
        results[('normal_kicker', seed)] = synthetic(
            episodes, **{'return': np.linspace(-300, -100, episodes) + rng.normal(0, 5, episodes),
                         'goals_for': np.arange(episodes) % 2 == 0,
                         'goals_against': np.arange(episodes) % (8 if seed == 1 else 4) == 1})
        results[('strong_kicker', seed)] = synthetic(
            episodes, **{'return': -200 + rng.normal(0, 5, episodes),
                         'goals_for': np.arange(episodes) % 2 == 0,
                         'goals_against': np.arange(episodes) % (1 if seed == 0 else 2) == 0})
        results[('handcoded', seed)] = synthetic(episodes, **{'return': -50.0})
    claims = summarise_fig2(results)['claims']
    assert [c['holds'] for c in claims[:2]] == [True, True]
    assert claims[3]['numbers']['difference']['mean'] == pytest.approx((4 * 0.25 + 0.375) / 5)
    assert claims[3]['claim'].startswith('the normal kicker wins') and claims[3]['holds']
    assert claims[4]['numbers']['goals_against_per_episode']['mean'] == pytest.approx(0.6)
    assert claims[4]['holds'] is False  # level in four seeds, behind in one
    crossing = claims[2]['numbers']['normal_stays_above_strong_from_episode']
    # The 100-episode trailing mean of the rising line passes -200 about 50 episodes late.
    assert 230 <= crossing <= 275
    assert claims[2]['numbers']['handcoded_mean_return'] == -50.0
    flat = {k: t if k[0] != 'normal_kicker' else synthetic(episodes, **{'return': -250.0})
            for k, t in results.items()}
    flat_claims = summarise_fig2(flat)['claims']
    assert flat_claims[1]['holds'] is False
    assert flat_claims[2]['numbers']['normal_stays_above_strong_from_episode'] is None


def test_fig3_return_per_execution_on_known_data() -> None:
    results = {}
    for seed in range(5):
        # Both levels, per episode: even seeds 1 success + 1 failure returning -20 in all
        # (-10 an execution), odd seeds 2 successes + 1 failure returning 70 (70/3 each).
        results[('skills_and_selection', seed)] = synthetic(
            10, success_shootGoal=1 + seed % 2, failure_shootGoal=1,
            skill_return_shootGoal=-20.0 + 90.0 * (seed % 2))
        for other in ('skills_only_random_selection', 'selection_only'):
            results[(other, seed)] = synthetic(
                10, success_shootGoal=0, failure_shootGoal=2 + seed % 2,
                skill_return_shootGoal=-220.0 - 110.0 * (seed % 2))
        results[('selection_only', seed)]['failure_shootGoal'][:] = 0  # none ended: no value
        results[('selection_only', seed)]['skill_return_shootGoal'][:] = 0
    claims = summarise_fig3(results)['claims']
    both = claims[0]['numbers']['skills_and_selection']
    assert both['mean'] == pytest.approx((3 * -10.0 + 2 * 70.0 / 3) / 5)
    assert claims[0]['numbers']['skills_only_random_selection']['mean'] == pytest.approx(-110.0)
    assert claims[0]['holds'] is True
    assert claims[1]['numbers']['selection_only']['n'] == 0 and claims[1]['holds'] is False
    assert claims[2]['test']['test'] == 'one-sample t-test, one-sided'
    assert claims[2]['holds'] is False  # -10 and +23.3 a shot: the mean is not clearly above 0
    assert claims[3]['numbers']['selection_only']['mean'] == 0.0


def test_a_stopped_run_resumes_and_bad_files_are_named(tmp_path: Path) -> None:
    first = run_experiment('fig1', seeds=1, episodes=3, workers=1, out=tmp_path,
                           pretrain_executions=5)
    directory = tmp_path / 'fig1'
    results = read_results(directory, 'fig1', 1)
    assert results[('handcoded', 0)]['return'].shape == (3,)
    assert set(results[('selection_only', 0)]) == set(CSV_FIELDS)
    assert first['resumed_tasks'] == 0
    # A run stopped after two of its three tasks: resuming plays only the third.
    (directory / 'selection_only_seed0.csv').unlink()
    resumed = run_experiment('fig1', seeds=1, episodes=3, workers=1, out=tmp_path,
                             pretrain_executions=5, resume=True)
    assert resumed['resumed_tasks'] == 2 and resumed['claims'] == first['claims']
    assert set(resumed['diagnostics']['skills_and_selection']) >= {
        'goal_for_by_last_kick', 'goal_against_by_last_kick', 'selector_calibration'}
    # Other lengths are not resumed from: everything is played again.
    longer = run_experiment('fig1', seeds=1, episodes=4, workers=1, out=tmp_path,
                            pretrain_executions=5, resume=True)
    assert longer['resumed_tasks'] == 0
    assert read_results(directory, 'fig1', 1)[('handcoded', 0)]['return'].shape == (4,)
    # CSVs of the versions before (no calibration, then no last_kick either) still read; what
    # needs the missing columns is left out.
    for columns, left_out in ((3, 'selector_calibration'), (1, 'goal_for_by_last_kick')):
        for path in directory.glob('*.csv'):
            with path.open(newline='') as f:
                rows = [row[:-columns] for row in csv.reader(f)]
            with path.open('w', newline='') as f:
                csv.writer(f).writerows(rows)
        older = run_experiment('fig1', seeds=1, episodes=4, workers=1, out=tmp_path,
                               pretrain_executions=5, resume=True)
        assert older['resumed_tasks'] == 3 and older['claims'] == longer['claims']
        assert left_out not in older['diagnostics']['skills_and_selection']
    bad = directory / 'handcoded_seed0.csv'
    bad.write_text('episode,return\n1,2\n')
    with pytest.raises(ValueError, match=r'handcoded_seed0\.csv'):
        read_results(directory, 'fig1', 1)


def test_two_sets_of_seeds_in_one_directory_keep_their_summaries_and_resume(
        tmp_path: Path) -> None:
    """Seeds 1 on beside seeds 0 on: neither's summary or figure is overwritten.

    Resuming either plays nothing again.
    """
    first = run_experiment('fig1', seeds=1, episodes=3, workers=1, out=tmp_path,
                           pretrain_executions=5)
    other = run_experiment('fig1', seeds=1, episodes=3, workers=1, out=tmp_path,
                           pretrain_executions=5, seed_base=1)
    directory = tmp_path / 'fig1'
    assert json.loads((directory / 'summary.json').read_text())['claims'] == first['claims']
    assert json.loads((directory / 'summary_seed_base1.json').read_text())['seed_base'] == 1
    assert (directory / 'fig1.png').is_file() and other['plot'].endswith('fig1_seed_base1.png')
    for base, summary in ((0, first), (1, other)):
        resumed = run_experiment('fig1', seeds=1, episodes=3, workers=1, out=tmp_path,
                                 pretrain_executions=5, seed_base=base, resume=True)
        assert resumed['resumed_tasks'] == 3 and resumed['claims'] == summary['claims']


def test_a_crossed_learner_plays_with_the_other_learners_selector() -> None:
    """Crossing is a second learner's selector over this learner's skills.

    With a learner trained alike the greedy episodes are the learner's own; with the
    selection-only learner's selector they differ.
    """
    task = Task('crossed', 'x', 2, 6, 10)
    own = play(Setting('goalkeeper', AgentConfig(), greedy_after=True), task)
    alike = play(Setting('goalkeeper', AgentConfig(), greedy_after=True,
                         selector_from=AgentConfig()), task)
    other = play(Setting('goalkeeper', AgentConfig(), greedy_after=True,
                         selector_from=AgentConfig(learn_skills=False)), task)
    assert len(own) == len(other) == 6
    assert own == alike
    assert [e.skill_use for e in other] != [e.skill_use for e in own]
    with pytest.raises(ValueError, match='selector_from needs'):
        Setting('goalkeeper', AgentConfig(), selector_from=AgentConfig())


def test_a_swapped_skill_plays_with_its_weights_from_before_the_game() -> None:
    """Swapping is one skill's weights from after pre-training, the rest the learner's own.

    Skills that did not learn in the game play the same when swapped back; a skill that did
    plays otherwise.
    """
    task = Task('swapped', 'x', 2, 6, 10)
    frozen = Setting('goalkeeper', AgentConfig(learn_skills=False), greedy_after=True)
    assert play(replace(frozen, pretrained_skills=SKILL_NAMES), task) == play(frozen, task)
    both = Setting('goalkeeper', AgentConfig(), greedy_after=True)
    own = play(both, task)
    swapped = play(replace(both, pretrained_skills=('approachBall',)), task)
    assert len(own) == len(swapped) == 6 and own != swapped
    with pytest.raises(ValueError, match='pretrained_skills needs'):
        Setting('goalkeeper', AgentConfig(), pretrained_skills=('approachBall',))
    with pytest.raises(ValueError, match='names no skill: kickBall'):
        Setting('goalkeeper', AgentConfig(), greedy_after=True, pretrained_skills=('kickBall',))


def test_a_frozen_agent_explores_and_learns_nothing() -> None:
    agent = pretrained(Task('goals', 'learner_greedy', 3, 1, 20), AgentConfig())
    freeze(agent)
    learners = [agent.selector, *(r.learner for r in agent.skills.values())]
    before = [learner.weights.copy() for learner in learners]
    world = World(seed=3)
    for _ in range(3):
        play_episode(world, agent, 'goalkeeper')
    assert all(learner.params.epsilon == 0.0 and not learner.learning for learner in learners)
    assert all(np.array_equal(b, learner.weights) for b, learner in zip(before, learners,
                                                                          strict=True))


def test_a_failing_task_keeps_the_others_for_resume(tmp_path: Path,
                                                    monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(VARIANTS['fig1'], 'broken', Setting('no_such_scenario'))
    with pytest.raises(ExperimentError, match=r'2 of 8 tasks failed \(broken_seed'):
        run_experiment('fig1', seeds=2, episodes=3, workers=2, out=tmp_path,
                       pretrain_executions=5)
    kept = sorted(p.name for p in (tmp_path / 'fig1').glob('*.csv'))
    assert len(kept) == 6 and not any(k.startswith('broken') for k in kept)
    monkeypatch.delitem(VARIANTS['fig1'], 'broken')
    resumed = run_experiment('fig1', seeds=2, episodes=3, workers=2, out=tmp_path,
                             pretrain_executions=5, resume=True)
    assert resumed['resumed_tasks'] == 6


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


@pytest.mark.parametrize('tty', [True, False], ids=['terminal', 'pipe'])
def test_progress_counts_done_running_and_failed(tty: bool) -> None:
    out = _Terminal() if tty else io.StringIO()
    with Progress('fig1', total=4, done=1, slots=2, file=out) as progress:
        progress.finished('handcoded seed 0', 2.0, None)
        progress.finished('handcoded seed 1', 3.0, 'Traceback: boom')
    text = out.getvalue()
    assert 'fig1: handcoded seed 0 done in 2 s (2/4, ' in text
    assert 'fig1: handcoded seed 1 FAILED after 3 s:\nTraceback: boom\n' in text
    assert '3/4 tasks, 1 running, 1 failed' in text
    # A terminal's bar is redrawn in place; into a pipe every status is a line of its own.
    assert ('\r' in text and '%|' in text) if tty else ('\r' not in text and '%|' not in text)
    if not tty:
        first = 'fig1: 1/4 tasks, 2 running, 0 failed [00:00 elapsed, ? left]'
        assert text.splitlines()[0] == first


def test_a_pooled_run_ends_without_leaking_a_semaphore(tmp_path: Path) -> None:
    # tqdm's default lock made a process-shared semaphore in every pool worker, and the
    # resource tracker warned of it at each experiment's end.
    run = subprocess.run([sys.executable, '-m', 'learner_node.experiments.cli', 'fig1',
                          '--seeds', '2', '--episodes', '2', '--pretrain', '3', '--workers', '2',
                          '--out', str(tmp_path)], capture_output=True, text=True, timeout=240)
    assert run.returncode == 0, run.stderr
    assert 'fig1: 6/6 tasks, 0 running, 0 failed' in run.stderr
    assert 'resource_tracker' not in run.stderr, run.stderr


def test_the_ablation_plays_a_choice_of_its_variants(tmp_path: Path) -> None:
    """``variants`` plays only those, beside all_changes; the others' CSVs are not written."""
    summary = run_experiment('ablation', seeds=1, episodes=2, workers=1, out=tmp_path,
                             pretrain_executions=3, variants=['dribble_to_range'])
    assert summary['variants'] == ['all_changes', 'dribble_to_range']
    assert sorted(p.name for p in (tmp_path / 'ablation').glob('*.csv')) == [
        'all_changes_seed0.csv', 'dribble_to_range_seed0.csv']
    assert set(summary['diagnostics']) == {'all_changes', 'dribble_to_range'}
    assert [c['claim'] for c in summary['claims']][2:] == [
        'all_changes scores more goals per minute than dribble_to_range']
    with pytest.raises(ValueError, match='no variant kick_harder'):
        chosen_variants('ablation', ['kick_harder'])
    with pytest.raises(ValueError, match=r'only the ablation .* not fig1'):
        chosen_variants('fig1', ['handcoded'])
    assert chosen_variants('table1') == tuple(VARIANTS['fig2'])


def test_the_selectors_calibration_is_per_choice_within_a_seed_then_over_seeds() -> None:
    choices = np.array([[2, 2], [1, 3]])
    chosen = np.array([[10.0, 6.0], [4.0, 8.0]])
    received = np.array([[4.0, 2.0], [1.0, 3.0]])
    assert selector_calibration(choices, chosen, received) == {
        'chosen_value': 3.5, 'received': 1.25, 'choices_per_episode': 2.0}


def _group_members(pgid: int) -> list[int]:
    """Live (not zombie) processes of a process group, from /proc."""
    members = []
    for stat in Path('/proc').glob('[0-9]*/stat'):
        try:
            fields = stat.read_text().rsplit(')', 1)[1].split()
        except OSError:  # ended meanwhile
            continue
        if int(fields[2]) == pgid and fields[0] != 'Z':
            members.append(int(stat.parent.name))
    return members


@pytest.mark.parametrize('sig', [signal.SIGTERM, signal.SIGINT], ids=['sigterm', 'sigint'])
def test_a_stopped_experiment_ends_its_workers_with_it(spawn: Callable[..., Child], sig: int,
                                                       tmp_path: Path) -> None:
    # Before, SIGTERM killed the driver alone and its pool workers played their tasks on,
    # orphans, for as long as a task takes (fig2's: tens of minutes).
    run = spawn('experiment', sys.executable, '-m', 'learner_node.experiments.cli', 'fig1',
                '--seeds', '2', '--episodes', '5000', '--pretrain', '3', '--workers', '2',
                '--out', str(tmp_path))
    pgid = run.process.pid
    # The driver, the forkserver, the resource tracker and both workers; then the workers'
    # start-up (a stop in the middle of a worker's fork can leave the forkserver a traceback).
    assert wait_until(lambda: len(_group_members(pgid)) >= 5, timeout=120), run.output()
    time.sleep(2.0)
    os.kill(run.process.pid, sig)  # the driver alone, as `kill` or a scheduler sends it
    run.process.wait(timeout=60)
    assert run.poll() == 130, run.output()
    assert wait_until(lambda: not _group_members(pgid), timeout=30), _group_members(pgid)
    text = run.output()
    assert 'experiment: stopped; the tasks that finished are kept in' in text
    assert 'Traceback' not in text, text
    record = json.loads((tmp_path / 'fig1' / 'run.json').read_text())
    assert record['experiment'] == 'fig1' and record['episodes'] == 5000  # kept for --resume
