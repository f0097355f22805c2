"""The graph's description, its two launchers, and bags recorded from the running graph."""

from __future__ import annotations

import dataclasses
import importlib.util
import os
import signal
import sys
import time
import types
from collections.abc import Callable
from pathlib import Path

import pytest
import yaml
from conftest import ROOT, ROS2, wait_until
from diagnostic_msgs.msg import DiagnosticArray
from listeners import Listener
from mcap_ros2._dynamic import generate_dynamic
from rclpy.serialization import deserialize_message
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore

from soccer_bringup.bench import free_port
from soccer_bringup.foxglove_channels import websocket_url
from soccer_bringup.foxglove_client import FoxgloveClient
from soccer_bringup.graph import (
    RECORDED_TOPICS,
    VIEW_TOPICS,
    GraphOptions,
    describe,
    format_value,
    option_text,
    record_arguments,
)
from soccer_bringup.launcher import exit_reason
from soccer_bringup.processes import Child, stop_all
from soccer_ros2cli.api.message import import_type
from worldmodel_node.msgconv import time_to_seconds

LAUNCH_FILE = ROOT / 'ros_ws' / 'src' / 'soccer_bringup' / 'launch' / 'soccer.launch.py'


class _Action:
    """Stands in for a launch action: keeps its constructor's arguments."""

    def __init__(self, *args: object, **kwargs: object) -> None:
        self.args, self.kwargs = args, kwargs


class _LaunchConfiguration:
    def __init__(self, name: str) -> None:
        self.name = name

    def perform(self, context: dict[str, str]) -> str:
        return context[self.name]


