"""foxglove_bridge: the graph's topics on a Foxglove WebSocket, seen by an independent client.

The client (``soccer_bringup.foxglove_client``) speaks the published protocol on
``websockets``; payloads are decoded with mcap-ros2-support's dynamic decoder from the
advertised schema text alone.
"""

from __future__ import annotations

import re
import signal
import socket
import subprocess
import threading
import time
from collections.abc import Callable, Iterator

import pytest
import rclpy
import yaml
from conftest import ROS2, wait_until
from listeners import Listener
from mcap_ros2._dynamic import generate_dynamic
from std_msgs.msg import String
from test_graph import start_sim

from soccer_bringup import bench
from soccer_bringup.bench import free_port
from soccer_bringup.foxglove_bridge import FoxgloveBridge
from soccer_bringup.foxglove_channels import BridgeError, topic_selection, websocket_url
from soccer_bringup.foxglove_client import FoxgloveClient
from soccer_bringup.graph import config_file
from soccer_bringup.processes import Child
from soccer_interfaces.msg import WorldModel
from soccer_rosbag2.definitions import message_definition
from worldmodel_node import node_support
from worldmodel_node.topics import STREAM_QOS, WORLD_MODEL

pytestmark = [pytest.mark.ros, pytest.mark.timeout(300)]

WORLD_MODEL_TYPE = 'soccer_interfaces/msg/WorldModel'
WAIT = 60.0
"""Seconds to wait for anything that should come (a loaded 2-core machine is slow)."""


def start_bridge(spawn: Callable[..., Child], port: int, *ros_args: str,
                 name: str = 'foxglove_bridge') -> Child:
    """Start the bridge on a loopback port of the test's own and wait until it serves."""
    bridge = spawn(name, ROS2, 'run', 'soccer_bringup', 'foxglove_bridge', '--ros-args',
                   '-p', f'port:={port}', *ros_args)
    assert wait_until(lambda: 'serving ws://' in bridge.output(), WAIT), bridge.output()
    return bridge


def connect(port: int) -> FoxgloveClient:
    """A client connected to the bridge on ``port``."""
    return FoxgloveClient(websocket_url('127.0.0.1', port), timeout=WAIT)


def decoded_world_models(client: FoxgloveClient) -> list:
    """The client's world_model messages decoded with the advertised schema only."""
    channel = client.topics()['/world_model']
    decode = generate_dynamic(channel['schemaName'], channel['schema'])[channel['schemaName']]
    return [decode(m.payload) for m in client.on('/world_model')]


@pytest.fixture
def raw_world_models(listener: Listener) -> Iterator[list[bytes]]:
    """Every world model's CDR bytes as a ROS subscriber gets them, spun in the background."""
    kept: list[bytes] = []
    listener.node.create_subscription(WorldModel, WORLD_MODEL, kept.append, STREAM_QOS,
                                      raw=True)
    done = threading.Event()
    spinner = threading.Thread(target=listener.spin_until, args=(done.is_set, 600.0))
    spinner.start()
    yield kept
    done.set()
    spinner.join()


