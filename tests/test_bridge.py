"""The robot bridge live: fuzzing, watchdogs, the emulator, and swapping sim <-> robot."""

from __future__ import annotations

import re
import socket
import time
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from conftest import ROS2, wait_until
from diagnostic_msgs.msg import DiagnosticArray
from listeners import Listener
from test_learner_graph import _save, _weights
from test_protocol import _mutations

from robot_bridge.emulator import EmulatorConfig, RobotEmulator
from robot_bridge.protocol import (
    KIND_COMMAND,
    ProtocolError,
    RobotCommand,
    decode,
    encode_command,
    encode_world_model,
)
from sim_node.scenarios import reset
from sim_node.world import World
from soccer_bringup.processes import Child
from soccer_interfaces.msg import Command, LearnerStatus, WorldState
from worldmodel_node.model import EpisodeEnd
from worldmodel_node.processing import EVENT_SOURCE_CHANGED
from worldmodel_node.topics import COMMAND, COMMAND_QOS, STREAM_QOS, WORLD_STATE

pytestmark = [pytest.mark.ros, pytest.mark.timeout(240)]


def start_bridge(spawn: Callable[..., Child], ports: tuple[int, int], *args: str) -> Child:
    bridge = spawn('robot_bridge', ROS2, 'run', 'robot_bridge', 'robot_bridge', '--ros-args',
                   '-p', f'local_port:={ports[0]}', '-p', f'robot_port:={ports[1]}',
                   '-p', 'diagnostics_period:=0.2', *args)
    assert wait_until(lambda: 'bridging' in bridge.output(), 20.0), bridge.output()
    return bridge


def link_values(diagnostics: list[DiagnosticArray]) -> dict[str, str]:
    """The newest robot_bridge diagnostics as key -> value."""
    for array in reversed(diagnostics):
        for status in array.status:
            if status.name == 'robot_bridge: link':
                return {kv.key: kv.value for kv in status.values}
    return {}


def robot_socket(port: int) -> socket.socket:
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.bind(('127.0.0.1', port))
    return sock


def test_the_live_bridge_drops_100000_bad_datagrams_and_keeps_publishing(
        spawn: Callable[..., Child], listener: Listener, ports: tuple[int, int]) -> None:
    diagnostics: list[DiagnosticArray] = []
    listener.node.create_subscription(DiagnosticArray, '/diagnostics', diagnostics.append, 50)
    robot, stranger = robot_socket(ports[1]), robot_socket(0)
    bridge = start_bridge(spawn, ports)
    target = ('127.0.0.1', ports[0])
    world = World(seed=2)
    valid = [reset(world, 'goalkeeper', EpisodeEnd.NONE)]
    try:
        assert listener.spin_until(lambda: listener.node.count_publishers('/world_model') >= 1,
                                   20.0)
        listener.spin_until(lambda: False, 1.0)
        good = [encode_world_model(m, i + 1) for i, m in enumerate(valid)]
        bad = _mutations(np.random.default_rng(1), good, 100_000)
        sequence = 1
        for i, data in enumerate(bad):
            robot.sendto(data, target)
            if i % 1000 == 0:  # a valid world model now and then, and a stranger
                sequence += 1
                valid.append(world.step(0.3, 0.1, False))
                robot.sendto(encode_world_model(valid[-1], sequence), target)
                stranger.sendto(good[0], target)
                listener.spin_until(lambda: False, 0.005)
        assert listener.spin_until(
            lambda: int(link_values(diagnostics).get('received', 0)) >= 90_000, 30.0), (
            link_values(diagnostics), bridge.output()[-2000:])
        listener.spin_until(lambda: False, 1.0)
        values = link_values(diagnostics)
        dropped = sum(int(v) for k, v in values.items() if k.startswith('dropped_'))
        assert dropped + int(values['accepted']) == int(values['received'])
        assert int(values['dropped_sender']) >= 50 and int(values['dropped_crc']) > 1000
        assert int(values['dropped_non_finite']) > 1000
        # Only the genuine world models reached ROS, in order, and they still do.
        cycles = [m.cycle for m in listener.models]
        assert cycles and set(cycles) <= {m.cycle for m in valid}
        assert cycles == sorted(cycles) and all(m.source == 'robot/learner'
                                                for m in listener.models)
        count = len(listener.models)
        for k in range(5):
            robot.sendto(encode_world_model(world.step(0.0, 0.0, False), sequence + 1 + k),
                         target)
        assert listener.spin_until(lambda: len(listener.models) >= count + 5, 5.0)
        assert bridge.poll() is None
    finally:
        robot.close()
        stranger.close()


