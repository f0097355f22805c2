"""Parameters set at run time take effect at once: each node's adapter, in this process."""

from __future__ import annotations

import time

import pytest
import rclpy
from rclpy.parameter import Parameter
from test_processing import model

from learner_node.node import LearnerNode
from robot_bridge.node import RobotBridge
from sim_node.config import KICKERS
from sim_node.node import SimNode
from worldmodel_node.node import WorldModelNode
from worldmodel_node.processing import OTHER_SOURCE, OUT_OF_FIELD, Rejected

pytestmark = [pytest.mark.ros, pytest.mark.timeout(60)]


def _set(node: rclpy.node.Node, name: str, value: object) -> None:
    result = node.set_parameters([Parameter(name, value=value)])[0]
    assert result.successful, result.reason


def test_the_world_model_nodes_parameters_take_effect(in_process: None) -> None:
    node = WorldModelNode()
    try:
        p = node.processor
        assert not isinstance(p.process(model(stamp=1.0, x=4.6, y=1.5), 1.0), Rejected)
        _set(node, 'field_margin', 0.0)
        assert p.process(model(stamp=1.1, x=4.6, y=1.5), 1.1).reason == OUT_OF_FIELD
        # The ball out of view for 0.5 s: remembered for 1 s, then for 0.2 s only.
        p.process(model(stamp=1.2), 1.2)
        assert p.process(model(stamp=1.7, ball_visible=False), 1.7).features.ball_remembered
        _set(node, 'ball_memory', 0.2)
        p.process(model(stamp=1.8), 1.8)
        assert not p.process(model(stamp=2.3, ball_visible=False), 2.3).features.ball_remembered
        # Silent for 1 s: stale with 0.3 s, not with 5 s.
        assert p.check_stale(3.3) is not None
        p.process(model(stamp=3.4), 3.4)
        _set(node, 'stale_timeout', 5.0)
        assert p.check_stale(4.4) is None
        _set(node, 'source', 'sim/other')
        assert p.process(model(stamp=4.5), 4.5).reason == OTHER_SOURCE
    finally:
        node.destroy_node()


def test_the_bridges_timeouts_take_effect(in_process: None) -> None:
    node = RobotBridge()
    try:
        node._last_command = time.monotonic() - 1.0  # a second without commands
        node._watchdog()
        assert node.stop_commands == 1  # command_timeout 0.3 s
        _set(node, 'command_timeout', 5.0)
        node._last_stop = 0.0
        node._watchdog()
        assert node.stop_commands == 1
        _set(node, 'link_timeout', 2.0)
        assert node.link.restart_after == 2.0 and node._link_timeout == 2.0
    finally:
        node.destroy_node()


SIM_EFFECTS = {
    'scenario': ('shootGoal', lambda n: n._scenario == 'shootGoal'),
    'kicker': ('strong', lambda n: n._world.learner.kicker == KICKERS['strong']),
    'opponent_speed_factor': (0.5, lambda n: n._world.config.opponents.player_speed_factor
                              == 0.5),
    'episode_timeout': (7.0, lambda n: n._episode_timeout == 7.0),
    'auto_reset': (False, lambda n: n._auto_reset is False),
    'mode': ('lockstep', lambda n: n._timer.timer_period_ns == 10_000_000),
    'real_time_factor': (2.0, lambda n: n._rtf == 2.0),
    'command_timeout': (1.5, lambda n: n._command_timeout == 1.5),
    'lockstep_timeout': (3.0, lambda n: n._lockstep_timeout == 3.0),
    'min_subscribers': (2, lambda n: n._min_subscribers == 2),
}
LEARNER_EFFECTS = {
    'learn_skills': (False, lambda n: not any(r.learner.learning
                                              for r in n.agent.skills.values())),
    'learn_selection': (False, lambda n: not n.agent.selector.learning),
    'random_selection': (True, lambda n: n.agent.config.random_selection),
    'skill_epsilon': (0.2, lambda n: all(r.learner.params.epsilon == 0.2
                                         for r in n.agent.skills.values())),
    'selection_epsilon': (0.1, lambda n: n.agent.selector.params.epsilon == 0.1),
    'checkpoint': ('/tmp/elsewhere.npz', lambda n: n._checkpoint == '/tmp/elsewhere.npz'),
    'checkpoint_every': (3, lambda n: n._every == 3),
    'diagnostics_period': (0.5, lambda n: n._diagnostics_timer.timer_period_ns == 500_000_000),
}


@pytest.mark.parametrize(('make', 'effects'), [(SimNode, SIM_EFFECTS),
                                               (LearnerNode, LEARNER_EFFECTS)])
def test_every_run_time_parameter_of_the_simulator_and_learner_takes_effect(
        in_process: None, make: type, effects: dict) -> None:
    """Each parameter that is not read-only is listed here with what it changes."""
    node = make()
    try:
        writable = {name for name, p in node._parameters.items()
                    if not node.describe_parameter(name).read_only
                    and name != 'use_sim_time'}
        assert writable == set(effects)
        for name in writable:
            value, changed = effects[name]
            assert not changed(node), name
            _set(node, name, value)
            assert changed(node), name
    finally:
        node.destroy_node()