def test_the_graph_is_live_through_clients_coming_and_going(
        spawn: Callable[..., Child], raw_world_models: list[bytes]) -> None:
    port = free_port()
    bridge = start_bridge(spawn, port)
    watcher = connect(port)  # connected throughout, never subscribing
    assert watcher.subprotocol == 'foxglove.sdk.v1'
    assert watcher.server_info['name'] == 'foxglove_bridge'
    start_sim(spawn)  # after the bridge: its topics are found while it runs
    assert watcher.wait_for(lambda: '/world_model' in watcher.topics(), WAIT), bridge.output()

    viewer = connect(port)
    assert viewer.wait_for(lambda: {'/world_model', '/clock'} <= viewer.topics().keys(), WAIT)
    for topic, channel in viewer.topics().items():
        assert channel['encoding'] == 'cdr', topic
        assert channel['schemaEncoding'] == 'ros2msg', topic
        assert channel['schema'] == message_definition(channel['schemaName']), topic
    assert viewer.topics()['/world_model']['schemaName'] == WORLD_MODEL_TYPE
    assert viewer.topics()['/clock']['schemaName'] == 'rosgraph_msgs/msg/Clock'

    viewer.subscribe([viewer.topics()['/world_model']['id']])
    assert viewer.wait_for(lambda: len(viewer.messages) >= 10, WAIT), bridge.output()
    models = decoded_world_models(viewer)
    cycles = [m.cycle for m in models]
    assert cycles == list(range(cycles[0], cycles[0] + len(cycles)))  # in order, none lost
    assert {m.source for m in models} == {'sim/learner'}
    assert all(m.header.frame_id == 'field' for m in models)
    # The bytes are the CDR message as ROS delivers it (to the test's own subscriber, which may
    # have matched the simulator after the bridge did), stamped with the receive time (ns).
    assert wait_until(lambda: viewer.messages[-1].payload in raw_world_models, WAIT)
    decode = generate_dynamic(WORLD_MODEL_TYPE, message_definition(WORLD_MODEL_TYPE))
    delivered = {decode[WORLD_MODEL_TYPE](raw).cycle: raw for raw in list(raw_world_models)}
    both = [(m, p) for m, p in zip(models, viewer.on('/world_model'), strict=True)
            if m.cycle >= min(delivered)]
    assert len(both) >= 5 and all(p.payload == delivered[m.cycle] for m, p in both)
    stamps = [m.log_time for m in viewer.messages]
    assert stamps == sorted(stamps) and abs(stamps[-1] - time.time_ns()) < WAIT * 1e9

    # Only subscribed channels flow: the watcher got the advertisements and no message.
    watcher.wait_for(lambda: False, 1.0)
    assert watcher.messages == []

    # A clean close, then a dropped connection (a killed viewer): the bridge carries on.
    last = cycles[-1]
    viewer.close()
    dropped = connect(port)
    assert dropped.wait_for(lambda: '/world_model' in dropped.topics(), WAIT)
    dropped.subscribe([dropped.topics()['/world_model']['id']])
    assert dropped.wait_for(lambda: len(dropped.messages) >= 3, WAIT)
    dropped.drop()

    again = connect(port)
    assert again.wait_for(lambda: '/world_model' in again.topics(), WAIT)
    again.subscribe([again.topics()['/world_model']['id']])
    assert again.wait_for(lambda: len(again.messages) >= 5, WAIT), bridge.output()
    assert decoded_world_models(again)[0].cycle > last
    # A late subscription of the watcher works too, and an unsubscription ends its flow.
    (subscription,) = watcher.subscribe([watcher.topics()['/world_model']['id']])
    assert watcher.wait_for(lambda: len(watcher.messages) >= 3, WAIT)
    watcher.unsubscribe([subscription])
    watcher.wait_for(lambda: False, 1.0)  # what was on the way when it unsubscribed
    count = len(watcher.messages)
    watcher.wait_for(lambda: False, 1.0)
    assert len(watcher.messages) == count

    for client in (watcher, again):
        client.close()
    assert bridge.poll() is None, bridge.output()
    assert bridge.stop() == 0, bridge.output()
    assert 'Traceback' not in bridge.output()


def test_only_the_listed_or_whitelisted_topics_are_advertised(
        spawn: Callable[..., Child]) -> None:
    listed_port, whitelisted_port = free_port(), free_port()
    listed = start_bridge(spawn, listed_port, '-p', 'topics:=[world_model]', name='listed')
    whitelisted = start_bridge(spawn, whitelisted_port, '-p',
                               "topic_whitelist:=['/world_.*', '/clo']", name='whitelisted')
    start_sim(spawn)  # publishes /world_model and /clock
    for bridge, port in ((listed, listed_port), (whitelisted, whitelisted_port)):
        client = connect(port)
        assert client.wait_for(lambda c=client: '/world_model' in c.topics(), WAIT), (
            bridge.output())
        client.wait_for(lambda: False, 2.5)  # two more looks for topics: nothing else comes
        assert set(client.topics()) == {'/world_model'}, bridge.output()
        client.subscribe([client.topics()['/world_model']['id']])
        assert client.wait_for(lambda c=client: len(c.messages) >= 3, WAIT)
        client.close()
    assert 'forwarding /clock' not in listed.output() + whitelisted.output()