def send_at_10_hz(listener: Listener, robot: socket.socket, target: tuple[str, int],
                  datagrams: list[bytes]) -> None:
    """Send datagrams 0.1 s apart, as a robot does, spinning the listener meanwhile."""
    for data in datagrams:
        robot.sendto(data, target)
        listener.spin_until(lambda: False, 0.1)


def test_the_bridge_refuses_absurd_values_counts_them_and_publishes_none(
        spawn: Callable[..., Child], listener: Listener, ports: tuple[int, int]) -> None:
    diagnostics: list[DiagnosticArray] = []
    listener.node.create_subscription(DiagnosticArray, '/diagnostics', diagnostics.append, 50)
    robot = robot_socket(ports[1])
    start_bridge(spawn, ports)
    world = World(seed=4)
    models = [reset(world, 'goalkeeper', EpisodeEnd.NONE)]
    models += [world.step(0.3, 0.1, False) for _ in range(9)]
    models[3] = replace(models[3], x=1e308)  # finite, and 1e308 m from the field
    models[6] = replace(models[6], omega=-1e308)
    try:
        assert listener.spin_until(lambda: listener.node.count_publishers('/world_model') >= 1,
                                   20.0)
        listener.spin_until(lambda: False, 1.0)
        send_at_10_hz(listener, robot, ('127.0.0.1', ports[0]),
                      [encode_world_model(m, i + 1) for i, m in enumerate(models)])
        assert listener.spin_until(lambda: int(link_values(diagnostics).get('received', 0))
                                   >= len(models), 5.0)
        listener.spin_until(lambda: False, 0.5)
        values = link_values(diagnostics)
        assert (values['accepted'], values['dropped_out_of_field'],
                values['dropped_bad_value']) == (str(len(models) - 2), '1', '1'), values
        good = [m.cycle for i, m in enumerate(models) if i not in (3, 6)]
        assert [m.cycle for m in listener.models] == good
        assert all(abs(m.x) < 5.0 and abs(m.omega) < 10.0 for m in listener.models)
    finally:
        robot.close()


def test_forged_sequence_jumps_cost_the_live_bridge_no_genuine_world_model(
        spawn: Callable[..., Child], listener: Listener, ports: tuple[int, int]) -> None:
    """A forged datagram far ahead every 0.5 s: the link stays up and its loss honest."""
    diagnostics: list[DiagnosticArray] = []
    listener.node.create_subscription(DiagnosticArray, '/diagnostics', diagnostics.append, 50)
    robot = robot_socket(ports[1])
    start_bridge(spawn, ports)
    world = World(seed=5)
    genuine = [reset(world, 'goalkeeper', EpisodeEnd.NONE)]
    genuine += [world.step(0.3, 0.0, False) for _ in range(29)]
    datagrams = []
    for k, model in enumerate(genuine, start=1):
        datagrams.append(encode_world_model(model, k))
        if k % 5 == 0:  # a world model of its own, numbered 2^30 ahead of the robot's
            forged = replace(model, cycle=10**6 + k, x=-model.x)
            datagrams.append(encode_world_model(forged, k + 2**30))
    try:
        assert listener.spin_until(lambda: listener.node.count_publishers('/world_model') >= 1,
                                   20.0)
        listener.spin_until(lambda: False, 1.0)
        send_at_10_hz(listener, robot, ('127.0.0.1', ports[0]), datagrams)
        assert listener.spin_until(lambda: int(link_values(diagnostics).get('received', 0))
                                   >= len(datagrams), 5.0)
        listener.spin_until(lambda: False, 0.5)
        values = link_values(diagnostics)
        forged_count = len(datagrams) - len(genuine)
        assert (values['accepted'], values['dropped_sequence_jump'], values['lost'],
                values['loss_percent']) == (str(len(genuine)), str(forged_count), '0',
                                            '0.00'), values
        assert [m.cycle for m in listener.models] == [m.cycle for m in genuine]
    finally:
        robot.close()


