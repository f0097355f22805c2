"""Pre-trained agents shared between tasks: the same episodes as pre-training anew, bit for bit."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from learner_node.experiments import pretraining
from learner_node.experiments.decomposition import measure
from learner_node.experiments.executors import LOCAL, PoolExecutor, RayExecutor
from learner_node.experiments.pretraining import (
    PRETRAINED_DIR,
    code_of,
    pretrained_agent,
    pretraining_key,
    shared_pretraining,
)
from learner_node.experiments.runner import run_task
from learner_node.experiments.settings import Task
from learner_node.hierarchy import AgentConfig
from learner_node.skill_variants import APPROACH_FITTED
from learner_node.skills import SKILLS
from sim_node.config import NORMAL_KICKER, STRONG_KICKER

PRETRAIN, EPISODES, SEED = 8, 3, 5


def _rows(experiment: str, variant: str, directory: Path | None) -> list[list]:
    return run_task(Task(experiment, variant, SEED, EPISODES, PRETRAIN,
                         None if directory is None else str(directory)))


def test_tasks_that_share_a_pre_trained_agent_play_the_same_episodes(tmp_path: Path) -> None:
    # The first task pre-trains and saves; the others load its skills, each keeping its own
    # switches and selector (skills frozen, random selection, a crossed selector, a swapped
    # skill, one joint selector tiling).
    cases = [('fig1', 'skills_and_selection'), ('fig1', 'selection_only'),
             ('fig3', 'skills_only_random_selection'),
             ('crossed', 'game_skills_selection_only_selector'),
             ('swapped', 'pretrained_turnBall'), ('ablation', 'joint_selector_tiling')]
    for experiment, variant in cases:
        assert _rows(experiment, variant, tmp_path) == _rows(experiment, variant, None), variant
    assert len(list(tmp_path.glob('*.npz'))) == 1


def test_a_kept_agent_is_loaded_not_pre_trained_again(tmp_path: Path,
                                                      monkeypatch: pytest.MonkeyPatch) -> None:
    first = pretrained_agent(SEED, PRETRAIN, AgentConfig(), NORMAL_KICKER, tmp_path)

    def refuse(*args: object, **kwargs: object) -> None:
        raise AssertionError('pre-trained again')

    monkeypatch.setattr(pretraining, 'pretrain', refuse)
    config = AgentConfig(learn_selection=False, random_selection=True, selector_groups=None,
                         selector_table_size=2**14)
    second = pretrained_agent(SEED, PRETRAIN, config, NORMAL_KICKER, tmp_path)
    assert second.selector.weights.shape != first.selector.weights.shape
    for name, runner in first.skills.items():
        np.testing.assert_array_equal(second.skills[name].learner.weights,
                                      runner.learner.weights)
    assert second.rng.bit_generator.state == first.rng.bit_generator.state
    assert second.config.random_selection and not second.config.learn_selection
    assert second.selector.learning is False


def test_a_damaged_file_is_pre_trained_again_and_replaced(tmp_path: Path,
                                                          capsys: pytest.CaptureFixture) -> None:
    expected = _rows('fig1', 'selection_only', None)
    key = pretraining_key(SEED, PRETRAIN, AgentConfig(), NORMAL_KICKER)
    damaged = tmp_path / f'{key}.npz'
    damaged.write_bytes(b'not a checkpoint')
    assert _rows('fig1', 'selection_only', tmp_path) == expected
    assert 'pre-training again' in capsys.readouterr().err
    assert _rows('fig1', 'selection_only', tmp_path) == expected
    assert damaged.stat().st_size > 1000
    assert [p.name for p in tmp_path.iterdir()] == [damaged.name]


def test_the_name_tells_apart_whatever_pre_training_depends_on(
        monkeypatch: pytest.MonkeyPatch) -> None:
    base = pretraining_key(SEED, PRETRAIN, AgentConfig(), NORMAL_KICKER)
    same = [AgentConfig(learn_skills=False), AgentConfig(random_selection=True),
            AgentConfig(selection_step_reward=-1.0), AgentConfig(selector_groups=None)]
    assert all(pretraining_key(SEED, PRETRAIN, c, NORMAL_KICKER) == base for c in same)
    fitted = AgentConfig(skill_overrides=(('approachBall', APPROACH_FITTED),))
    others = {pretraining_key(SEED + 1, PRETRAIN, AgentConfig(), NORMAL_KICKER),
              pretraining_key(SEED, PRETRAIN + 1, AgentConfig(), NORMAL_KICKER),
              pretraining_key(SEED, PRETRAIN, AgentConfig(), STRONG_KICKER),
              pretraining_key(SEED, PRETRAIN, fitted, NORMAL_KICKER),
              pretraining_key(SEED, PRETRAIN, AgentConfig(
                  skill_params=replace(AgentConfig().skill_params, lam=0.9)), NORMAL_KICKER)}
    assert len(others) == 5 and base not in others
    # A skill defined on the spot has no name to be told apart by: not kept.
    unnamed = replace(SKILLS['approachBall'], max_cycles=99)
    assert pretraining_key(SEED, PRETRAIN, AgentConfig(
        skill_overrides=(('approachBall', unnamed),)), NORMAL_KICKER) is None
    # An edited tree never reads the files of another.
    monkeypatch.setattr(pretraining, 'source_fingerprint', lambda: 'edited')
    assert pretraining_key(SEED, PRETRAIN, AgentConfig(), NORMAL_KICKER) != base


def test_comments_docstrings_and_layout_do_not_change_the_code_pre_training_is_keyed_on() -> None:
    source = 'X = 1\n\n\ndef f(a):\n    return a + X\n'
    edited = ('"""A module."""\n# a comment\nX = 1\n"""X\'s docstring."""\n\n\n'
              'def f(a):  # noted\n    """Adds X."""\n    return (a\n            + X)\n')
    assert code_of(edited) == code_of(source)
    assert code_of(source.replace('X = 1', 'X = 2')) != code_of(source)
    assert code_of(source.replace('a + X', 'X + a')) != code_of(source)
    # A string that is used is code.
    assert code_of('X = "a"\n') != code_of('X = "b"\n')