def test_ctrl_c_or_sigterm_while_forwarding_end_it_cleanly(
        spawn: Callable[..., Child]) -> None:
    start_sim(spawn)
    for attempt, sig in enumerate((signal.SIGINT, signal.SIGINT, signal.SIGTERM)):
        port = free_port()
        bridge = start_bridge(spawn, port, name=f'foxglove_bridge{attempt}')
        client = connect(port)
        assert client.wait_for(lambda c=client: '/world_model' in c.topics(), WAIT)
        client.subscribe([client.topics()['/world_model']['id']])
        assert client.wait_for(lambda c=client: len(c.messages) >= 2, WAIT), bridge.output()
        time.sleep(0.05 * attempt)  # another moment of the forwarding each time
        bridge.signal(sig)
        assert wait_until(lambda b=bridge: b.poll() is not None, WAIT), bridge.output()
        assert bridge.poll() == 0, bridge.output()
        # Its shutdown ran to the end (channels closed, node destroyed), without a traceback.
        assert wait_until(lambda b=bridge: 'stopped' in b.output(), WAIT), bridge.output()
        assert 'Traceback' not in bridge.output(), bridge.output()
        client.close()


def test_a_viewer_that_reads_nothing_does_not_hold_up_the_stop(
        spawn: Callable[..., Child], listener: Listener) -> None:
    """The SDK's stop waits for every client to take its closing frame; the bridge does not."""
    port = free_port()
    bridge = start_bridge(spawn, port, '-p', 'topics:=[/big]')
    spawn('pub', ROS2, 'topic', 'pub', '-r', '100', '/big', 'std_msgs/msg/String',
          '{data: "' + 'x' * 100_000 + '"}')
    tight = socket.create_connection(('127.0.0.1', port))
    tight.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
    stalled = FoxgloveClient(websocket_url('127.0.0.1', port), timeout=WAIT, sock=tight)
    assert stalled.wait_for(lambda: '/big' in stalled.topics(), WAIT), bridge.output()
    stalled.subscribe([stalled.topics()['/big']['id']])
    assert stalled.wait_for(lambda: len(stalled.messages) >= 1, WAIT), bridge.output()
    # From now on it reads nothing: websockets holds 16 frames, then the TCP buffers fill
    # (4 KB here, at most 4 MB on the bridge's side); 10 MB more fill them.
    arrived: list[bytes] = []
    listener.node.create_subscription(String, '/big', arrived.append, 10, raw=True)
    assert listener.spin_until(lambda: len(arrived) >= 100, WAIT)
    bridge.signal(signal.SIGINT)
    assert wait_until(lambda: bridge.poll() is not None, 20.0), bridge.output()
    assert bridge.poll() == 0 and 'not waiting for it' in bridge.output(), bridge.output()
    tight.close()


@pytest.mark.parametrize(('args', 'status', 'says'), [
    (['-p', 'port:=70000'], 2, 'port'),
    (['-p', 'address:=192.0.2.1'], 1, 'cannot serve on ws://192.0.2.1:'),
    (['-p', 'address:=no.such.host.invalid'], 1, 'cannot serve on ws://no.such.host.invalid:'),
    (['-p', 'topic_whitelist:=[a(]'], 1, "topic_whitelist: 'a(' is not a regular expression"),
    (['-p', 'topics:=[bad name]'], 1, 'bad name'),
])
def test_bad_settings_fail_in_one_line(args: list[str], status: int, says: str,
                                       ros_env: dict[str, str]) -> None:
    result = subprocess.run(
        [ROS2, 'run', 'soccer_bringup', 'foxglove_bridge', '--ros-args',
         '-p', f'port:={free_port()}', *args],
        capture_output=True, text=True, env=ros_env, timeout=WAIT, cwd='/')
    assert result.returncode == status, result.stderr
    assert result.stderr.startswith('foxglove_bridge: ') and says in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1, result.stderr