def _load_launch_file(monkeypatch: pytest.MonkeyPatch) -> types.ModuleType:
    """The launch file, imported against recording stand-ins of launch and launch_ros."""
    fakes = {
        'launch': {'LaunchContext': dict, 'LaunchDescription': _Action},
        'launch.actions': {name: type(name, (_Action,), {}) for name in (
            'DeclareLaunchArgument', 'ExecuteProcess', 'OpaqueFunction', 'Shutdown',
            'TimerAction')},
        'launch.substitutions': {'LaunchConfiguration': _LaunchConfiguration},
        'launch_ros': {}, 'launch_ros.actions': {'Node': type('Node', (_Action,), {})},
    }
    for name, attributes in fakes.items():
        module = types.ModuleType(name)
        module.__dict__.update(attributes)
        monkeypatch.setitem(sys.modules, name, module)
    spec = importlib.util.spec_from_file_location('soccer_launch', LAUNCH_FILE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize('options', [
    GraphOptions(),
    GraphOptions(mode='lockstep', record='bags/x', seed=3, checkpoint='ck.npz',
                 learn_skills=False, episode_timeout=20.0, kicker='strong'),
    GraphOptions(source='external', scenario='shootGoal', checkpoint_every=0),
])
def test_the_launch_file_starts_the_launchers_graph(monkeypatch: pytest.MonkeyPatch,
                                                     options: GraphOptions) -> None:
    launch = _load_launch_file(monkeypatch)
    description = launch.generate_launch_description()
    *arguments, opaque = description.args[0]
    declared = {a.args[0]: a.kwargs['default_value'] for a in arguments}
    assert GraphOptions.from_strings(declared) == GraphOptions()
    assert all(a.kwargs['description'] for a in arguments)

    given = {f.name: option_text(getattr(options, f.name))
             for f in dataclasses.fields(GraphOptions)}
    actions = opaque.kwargs['function'](given)
    processes = []
    for action in actions:
        if type(action).__name__ == 'ExecuteProcess':
            processes.append(('record', action.kwargs['cmd']))
        elif type(action).__name__ == 'TimerAction':
            node = action.kwargs['actions'][0]
            processes.append(('after', node.kwargs))
        else:
            processes.append(('now', action.kwargs))
    expected = [('record', ['ros2', *record_arguments(options)])] if options.record else []
    for spec in describe(options):
        expected.append(('after' if spec.after_graph else 'now', {
            'package': spec.package, 'executable': spec.executable, 'name': spec.name,
            'parameters': [str(spec.params_file), spec.parameters]}))
    assert [(when, {k: v for k, v in kw.items() if k not in ('output', 'on_exit')}
             if isinstance(kw, dict) else kw) for when, kw in processes] == expected
    assert all(type(kw['on_exit']).__name__ == 'Shutdown'
               for _, kw in processes if isinstance(kw, dict))


def test_the_graph_description() -> None:
    names = [s.name for s in describe(GraphOptions())]
    assert names == ['learner_node', 'worldmodel_node', 'field_view', 'sim_node']
    assert [s.name for s in describe(GraphOptions(source='external'))] == names[:3]
    assert [s.name for s in describe(GraphOptions(view=False, foxglove=True))] == [
        'learner_node', 'worldmodel_node', 'foxglove_bridge', 'sim_node']
    assert describe(GraphOptions())[-1].parameters['min_subscribers'] == 1
    assert describe(GraphOptions(record='b'))[-1].parameters['min_subscribers'] == 3
    assert describe(GraphOptions(record='b', view=False))[-1].parameters['min_subscribers'] == 2
    assert record_arguments(GraphOptions()) is None
    topics = (*RECORDED_TOPICS, *VIEW_TOPICS)
    assert record_arguments(GraphOptions(record='b'))[-len(topics):] == list(topics)
    assert record_arguments(GraphOptions(record='b', view=False))[-len(RECORDED_TOPICS) - 1:] == [
        'b', *RECORDED_TOPICS]
    sim = describe(GraphOptions(mode='lockstep', seed=7))[-1]
    assert sim.after_graph and sim.parameters['mode'] == 'lockstep'
    assert sim.command('ros2')[:7] == ['ros2', 'run', 'sim_node', 'sim_node', '--ros-args',
                                        '-r', '__node:=sim_node']
    assert '-p' in sim.command('ros2') and 'seed:=7' in sim.command('ros2')


@pytest.mark.parametrize('value', ['', 'true', '10', '1.5', 'bags/run', "it's", 'a: b', '~',
                                   '1e5', 'inf', '.nan'])
def test_string_parameters_read_back_as_strings(value: str) -> None:
    assert yaml.safe_load(format_value(value)) == value


def test_bad_options_are_refused_with_their_name() -> None:
    with pytest.raises(ValueError, match='mode'):
        GraphOptions(mode='fast')
    with pytest.raises(ValueError, match='unknown option'):
        GraphOptions.from_strings({'speed': '1'})
    with pytest.raises(ValueError, match='seed'):
        GraphOptions.from_strings({'seed': 'x'})
    with pytest.raises(ValueError, match='learn_skills'):
        GraphOptions.from_strings({'learn_skills': 'maybe'})
    assert exit_reason(-9) == 'killed by SIGKILL' and exit_reason(3) == 'exit code 3'


def _children(pid: int) -> dict[str, int]:
    """The launcher's child processes: node name (from __node:=) -> pid."""
    found = {}
    for task in Path(f'/proc/{pid}/task').iterdir():
        for child in (task / 'children').read_text().split():
            cmdline = Path(f'/proc/{child}/cmdline').read_bytes().split(b'\0')
            names = [a.decode()[len('__node:='):] for a in cmdline if a.startswith(b'__node:=')]
            found[names[0] if names else 'recorder'] = int(child)
    return found


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    status = Path(f'/proc/{pid}/status')
    return status.exists() and 'zombie' not in status.read_text()


def _running_launcher(spawn: Callable[..., Child]) -> tuple[Child, dict[str, int]]:
    """A lockstep launcher once it runs its graph, and its children (name -> pid)."""
    launcher = spawn('soccer', ROS2, 'run', 'soccer_bringup', 'soccer', '--mode', 'lockstep')
    assert wait_until(lambda: 'soccer: running' in launcher.output(), 60.0), launcher.output()
    return launcher, _children(launcher.process.pid)


@pytest.mark.timeout(60)
def test_ctrl_c_stops_a_child_of_a_process_that_ignores_it() -> None:
    """A launcher started as a background job (SIGINT ignored) still stops its children with it.

    An ignored signal is inherited through exec, so without the reset the child sleeps on and
    ``stop`` falls through to SIGTERM.
    """
    before = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        child = Child('sleeper', [sys.executable, '-c',
                                  'import signal, time\n'
                                  'print(signal.getsignal(signal.SIGINT) is signal.SIG_IGN, '
                                  'flush=True)\n'
                                  'time.sleep(60)'], out=None)
    finally:
        signal.signal(signal.SIGINT, before)
    try:
        assert wait_until(lambda: bool(child.lines), 30.0)
        assert child.lines == ['False']
        child.signal(signal.SIGINT)
        assert child.process.wait(20.0) == -signal.SIGINT
    finally:
        child.stop()


@pytest.mark.timeout(60)
def test_children_are_stopped_one_after_the_other(tmp_path: Path) -> None:
    """Each child gets its Ctrl-C only once the one before has exited (see ``stop_all``)."""
    script = ('import pathlib, signal, sys, time\n'
              'log = pathlib.Path(sys.argv[1])\n'
              'def bye(*_):\n'
              '    log.write_text(f"{time.monotonic()} ")\n'
              '    time.sleep(0.5)\n'
              '    log.write_text(log.read_text() + f"{time.monotonic()}")\n'
              '    sys.exit(0)\n'
              'signal.signal(signal.SIGINT, bye)\n'
              'print("ready", flush=True)\n'
              'time.sleep(60)')
    logs = [tmp_path / f'{i}.log' for i in range(3)]
    children = [Child(f'child{i}', [sys.executable, '-c', script, str(log)], out=None)
                for i, log in enumerate(logs)]
    try:
        assert wait_until(lambda: all(c.lines for c in children), 30.0)
        assert stop_all(children) == {'child0': 0, 'child1': 0, 'child2': 0}
        spans = [tuple(map(float, log.read_text().split())) for log in logs]
        assert all(spans[i][1] < spans[i + 1][0] for i in range(2)), spans
    finally:
        for child in children:
            child.stop()


@pytest.mark.ros
@pytest.mark.timeout(120)
def test_a_dying_child_stops_the_graph_and_is_named(spawn: Callable[..., Child]) -> None:
    launcher, children = _running_launcher(spawn)
    assert set(children) == {'learner_node', 'worldmodel_node', 'field_view', 'sim_node'}
    os.kill(children['worldmodel_node'], signal.SIGKILL)
    assert wait_until(lambda: launcher.poll() is not None, 30.0), launcher.output()[-2000:]
    assert launcher.poll() == 1
    assert 'worldmodel_node stopped by itself (killed by SIGKILL)' in launcher.output()
    assert not any(_alive(pid) for pid in children.values())


@pytest.mark.ros
@pytest.mark.timeout(120)
def test_ctrl_c_stops_a_recording_graph_and_the_bag_is_complete(
        spawn: Callable[..., Child], tmp_path: Path) -> None:
    bag = tmp_path / 'run'
    launcher = spawn('soccer', ROS2, 'run', 'soccer_bringup', 'soccer', '--mode', 'lockstep',
                     '--record', str(bag), '--episode-timeout', '5')
    assert wait_until(lambda: 'episode 3:' in launcher.output(), 90.0), launcher.output()[-3000:]
    children = _children(launcher.process.pid)
    launcher.signal(signal.SIGINT)
    assert wait_until(lambda: launcher.poll() is not None, 30.0)
    assert launcher.poll() == 0, launcher.output()[-2000:]
    assert not any(_alive(pid) for pid in children.values())

    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert info['version'] == 9 and info['storage_identifier'] == 'mcap'
    counts = {t['topic_metadata']['name']: t['message_count']
              for t in info['topics_with_message_count']}
    assert set(counts) == {'/' + t.lstrip('/') for t in (*RECORDED_TOPICS, *VIEW_TOPICS)}
    assert sum(counts.values()) == info['message_count']
    cycles: dict[str, list[int]] = {'/' + topic: [] for topic in RECORDED_TOPICS}
    scene: dict[str, list] = {'/' + t.lstrip('/'): [] for t in VIEW_TOPICS}
    typestore = get_typestore(Stores.ROS2_JAZZY)
    with Reader(bag) as reader:  # the independent reader
        assert reader.message_count == info['message_count']
        for connection, _, raw in reader.messages():
            if connection.topic in scene:  # decoded by rosbags' own Jazzy types
                scene[connection.topic].append(
                    typestore.deserialize_cdr(raw, connection.msgtype))
                continue
            msg = deserialize_message(raw, import_type(connection.msgtype))
            cycles[connection.topic].append(msg.cycle if hasattr(msg, 'cycle') else msg.episode)
    # The scene: one marker array, odometry and transform per world model drawn (at most
    # LOCKSTEP_VIEW_RATE a second in lockstep). They are three publications: the stop can fall
    # between those of the last one drawn (as it can between the last world model and its
    # command, below), so the counts may differ by that one.
    drawn = len(scene['/field_markers'])
    views = [len(scene[t]) for t in ('/field_markers', '/odom', '/tf')]
    assert drawn >= 10 and max(views) - min(views) <= 1, views
    assert {m.header.frame_id for m in scene['/field_markers'][-1].markers} == {'field'}
    assert scene['/tf'][-1].transforms[0].child_frame_id == 'base_link'
    assert scene['/tf_static'][0].transforms[0].child_frame_id == 'kicker'
    # Nothing lost: the world models run 1, 2, 3, ... and every one was answered (a cycle
    # sim_node sends again, when its readers reconnect on a loaded machine, is recorded twice).
    models = [c for i, c in enumerate(cycles['/world_model'])
              if i == 0 or c != cycles['/world_model'][i - 1]]
    assert models == list(range(1, len(models) + 1)) and len(models) >= 100
    assert set(cycles['/command']) >= set(models[:-1])


@pytest.mark.ros
@pytest.mark.timeout(120)
def test_no_child_outlives_a_killed_launcher(spawn: Callable[..., Child]) -> None:
    launcher, children = _running_launcher(spawn)
    assert len(children) == 4
    os.kill(launcher.process.pid, signal.SIGKILL)  # not its group: the launcher alone
    assert wait_until(lambda: not any(_alive(pid) for pid in children.values()), 15.0)


@pytest.mark.ros
@pytest.mark.timeout(120)
def test_in_lockstep_every_node_stamps_with_the_simulated_time(
        spawn: Callable[..., Child], listener: Listener) -> None:
    diagnostics: list[DiagnosticArray] = []
    listener.node.create_subscription(DiagnosticArray, '/diagnostics', diagnostics.append, 10)
    spawn('soccer', ROS2, 'run', 'soccer_bringup', 'soccer', '--mode', 'lockstep',
          '--episode-timeout', '5')

    def named() -> set[str]:
        """The nodes whose diagnostics came once the simulation ran (before, the time is 0)."""
        return {status.name.split(':')[0] for d in diagnostics if d.header.stamp.sec > 0
                for status in d.status}
    assert listener.spin_until(lambda: len(listener.models) > 300
                               and {'learner_node', 'worldmodel_node'} <= named(), 90.0), (
        len(listener.models), named())
    sim_times = [time_to_seconds(m.header.stamp) for m in listener.models]
    assert sim_times[-1] < 1e6  # seconds since the simulation began, not since 1970
    stamps = [time_to_seconds(d.header.stamp) for d in diagnostics]
    # on /clock: each node's diagnostics carry a time the simulation has reached
    assert all(0.0 <= t <= sim_times[-1] + 1.0 for t in stamps), (stamps, sim_times[-1])


@pytest.mark.ros
@pytest.mark.timeout(120)
def test_in_realtime_every_node_stamps_with_the_wall_clock(
        spawn: Callable[..., Child], listener: Listener) -> None:
    diagnostics: list[DiagnosticArray] = []
    listener.node.create_subscription(DiagnosticArray, '/diagnostics', diagnostics.append, 10)
    spawn('soccer', ROS2, 'run', 'soccer_bringup', 'soccer', '--mode', 'realtime')

    def named() -> set[str]:
        return {status.name.split(':')[0] for d in diagnostics for status in d.status}
    assert listener.spin_until(lambda: len(listener.models) > 20
                               and {'learner_node', 'worldmodel_node'} <= named(), 90.0), (
        len(listener.models), named())
    now = time.time()
    # world models and every node's diagnostics on one time base: the wall clock, now
    stamps = [time_to_seconds(m.header.stamp) for m in listener.models[-20:]]
    stamps += [time_to_seconds(d.header.stamp) for d in diagnostics[-10:]]
    assert all(abs(t - now) < 10.0 for t in stamps), (stamps, now)


@pytest.mark.ros
@pytest.mark.timeout(180)
def test_with_foxglove_a_client_sees_the_scene_of_the_running_graph(
        spawn: Callable[..., Child]) -> None:
    port = free_port()
    launcher = spawn('soccer', ROS2, 'run', 'soccer_bringup', 'soccer', '--mode', 'lockstep',
                     '--foxglove', '--foxglove-port', str(port), '--episode-timeout', '5')
    assert wait_until(lambda: 'serving ws://' in launcher.output(), 90.0), launcher.output()
    with FoxgloveClient(websocket_url('127.0.0.1', port), timeout=60.0) as client:
        wanted = ('/field_markers', '/tf', '/world_model', '/learner_status')
        assert client.wait_for(lambda: set(wanted) <= set(client.topics()), 60.0), (
            sorted(client.topics()), launcher.output()[-2000:])
        client.subscribe(client.topics()[t]['id'] for t in wanted)
        assert client.wait_for(lambda: all(client.on(t) for t in wanted), 60.0)
        channel = client.topics()['/field_markers']
        assert (channel['encoding'], channel['schemaEncoding']) == ('cdr', 'ros2msg')
        decode = generate_dynamic(channel['schemaName'], channel['schema'])[
            channel['schemaName']]
        array = decode(client.on('/field_markers')[-1].payload)
        assert {m.header.frame_id for m in array.markers} == {'field'}
        assert {m.ns for m in array.markers} >= {'field', 'goals', 'robot', 'status'}
    assert launcher.poll() is None, launcher.output()[-2000:]
