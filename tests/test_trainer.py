"""The headless trainer: its command line (pre-training, games, CSV, checkpoints, stopping).

Bad arguments and checkpoints are refused.
"""

from __future__ import annotations

import csv
import os
import re
import signal
import subprocess
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from conftest import ROS2, wait_until

from learner_node import trainer
from learner_node.checkpoint import load
from learner_node.hierarchy import AgentConfig, HierarchicalAgent
from learner_node.skill_variants import APPROACH_FINGER_GAP
from learner_node.skills import SKILLS
from learner_node.stop import StopRequest
from learner_node.trainer import CSV_FIELDS
from sim_node.world import World
from soccer_bringup.processes import Child


def train(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([ROS2, 'run', 'learner_node', 'train', '--quiet', *args],
                          capture_output=True, text=True, timeout=300)


def test_pretrain_then_play_with_the_checkpoint(tmp_path: Path) -> None:
    checkpoint = tmp_path / 'learner.npz'
    pre = train('--skill', 'approachBall', '--episodes', '20', '--checkpoint', str(checkpoint),
                '--collisions')
    assert pre.returncode == 0, pre.stderr
    assert checkpoint.is_file()
    # 20 times approachBall's pretrain_factor (3) executions, fewer than the window of 100: the
    # rate says over how many it is.
    executions = 20 * SKILLS['approachBall'].pretrain_factor
    rate = re.search(r'approachBall: success [\d.]+ % of the last (\d+) judged executions'
                     r'(?:, (\d+) more cut by the time limit)?\n', pre.stdout)
    assert rate and int(rate[1]) + int(rate[2] or 0) == executions == 60, pre.stdout
    assert re.search(r'approachBall: [\d,]+ tiles seen in a table of 32,768, hash collision '
                     r'rate [\d.]+ %', pre.stdout)
    game = train('--scenario', 'goalkeeper', '--episodes', '4', '--seed', '2',
                 '--checkpoint', str(checkpoint), '--out', str(tmp_path / 'out'))
    assert game.returncode == 0, game.stderr
    assert f'loaded {checkpoint} (episode 0)' in game.stderr
    assert f'saved {checkpoint} (episode 4)' in game.stderr
    rows = list(csv.reader((tmp_path / 'out' / 'episodes.csv').open()))
    assert tuple(rows[0]) == CSV_FIELDS and len(rows) == 5
    assert [int(r[0]) for r in rows[1:]] == [1, 2, 3, 4]
    again = train('--scenario', 'goalkeeper', '--episodes', '2', '--checkpoint', str(checkpoint))
    assert f'saved {checkpoint} (episode 6)' in again.stderr  # the counter carries on


def test_same_seed_same_returns(tmp_path: Path) -> None:
    def returns(out: Path) -> list[str]:
        result = train('--episodes', '3', '--seed', '7', '--out', str(out))
        assert result.returncode == 0, result.stderr
        return [r[1] for r in csv.reader((out / 'episodes.csv').open())][1:]
    assert returns(tmp_path / 'a') == returns(tmp_path / 'b')


def test_bad_arguments_and_checkpoints_are_refused(tmp_path: Path) -> None:
    bad = train('--skill', 'juggleBall')
    assert bad.returncode == 2 and '--skill must be one of' in bad.stderr
    assert train('--episodes', '0').returncode == 2
    broken = tmp_path / 'broken.npz'
    broken.write_bytes(b'not a checkpoint')
    result = train('--episodes', '1', '--checkpoint', str(broken))
    assert result.returncode == 1 and str(broken) in result.stderr
    assert broken.read_bytes() == b'not a checkpoint'  # nothing overwritten


def test_a_stopped_trainer_saves_what_it_learned(spawn: Callable[..., Child],
                                                 tmp_path: Path) -> None:
    # Ctrl-C or SIGTERM used to end it where it was: every episode since the last
    # --checkpoint-every was lost, or half a weight update saved.
    checkpoint, out = tmp_path / 'learner.npz', tmp_path / 'out'
    run = spawn('train', ROS2, 'run', 'learner_node', 'train', '--quiet', '--episodes',
                '100000', '--checkpoint-every', '0', '--checkpoint', str(checkpoint),
                '--out', str(out))
    assert wait_until((out / 'episodes.csv').is_file, timeout=180), run.output()
    os.kill(run.process.pid, signal.SIGTERM)
    run.process.wait(timeout=60)
    assert run.poll() == 130, run.output()
    assert 'train: stopped before the end, as asked' in run.output()
    episodes = int(re.search(rf'saved {re.escape(str(checkpoint))} \(episode (\d+)\)',
                             run.output())[1])
    rows = list(csv.reader((out / 'episodes.csv').open()))[1:]
    assert len(rows) == episodes >= 50  # every episode played is in the CSV and the checkpoint
    agent = HierarchicalAgent(AgentConfig())
    load(agent, checkpoint)
    assert agent.episodes == episodes


def test_train_and_pretrain_stop_between_two_steps() -> None:
    agent, world = HierarchicalAgent(AgentConfig(), seed=1), World(seed=1)
    asked = []

    def after(n: int) -> Callable[[], bool]:
        asked.clear()
        return lambda: asked.append(1) or len(asked) > n

    assert len(trainer.train(agent, world, 'goalkeeper', 10, stop=after(3))) == 3
    assert agent.episodes == 3
    rates = trainer.pretrain(agent, world, ['searchBall', 'turnBall'], 50, show=False,
                             stop=after(5))
    assert list(rates) == ['searchBall']  # stopped within it, turnBall not begun
    assert rates['searchBall'].judged + rates['searchBall'].cut == 4


def test_a_skill_pre_trains_alike_whichever_skills_come_before_it() -> None:
    """A skill's pre-training draws are its own: alone, after others, or after another design."""
    def turn_weights(config: AgentConfig, names: list[str]) -> np.ndarray:
        agent, world = HierarchicalAgent(config, seed=3), World(seed=3)
        state, world_state = agent.rng.bit_generator.state, world.rng.bit_generator.state
        trainer.pretrain(agent, world, names, 12, show=False)
        assert agent.rng.bit_generator.state == state  # the game's draws are untouched
        assert world.rng.bit_generator.state == world_state
        assert all(r.learner.rng is agent.rng for r in agent.skills.values())
        return agent.skills['turnBall'].learner.weights.copy()

    alone = turn_weights(AgentConfig(), ['turnBall'])
    assert alone.any()  # it learned something
    changed = AgentConfig(skill_overrides=(('approachBall', APPROACH_FINGER_GAP),))
    for names in (['approachBall', 'searchBall', 'turnBall'], ['searchBall', 'turnBall']):
        assert np.array_equal(turn_weights(AgentConfig(), names), alone)
        assert np.array_equal(turn_weights(changed, names), alone)
    other = HierarchicalAgent(seed=3)
    trainer.pretrain(other, World(seed=4), ['turnBall'], 12, show=False)
    assert not np.array_equal(other.skills['turnBall'].learner.weights, alone)  # the seed's


def test_pre_training_resumed_draws_anew(monkeypatch: pytest.MonkeyPatch) -> None:
    """A second round of pre-training (as from a checkpoint) does not replay the first's starts."""
    seeds = []

    class Recorded(World):
        def __init__(self, *args, seed: int = 0, **kwargs) -> None:
            seeds.append(seed)
            super().__init__(*args, seed=seed, **kwargs)

    monkeypatch.setattr(trainer, 'World', Recorded)
    agent = HierarchicalAgent(seed=3)
    for _ in range(2):
        trainer.pretrain(agent, World(seed=3), ['turnBall'], 5, show=False)
    assert seeds[0] == trainer.pretraining_seeds(3, 'turnBall', 0)[0]
    assert agent.skills['turnBall'].steps > 0 and seeds[1] != seeds[0]


def test_a_stop_request_is_a_flag_then_an_interrupt() -> None:
    before = signal.getsignal(signal.SIGTERM), signal.getsignal(signal.SIGINT)
    with StopRequest() as stop:
        assert not stop()
        os.kill(os.getpid(), signal.SIGTERM)
        assert wait_until(stop, timeout=5.0)  # the first asks; the run goes on
        with pytest.raises(KeyboardInterrupt):
            os.kill(os.getpid(), signal.SIGINT)  # the second ends it at once
            time.sleep(5.0)
    assert (signal.getsignal(signal.SIGTERM), signal.getsignal(signal.SIGINT)) == before
