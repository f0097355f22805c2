"""Checkpoints: exact round trip, survival of a kill, clear refusals, the previous one kept."""

from __future__ import annotations

import json
import os
import re
import signal
import stat
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from learner_node import checkpoint
from learner_node.checkpoint import CheckpointError, load, previous_path, save
from learner_node.hierarchy import AgentConfig, HierarchicalAgent
from learner_node.skill_variants import APPROACH_DIMS_FITTED, APPROACH_SEES_KEEPER
from learner_node.skills import SKILLS
from learner_node.trainer import play_episode
from sim_node.world import World


def trained(seed: int = 0, episodes: int = 3) -> tuple[HierarchicalAgent, World]:
    agent, world = HierarchicalAgent(seed=seed), World(seed=seed)
    for _ in range(episodes):
        play_episode(world, agent, 'goalkeeper')
    return agent, world


def same_weights(a: HierarchicalAgent, b: HierarchicalAgent) -> bool:
    return np.array_equal(a.selector.weights, b.selector.weights) and all(
        np.array_equal(a.skills[n].learner.weights, b.skills[n].learner.weights)
        for n in a.skills)


def test_round_trip_is_exact_and_the_next_actions_are_the_same(tmp_path: Path) -> None:
    agent, _ = trained()
    save(agent, tmp_path / 'ck.npz')
    copy = HierarchicalAgent(seed=99)
    assert load(copy, tmp_path / 'ck.npz') == tmp_path / 'ck.npz'
    assert same_weights(agent, copy)
    assert (copy.episodes, copy.total_steps) == (agent.episodes, agent.total_steps)
    assert copy.owning_choices == agent.owning_choices
    assert [copy.skills[n].steps for n in copy.skills] == [agent.skills[n].steps
                                                            for n in agent.skills]
    # Same weights, same generator state: the same episode, return for return.
    a = play_episode(World(seed=5), agent, 'goalkeeper')
    b = play_episode(World(seed=5), copy, 'goalkeeper')
    assert (a.episode_return, a.steps, a.skill_use) == (b.episode_return, b.steps, b.skill_use)


def test_saving_keeps_the_previous_checkpoint_and_fallback_uses_it(tmp_path: Path) -> None:
    path = tmp_path / 'ck.npz'
    agent, world = trained(episodes=1)
    save(agent, path)
    first_episodes = agent.episodes
    play_episode(world, agent, 'goalkeeper')
    save(agent, path)
    assert previous_path(path).is_file()
    path.write_bytes(path.read_bytes()[:1000])  # the newest is damaged
    with pytest.raises(CheckpointError, match='truncated or corrupt'):
        load(HierarchicalAgent(), path)
    restored = HierarchicalAgent()
    assert load(restored, path, fallback=True) == previous_path(path)
    assert restored.episodes == first_episodes