def test_the_command_watchdog_sends_stops_and_foreign_commands_stay_out(
        spawn: Callable[..., Child], listener: Listener, ports: tuple[int, int]) -> None:
    robot = robot_socket(ports[1])
    robot.settimeout(0.01)
    start_bridge(spawn, ports)
    pub = listener.node.create_publisher(Command, COMMAND, COMMAND_QOS)
    received: list[tuple[float, RobotCommand]] = []

    def take() -> None:
        try:
            data, _ = robot.recvfrom(2048)
        except TimeoutError:
            return
        received.append((time.monotonic(), decode(data, KIND_COMMAND).content))

    try:
        assert listener.spin_until(lambda: pub.get_subscription_count() >= 1, 20.0)
        listener.spin_until(lambda: False, 1.0)
        while len(received) < 10_000:  # the stops sent while nobody commanded: drop them
            count = len(received)
            take()
            if len(received) == count:
                break
        received.clear()
        for cycle in range(1, 21):  # 2 s of commands, plus ones answering the simulator
            pub.publish(Command(source='robot/learner', cycle=cycle, v=0.4, omega=0.1))
            pub.publish(Command(source='sim/learner', cycle=cycle, v=-1.0))
            deadline = time.monotonic() + 0.1
            while time.monotonic() < deadline:
                listener.executor.spin_once(timeout_sec=0.005)
                take()
        forwarded = [c for _, c in received if not c.safety_stop]
        assert [c.cycle for c in forwarded] == list(range(1, 21))
        assert all(c.v == 0.4 for c in forwarded)  # none of the simulator's
        silent_at = time.monotonic()
        deadline = silent_at + 1.0
        while time.monotonic() < deadline:
            take()
        stops = [(t, c) for t, c in received if c.safety_stop and t > silent_at]
        assert stops and stops[0][0] - silent_at < 0.3 + 0.05
        assert (stops[0][1].v, stops[0][1].omega, stops[0][1].kick) == (0.0, 0.0, False)
        assert 7 <= len([t for t, _ in stops if t < deadline]) <= 11  # ten a second
    finally:
        robot.close()


def test_the_emulator_stops_its_own_motors_without_commands() -> None:
    bridge = robot_socket(0)
    emulator = RobotEmulator(EmulatorConfig(scenario='approachBall', loss=0.0, latency=0.0),
                             seed=3, address=('127.0.0.1', 0),
                             bridge=('127.0.0.1', bridge.getsockname()[1]))
    try:
        robot_address = emulator.socket.getsockname()
        for cycle in range(1, 11):
            bridge.sendto(encode_command(RobotCommand(cycle, 0.8, 0.0, False), cycle),
                          robot_address)
            time.sleep(0.01)
            emulator.receive()
            emulator.cycle()
        assert emulator.motors[0] > 0.5 and emulator.self_stops == 0
        time.sleep(0.6)  # silence beyond its 0.5 s
        for _ in range(10):
            emulator.cycle()
        assert emulator.self_stops == 1 and abs(emulator.motors[0]) < 0.1
        with pytest.raises(ValueError, match='loopback'):
            RobotEmulator(EmulatorConfig(), bridge=('8.8.8.8', 7400))
        bridge.settimeout(1.0)
        emulator.flush()
        data, _ = bridge.recvfrom(2048)
        with pytest.raises(ProtocolError):
            decode(data, KIND_COMMAND)  # what it sends are world models
    finally:
        emulator.close()
        bridge.close()


