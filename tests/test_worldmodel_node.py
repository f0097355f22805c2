"""worldmodel_node between sim_node and the learner: features, staleness, bad input, sources."""

from __future__ import annotations

import math
import time
from collections.abc import Callable

import pytest
from conftest import ROS2, wait_until
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from listeners import Listener
from test_graph import ros2, start_sim

from soccer_bringup.processes import Child
from soccer_interfaces.msg import WorldModel, WorldState
from worldmodel_node.topics import STREAM_QOS, WORLD_MODEL, WORLD_STATE

pytestmark = [pytest.mark.ros, pytest.mark.timeout(120)]


class StateListener(Listener):
    """Keeps world states (with their arrival times) and diagnostics."""

    def __init__(self) -> None:
        super().__init__()
        self.states: list[tuple[float, WorldState]] = []
        self.diagnostics: list[DiagnosticArray] = []
        self.node.create_subscription(
            WorldState, WORLD_STATE, lambda m: self.states.append((time.monotonic(), m)),
            STREAM_QOS)
        self.node.create_subscription(DiagnosticArray, '/diagnostics',
                                      self.diagnostics.append, 10)
        self.injector = self.node.create_publisher(WorldModel, WORLD_MODEL, STREAM_QOS)

    def counters(self) -> dict[str, str]:
        """The key-values of the newest diagnostics."""
        if not self.diagnostics:
            return {}
        return {kv.key: kv.value for kv in self.diagnostics[-1].status[0].values}


@pytest.fixture
def states(ros_domain: int) -> StateListener:
    listener = StateListener()
    yield listener
    listener.close()


def start_worldmodel(spawn: Callable[..., Child], *ros_args: str) -> Child:
    node = spawn('worldmodel_node', ROS2, 'run', 'worldmodel_node', 'worldmodel_node',
                 '--ros-args', *ros_args)
    assert wait_until(lambda: 'following source' in node.output(), 20.0), node.output()
    return node


def test_states_follow_world_models_and_go_stale_when_the_sim_stops(
        spawn: Callable[..., Child], states: StateListener) -> None:
    start_worldmodel(spawn)
    sim = start_sim(spawn, '-p', 'scenario:=approachBall')
    assert states.spin_until(lambda: len(states.states) >= 20, 20.0)
    valid = [s for _, s in states.states if s.valid]
    assert len(valid) >= 19 and all(s.source == 'sim/learner' for s in valid)
    cycles = [s.cycle for s in valid]
    assert cycles == list(range(cycles[0], cycles[0] + len(cycles)))
    assert any(s.ball_visible and 0.5 < s.ball_dist < 5.0 for s in valid)
    assert all(math.isfinite(s.goal_angle) and s.goal_dist > 0.0 for s in valid)
    sim.stop()
    stopped = time.monotonic()
    assert states.spin_until(lambda: states.states[-1][1].stale, 5.0)
    last_valid = max(t for t, s in states.states if s.valid)
    stale_at = states.states[-1][0]
    assert stale_at - last_valid < 0.45  # 0.3 s stale timeout + polling and delivery
    assert stale_at - stopped < 1.0
    assert not states.states[-1][1].valid


def test_bad_world_models_are_counted_and_never_reach_the_learner(
        spawn: Callable[..., Child], states: StateListener) -> None:
    start_worldmodel(spawn, '-p', 'diagnostics_period:=0.2')
    start_sim(spawn)
    assert states.spin_until(lambda: len(states.states) >= 5, 20.0)
    stamp = states.states[-1][1].header.stamp
    for i in range(30):  # the followed source, with impossible values
        bad = WorldModel(source='sim/learner', cycle=10**6 + i, episode=1)
        bad.header.stamp.sec = stamp.sec + 1000 + i
        if i % 3 == 0:
            bad.x = math.nan
        elif i % 3 == 1:
            bad.ball_visible, bad.ball_x = True, 40.0
        else:
            bad.last_episode_end = 77
        states.injector.publish(bad)
        states.spin_until(lambda: False, 0.01)
    assert states.spin_until(lambda: int(states.counters().get('rejected_non_finite', 0)) >= 10
                             and int(states.counters().get('rejected_out_of_field', 0)) >= 10
                             and int(states.counters().get('rejected_bad_value', 0)) >= 10, 10.0)
    assert all(s.cycle < 10**6 for _, s in states.states)
    count = len(states.states)
    assert states.spin_until(lambda: len(states.states) >= count + 5, 5.0)  # still flowing
    assert states.diagnostics[-1].status[0].level == DiagnosticStatus.WARN


def test_a_pinned_source_ignores_the_others(spawn: Callable[..., Child], states: StateListener,
                                            ros_env: dict[str, str]) -> None:
    start_worldmodel(spawn, '-p', 'diagnostics_period:=0.2')
    start_sim(spawn)
    assert states.spin_until(lambda: len(states.states) >= 5, 20.0)
    result = ros2(ros_env, 'param', 'set', '/worldmodel_node', 'source', 'robot/alpha')
    assert result.returncode == 0, result.stderr
    assert states.spin_until(lambda: states.states[-1][1].stale, 5.0)
    assert states.spin_until(
        lambda: int(states.counters().get('other_source sim/learner', 0)) > 3, 5.0)
    ros2(ros_env, 'param', 'set', '/worldmodel_node', 'source', 'auto')
    assert states.spin_until(lambda: states.states[-1][1].valid, 5.0)
    resumed = states.states[-1][1]
    assert resumed.events & WorldState.EVENT_STALE_END