@pytest.mark.parametrize('damage', ['truncate', 'garbage', 'empty'])
def test_a_damaged_file_is_refused_with_its_name_and_loads_nothing(tmp_path: Path,
                                                                   damage: str) -> None:
    path = tmp_path / 'ck.npz'
    save(trained(episodes=1)[0], path)
    data = path.read_bytes()
    path.write_bytes({'truncate': data[: len(data) // 2], 'garbage': b'\x00' * 4096,
                      'empty': b''}[damage])
    fresh = HierarchicalAgent(seed=3)
    before = fresh.selector.weights.copy()
    with pytest.raises(CheckpointError, match=str(path)):
        load(fresh, path)
    assert np.array_equal(fresh.selector.weights, before) and fresh.episodes == 0


def test_an_incompatible_checkpoint_is_refused(tmp_path: Path) -> None:
    path = tmp_path / 'ck.npz'
    agent = HierarchicalAgent(AgentConfig(selector_table_size=1024))
    save(agent, path)
    with pytest.raises(CheckpointError, match='shape'):
        load(HierarchicalAgent(), path)
    with pytest.raises(CheckpointError, match='no such checkpoint'):
        load(HierarchicalAgent(), tmp_path / 'missing.npz')


def test_a_checkpoint_of_the_old_skill_definitions_is_refused(tmp_path: Path,
                                                               monkeypatch: pytest.MonkeyPatch
                                                               ) -> None:
    path = tmp_path / 'v9.npz'
    monkeypatch.setattr(checkpoint, 'VERSION', 9)
    save(HierarchicalAgent(), path)
    monkeypatch.undo()
    with pytest.raises(CheckpointError, match=r'version 9, this learner reads version 10 .*'
                                              'pre-train again'):
        load(HierarchicalAgent(), path)


SAVER = """
import sys
from learner_node.checkpoint import save
from learner_node.hierarchy import HierarchicalAgent
agent = HierarchicalAgent(seed=1)
print('ready', flush=True)
i = 0
while True:
    agent.episodes = i
    agent.selector.weights[:] = i
    save(agent, sys.argv[1])
    i += 1
"""


def test_a_kill_during_saving_leaves_a_complete_checkpoint(tmp_path: Path) -> None:
    path = tmp_path / 'ck.npz'
    for delay in (0.3, 0.45, 0.6):
        proc = subprocess.Popen([sys.executable, '-c', SAVER, str(path)],
                                stdout=subprocess.PIPE, text=True)
        try:
            assert proc.stdout.readline() == 'ready\n'
            time.sleep(delay)  # let it save a number of times, then kill it mid-way
            os.kill(proc.pid, signal.SIGKILL)
        finally:
            proc.kill()
            proc.wait()
        agent = HierarchicalAgent()
        load(agent, path)
        assert np.all(agent.selector.weights == agent.episodes)
    save(agent, path)  # the next save clears what the killed ones left
    assert sorted(p.name for p in tmp_path.iterdir()) == ['ck.npz', 'ck.npz.prev']


def _craft(path: Path, change: Callable[[dict, dict[str, np.ndarray]], None]) -> None:
    """Rewrite a saved checkpoint with ``change`` applied to its metadata and arrays."""
    with np.load(path) as data:
        arrays = {name: data[name] for name in data.files}
    meta = json.loads(arrays.pop('meta').tobytes().decode())
    change(meta, arrays)
    arrays['meta'] = np.frombuffer(json.dumps(meta).encode(), dtype=np.uint8)
    with path.open('wb') as out:
        np.savez(out, **arrays)


def _set(keys: str, value: object) -> Callable[[dict, dict], None]:
    def change(meta: dict, _: dict) -> None:
        *parents, last = keys.split('.')
        for key in parents:
            meta = meta[key]
        meta[last] = value
    return change


def _weights(name: str, make: Callable[[np.ndarray], np.ndarray]) -> Callable[[dict, dict], None]:
    def change(_: dict, arrays: dict[str, np.ndarray]) -> None:
        arrays[name] = make(arrays[name])
    return change


CRAFTED = {
    'config.skill_params': _set('config.skill_params.trace_cutoff', '0.01'),
    'config.selection_params': _set('config.selection_params.alpha', 7.0),
    'config.interrupt_margin': _set('config.interrupt_margin', '10'),
    'config.learn_skills': _set('config.learn_skills', 'yes'),
    'config.selection_step_reward': _set('config.selection_step_reward', 1e308),
    'complex128': _weights('selector', lambda w: w.astype(np.complex128) + 1j),
    'skill_shootGoal holds weights beyond': _weights('skill_shootGoal', lambda w: w + 1e308),
    'owning_choices.shootGoal': _set('owning_choices', {'shootGoal': 'many'}),
    "'kickHarder'": _set('owning_choices', {'kickHarder': 3}),
    'episodes': _set('episodes', 10**30),
    'total_steps': _set('total_steps', -1),
    'skills.turnBall.steps': _set('skills.turnBall.steps', 2.5),
    'rng': _set('rng', {'bit_generator': 'PCG64', 'state': 'x'}),
}


@pytest.mark.parametrize('field', list(CRAFTED))
def test_a_crafted_checkpoint_is_refused_naming_the_field(tmp_path: Path, field: str) -> None:
    path = tmp_path / 'ck.npz'
    save(trained(episodes=1)[0], path)
    _craft(path, CRAFTED[field])
    fresh = HierarchicalAgent(seed=3)
    before = fresh.selector.weights.copy()
    with pytest.raises(CheckpointError, match=re.escape(field)) as refused:
        load(fresh, path)
    assert str(path) in str(refused.value)
    assert np.array_equal(fresh.selector.weights, before) and fresh.episodes == 0


def test_a_save_cut_short_never_leaves_prev_the_same_file_as_the_checkpoint(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """A kill before each of a save's renames in turn (the first, or all but the last)."""
    path, agent = tmp_path / 'ck.npz', HierarchicalAgent(seed=1)
    for generation in range(2):
        agent.episodes = generation
        save(agent, path)
    real_replace = os.replace
    for done in (0, 1):
        calls = []

        def replace(src: str, dst: str, calls: list = calls, done: int = done) -> None:
            if len(calls) == done:
                raise KeyboardInterrupt  # stands for the kill
            calls.append(dst)
            real_replace(src, dst)

        agent.episodes = 2 + done
        monkeypatch.setattr(checkpoint.os, 'replace', replace)
        with pytest.raises(KeyboardInterrupt):
            save(agent, path)
        monkeypatch.setattr(checkpoint.os, 'replace', real_replace)
        assert not path.samefile(previous_path(path))
        newest, before = HierarchicalAgent(), HierarchicalAgent()
        load(newest, path)
        load(before, previous_path(path))
        assert newest.episodes > before.episodes
        save(agent, path)  # a whole save puts things right again


def test_a_checkpoint_gets_the_mode_the_umask_gives(tmp_path: Path) -> None:
    old = os.umask(0o027)
    try:
        path = save(HierarchicalAgent(), tmp_path / 'ck.npz')
        save(HierarchicalAgent(), path)
    finally:
        os.umask(old)
    assert stat.S_IMODE(path.stat().st_mode) == 0o640
    assert stat.S_IMODE(previous_path(path).stat().st_mode) == 0o640


def test_a_checkpoint_learned_over_other_features_is_refused(tmp_path: Path) -> None:
    """Weights of the same shape over other tiles would load silently and act at random."""
    path = tmp_path / 'fitted.npz'
    fitted = replace(SKILLS['approachBall'], dims=APPROACH_DIMS_FITTED)
    save(HierarchicalAgent(AgentConfig(skill_overrides=(('approachBall', fitted),))), path)
    with pytest.raises(CheckpointError, match=r'approachBall was learned over the features '
                                              r"\[\['ball_dist', 0.0, 4.0, 16, False\]"):
        load(HierarchicalAgent(), path)
    load(HierarchicalAgent(AgentConfig(skill_overrides=(('approachBall', fitted),))), path)


def test_a_checkpoint_learned_with_other_actions_is_refused(tmp_path: Path) -> None:
    """As many actions that command other turns would load silently and act at random."""
    path = tmp_path / 'fixed.npz'
    gains = SKILLS['approachBall'].omega_levels
    fixed = replace(SKILLS['approachBall'], steer_gains=False,
                    omega_levels=tuple(g / 6.0 for g in gains))
    save(HierarchicalAgent(AgentConfig(skill_overrides=(('approachBall', fixed),))), path)
    with pytest.raises(CheckpointError, match=r"approachBall was learned over the actions "
                                              r"{'steer_gains': False, 'actions': \[\[0.0, 0.0, "
                                              r"False\], \[0.0, 0.25"):
        load(HierarchicalAgent(), path)


def test_a_checkpoint_learned_over_other_feature_groups_is_refused(tmp_path: Path) -> None:
    """The same features tiled in other groups index other tiles: refused, named."""
    path = tmp_path / 'groups.npz'
    sees = AgentConfig(skill_overrides=(('approachBall', APPROACH_SEES_KEEPER),))
    save(HierarchicalAgent(sees), path)
    regrouped = replace(APPROACH_SEES_KEEPER, groups=(tuple(d.name for d in
                                                            APPROACH_SEES_KEEPER.dims),))
    with pytest.raises(CheckpointError, match=r"approachBall was learned over the feature groups "
                                              r"\[\['ball_dist', 'ball_angle', 'v'\], "):
        load(HierarchicalAgent(AgentConfig(skill_overrides=(('approachBall', regrouped),))),
             path)
    load(HierarchicalAgent(sees), path)