def test_the_source_fingerprint_is_of_the_code(monkeypatch: pytest.MonkeyPatch) -> None:
    """It hashes each module's ``code_of``, not its bytes (which change with every docstring)."""
    real = pretraining.source_fingerprint()
    monkeypatch.setattr(pretraining, 'code_of', lambda source: '')
    pretraining.source_fingerprint.cache_clear()
    try:
        assert pretraining.source_fingerprint() != real
    finally:
        pretraining.source_fingerprint.cache_clear()


def test_only_workers_of_this_machine_share_pre_trained_agents() -> None:
    assert PoolExecutor(2).local and RayExecutor(LOCAL).local
    assert not RayExecutor('auto').local and not RayExecutor('head:6379').local


def test_a_run_removes_the_files_of_other_source_trees(tmp_path: Path,
                                                        capsys: pytest.CaptureFixture) -> None:
    directory = tmp_path / PRETRAINED_DIR
    directory.mkdir()
    mine = pretraining_key(SEED, PRETRAIN, AgentConfig(), NORMAL_KICKER)
    kept = [directory / f'{mine}.npz', directory / f'{mine}.npz.prev']
    stale = [directory / f'{"0" * 12}-{"1" * 32}.npz', directory / 'unnamed.npz']
    for path in (*kept, *stale):
        path.write_bytes(b'x' * 1000)
    assert shared_pretraining(tmp_path, RayExecutor('auto')) is None
    assert all(path.exists() for path in (*kept, *stale))  # a remote run does not touch them
    assert shared_pretraining(tmp_path, PoolExecutor(2)) == str(directory)
    assert sorted(directory.iterdir()) == sorted(kept)
    assert f'removed 2 pre-trained agents of other source trees from {directory}' in (
        capsys.readouterr().err)
    assert shared_pretraining(tmp_path / 'new', PoolExecutor(2)) == str(
        tmp_path / 'new' / PRETRAINED_DIR)  # nothing there yet: nothing to remove


def test_the_skills_experiment_shares_its_seeds_pre_training(tmp_path: Path) -> None:
    assert measure(SEED, PRETRAIN, 3, 2, pretrained_dir=tmp_path) == measure(SEED, PRETRAIN, 3, 2)
    assert len(list(tmp_path.glob('*.npz'))) == 1
    assert _rows('fig1', 'selection_only', tmp_path) == _rows('fig1', 'selection_only', None)
    assert len(list(tmp_path.glob('*.npz'))) == 1