def test_a_port_in_use_fails_in_one_line(ros_env: dict[str, str]) -> None:
    with socket.socket() as taken:
        taken.bind(('127.0.0.1', 0))
        taken.listen()
        port = taken.getsockname()[1]
        result = subprocess.run(
            [ROS2, 'run', 'soccer_bringup', 'foxglove_bridge', '--ros-args', '-p',
             f'port:={port}'], capture_output=True, text=True, env=ros_env, timeout=WAIT,
            cwd='/')
    assert result.returncode == 1
    assert result.stderr.startswith(f'foxglove_bridge: cannot serve on ws://127.0.0.1:{port}: ')
    assert 'in use' in result.stderr and len(result.stderr.strip().splitlines()) == 1


def test_help_lists_every_parameter(ros_env: dict[str, str]) -> None:
    result = subprocess.run([ROS2, 'run', 'soccer_bringup', 'foxglove_bridge', '--help'],
                            capture_output=True, text=True, env=ros_env, timeout=WAIT, cwd='/')
    assert result.returncode == 0, result.stderr
    assert result.stdout.startswith('usage: foxglove_bridge ')
    for parameter in ('address', 'port', 'topics', 'topic_whitelist'):
        assert f'\n  {parameter} (' in result.stdout
    assert 'in [1, 65535]' in result.stdout


def test_the_config_file_lists_every_declared_parameter_with_its_default(
        ros_domain: int) -> None:
    rclpy.init(args=['--ros-args', '--log-level', 'fatal', '-p', f'port:={free_port()}'])
    try:
        node_support._declared.clear()
        node = FoxgloveBridge()
        declared = {d.name: d.default for d in node_support._declared}
        node.destroy_node()
    finally:
        rclpy.try_shutdown()
    listed = yaml.safe_load(config_file('foxglove_bridge').read_text())
    assert listed == {'foxglove_bridge': {'ros__parameters': declared}}


def test_topic_selection_is_the_recorders_with_whole_name_patterns() -> None:
    kind = [WORLD_MODEL_TYPE]
    every = topic_selection([], ['.*'])
    assert every.takes('/world_model', kind, 1, 0)
    assert every.takes('/rosout', ['rcl_interfaces/msg/Log'], 1, 0)
    assert not every.takes('/world_model', kind, 0, 1)  # no publisher yet
    assert not every.takes('/_hidden', kind, 1, 0)
    assert not every.takes('/add/_service_event', ['example/srv/Add_Event'], 1, 0)
    named = topic_selection(['/world_model'], ['.*'])
    assert named.takes('/world_model', kind, 0, 1)  # named: as soon as its type is known
    assert not named.takes('/clock', ['rosgraph_msgs/msg/Clock'], 1, 0)
    patterns = topic_selection([], ['/world_.*', '/clo'])
    assert patterns.takes('/world_model', kind, 1, 0)
    assert not patterns.takes('/clock', ['rosgraph_msgs/msg/Clock'], 1, 0)  # not whole
    assert not topic_selection([], []).takes('/world_model', kind, 1, 0)
    both = topic_selection(['/world_model', '/clock'], ['/clock'])
    assert [both.takes(t, kind, 1, 0) for t in ('/world_model', '/clock')] == [False, True]
    with pytest.raises(BridgeError, match="'a\\(' is not a regular expression"):
        topic_selection([], ['a('])
    assert websocket_url('::1', 8765) == 'ws://[::1]:8765'


def test_the_bench_measures_the_bridge_beside_the_lockstep_graph(
        ros_domain: int, capsys: pytest.CaptureFixture[str]) -> None:
    # longer than the lockstep timeout (5 s): a start-up stall of the lockstep graph (a lost
    # answer to a resent first cycle, seen about once in four starts) ends within the window
    bench.bridge_cost(8.0)
    line = capsys.readouterr().out.strip()
    found = re.fullmatch(r'foxglove: lockstep world_model -> command p50 ([\d.]+) ms without '
                         r'the bridge, ([\d.]+) ms with a viewer on every channel \([-+][\d.]+ '
                         r'ms\); the bridge used ([\d.]+) % of a core forwarding (\d+) '
                         r'messages/s', line)
    assert found, line
    assert float(found.group(3)) > 0.0 and int(found.group(4)) > 100