def test_swapping_sim_and_robot_at_runtime_keeps_the_learner_learning(
        spawn: Callable[..., Child], ports: tuple[int, int], ros_domain: int,
        tmp_path: Path) -> None:
    listener = Listener()
    listener.node.destroy_subscription(listener._models_subscription)
    states: list[tuple[float, WorldState]] = []
    commands: list[tuple[float, Command]] = []
    statuses: list[LearnerStatus] = []
    diagnostics: list[DiagnosticArray] = []
    node = listener.node
    node.create_subscription(WorldState, WORLD_STATE,
                             lambda m: states.append((time.monotonic(), m)), STREAM_QOS)
    node.create_subscription(Command, COMMAND,
                             lambda m: commands.append((time.monotonic(), m)), COMMAND_QOS)
    node.create_subscription(LearnerStatus, 'learner_status', statuses.append, STREAM_QOS)
    node.create_subscription(DiagnosticArray, '/diagnostics', diagnostics.append, 50)

    def first_command_after_source(source: str) -> float:
        """Seconds from the first world state of ``source`` to the first command answering it.

        Waits for both: this listener can take the command before the world state it answers
        (two topics, no order between them; seen in a CI run on a loaded machine).
        """
        assert listener.spin_until(
            lambda: any(c.source == source for _, c in commands)
            and any(s.source == source and s.valid for _, s in states), 10.0)
        began = next(t for t, s in states if s.source == source and s.valid)
        return next(t for t, c in commands if c.source == source) - began

    try:
        learner = spawn('learner_node', ROS2, 'run', 'learner_node', 'learner_node')
        spawn('worldmodel_node', ROS2, 'run', 'worldmodel_node', 'worldmodel_node')
        sim = spawn('sim_node', ROS2, 'run', 'sim_node', 'sim_node', '--ros-args', '-p',
                    'scenario:=goalkeeper', '-p', 'episode_timeout:=3.0')
        assert listener.spin_until(lambda: any(c.source == 'sim/learner' for _, c in commands),
                                   30.0), learner.output()
        listener.spin_until(lambda: False, 4.0)
        before = statuses[-1]
        _save(listener, tmp_path / 'on_sim.npz')
        sim.stop()

        emulator = spawn('robot_emulator', ROS2, 'run', 'robot_bridge', 'robot_emulator',
                         '--port', str(ports[1]), '--bridge-port', str(ports[0]),
                         '--scenario', 'goalkeeper')
        bridge = start_bridge(spawn, ports)
        assert first_command_after_source('robot/learner') < 1.0
        changed = [s for _, s in states if s.source == 'robot/learner' and s.valid]
        assert changed[0].events & EVENT_SOURCE_CHANGED
        listener.spin_until(lambda: False, 5.0)
        on_robot = statuses[-1]
        assert on_robot.source == 'robot/learner'
        assert on_robot.total_steps > before.total_steps + 30
        assert on_robot.episode >= before.episode  # the counter carries on, no restart
        answer = link_values(diagnostics)
        print(f"graph over the bridge, world model in -> command out: p50 "
              f"{answer['answer_ms_p50']} ms, p99 {answer['answer_ms_p99']} ms")
        assert float(answer['answer_ms_p50']) < 20.0
        _save(listener, tmp_path / 'on_robot.npz')
        on_sim, robot = _weights(tmp_path / 'on_sim.npz'), _weights(tmp_path / 'on_robot.npz')
        assert sum(np.count_nonzero(w) for w in on_sim.values()) > 0  # it had learned
        for key, learned in on_sim.items():  # carried over: what was learned is still there
            kept = np.count_nonzero(robot[key] == learned) / learned.size
            assert kept > 0.5, key
        assert any(not np.array_equal(robot[k], on_sim[k]) for k in on_sim)  # and it learns
        bridge.stop()
        emulator.stop()
        trips = re.search(r'round trip p50 ([\d.]+) ms, p99 ([\d.]+) ms', emulator.output())
        assert trips, emulator.output()
        print(f'emulator round trip (its send -> the answer back): p50 {trips.group(1)} ms, '
              f'p99 {trips.group(2)} ms')

        commands.clear()
        states.clear()
        spawn('sim_node_again', ROS2, 'run', 'sim_node', 'sim_node', '--ros-args', '-p',
              'scenario:=goalkeeper', '-p', 'episode_timeout:=3.0', '-p', 'seed:=9')
        assert first_command_after_source('sim/learner') < 1.0
        listener.spin_until(lambda: False, 2.0)
        back = statuses[-1]
        assert back.source == 'sim/learner' and back.total_steps > on_robot.total_steps
        assert back.episode >= on_robot.episode
        assert learner.poll() is None
    finally:
        listener.close()
