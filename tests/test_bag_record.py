"""``ros2 bag record`` with Jazzy's options on a live graph; its bags in independent readers.

Three recorders at once on one publishing node: ``--topics`` with ``--services``, per-message
compression; ``-e``/``--exclude-regex`` with hidden topics and custom data; ``-a`` with zstd
chunks. Each records what Jazzy's TopicFilter would take (see test_bag_options.py), topics
without messages with a count of 0, and the bags read back in rosbags and mcap-ros2-support
installed in a virtual environment of their own (not the project's), from the index the
project installs from, at the versions of requirements.lock.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import pytest
import yaml
from builtin_interfaces.msg import Time
from conftest import ROOT, ROS2
from listeners import Watcher
from mcap.reader import make_reader
from rclpy.qos import QoSProfile, qos_profile_system_default
from rclpy.service_introspection import ServiceIntrospectionState
from rosgraph_msgs.msg import Clock
from std_msgs.msg import String
from std_srvs.srv import Trigger

from soccer_bringup.processes import Child
from soccer_rosbag2.reader import BagReader

pytestmark = [pytest.mark.ros, pytest.mark.slow, pytest.mark.timeout(300)]
MESSAGES = 30
"""Messages published on each topic once every recorder is subscribed."""
CALLS = 5
"""Calls of the introspected service in that time."""
READ_BACK = """
import json, sys
from pathlib import Path
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore

typestore = get_typestore(Stores.ROS2_JAZZY)
out = {}
for bag in map(Path, sys.argv[1:]):
    found = {'counts': {}, 'rosbags': {}, 'mcap_ros2': {}}
    with Reader(bag) as reader:
        for connection, _, raw in reader.messages():
            found['counts'][connection.topic] = found['counts'].get(connection.topic, 0) + 1
            if connection.msgtype == 'std_msgs/msg/String':
                found['rosbags'].setdefault(connection.topic, []).append(
                    typestore.deserialize_cdr(raw, connection.msgtype).data)
        compressed = bool(reader.compression_mode)
    for file in sorted(bag.glob('*.mcap')):
        with file.open('rb') as stream:
            mcap = make_reader(stream, decoder_factories=[DecoderFactory()])
            topics = [c.topic for c in mcap.get_summary().channels.values()
                      if c.topic.startswith(('/chatter', '/alpha', '/_hidden'))]
            if not compressed:
                for _, channel, _, decoded in mcap.iter_decoded_messages(topics=topics):
                    found['mcap_ros2'].setdefault(channel.topic, []).append(decoded.data)
    out[str(bag)] = found
print(json.dumps(out))
"""


@pytest.fixture(scope='session')
def independent_readers(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A virtual environment with only rosbags and mcap-ros2-support (and what they need)."""
    venv = tmp_path_factory.mktemp('readers') / 'venv'
    subprocess.run([sys.executable, '-m', 'venv', str(venv)], check=True, timeout=120)
    python = venv / 'bin' / 'python'
    installed = subprocess.run(
        [str(python), '-m', 'pip', 'install', '--disable-pip-version-check', '-q',
         '-c', str(ROOT / 'requirements.lock'), 'rosbags', 'mcap-ros2-support'],
        capture_output=True, text=True, timeout=240)
    assert installed.returncode == 0, installed.stderr[-3000:]
    return python


def read_back(python: Path, bags: list[Path]) -> dict:
    """What the independent readers make of the bags (run outside the project's venv)."""
    env = {'PATH': os.environ['PATH'], 'HOME': os.environ.get('HOME', '/tmp')}
    done = subprocess.run([str(python), '-c', READ_BACK, *map(str, bags)], capture_output=True,
                          text=True, timeout=120, env=env)
    assert done.returncode == 0, done.stderr[-3000:]
    return json.loads(done.stdout)


def counts(bag: Path) -> dict[str, int]:
    """Topic -> message count, as the bag's metadata.yaml says."""
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    return {t['topic_metadata']['name']: t['message_count']
            for t in info['topics_with_message_count']}


def subscribed(recorder: Child, topics: list[str]) -> bool:
    out = recorder.output()
    return all(f"Subscribed to topic '{t}'" in out for t in topics)


def test_recorders_take_what_jazzy_takes_and_independent_readers_read_it(
        spawn: Callable[..., Child], watcher: Watcher, tmp_path: Path,
        independent_readers: Path) -> None:
    node = watcher.node
    publishers = {name: node.create_publisher(String, name, 10) for name in (
        '/chatter', '/silent', '/alpha/one', '/alpha/two_excluded', '/_hidden/x')}
    node.create_subscription(String, '/only_subscribed', lambda _: None, 10)
    service = node.create_service(Trigger, '/trig', lambda _, response: response)
    client = node.create_client(Trigger, '/trig')
    service.configure_introspection(node.get_clock(), qos_profile_system_default,
                                    ServiceIntrospectionState.CONTENTS)
    bags = {name: tmp_path / name for name in ('named', 'regex', 'all')}
    recorders = {
        'named': spawn('named', ROS2, 'bag', 'record', '-o', str(bags['named']), '--topics',
                       '/chatter', '/silent', '/only_subscribed', '/_hidden/x', '--services',
                       '/trig', '--compression-mode', 'message', '--compression-format', 'zstd'),
        'regex': spawn('regex', ROS2, 'bag', 'record', '-o', str(bags['regex']), '-e',
                       '/alpha|/_hidden', '--exclude-regex', 'excluded',
                       '--include-hidden-topics', '--custom-data', 'owner=test'),
        'all': spawn('all', ROS2, 'bag', 'record', '-o', str(bags['all']), '-a',
                     '--storage-preset-profile', 'zstd_fast'),
    }
    wanted = {'named': ['/chatter', '/silent', '/only_subscribed', '/trig/_service_event'],
              'regex': ['/alpha/one', '/_hidden/x'],
              'all': ['/chatter', '/silent', '/alpha/one', '/alpha/two_excluded', '/rosout',
                      '/trig/_service_event']}
    assert watcher.spin_until(lambda: all(subscribed(recorders[n], wanted[n]) for n in bags),
                              60.0), {n: r.output() for n, r in recorders.items()}
    assert watcher.spin_until(  # every subscription matched before anything is counted
        lambda: publishers['/chatter'].get_subscription_count() == 2
        and publishers['/alpha/one'].get_subscription_count() == 2, 20.0)
    watcher.spin_until(lambda: False, 1.0)  # the service event topics' matching too
    for i in range(MESSAGES):
        for publisher in (publishers['/chatter'], publishers['/alpha/one'],
                          publishers['/alpha/two_excluded'], publishers['/_hidden/x']):
            publisher.publish(String(data=f'hello {i}'))
        if i < CALLS:
            call = client.call_async(Trigger.Request())
            assert watcher.spin_until(call.done, 10.0)
        node.get_logger().info(f'published {i}')  # something on /rosout
        watcher.spin_until(lambda: False, 0.05)
    watcher.spin_until(lambda: False, 1.0)
    for recorder in recorders.values():
        assert recorder.stop(timeout=20.0) == 0, recorder.output()

    named, regex, every = (counts(bags[n]) for n in ('named', 'regex', 'all'))
    # named topics are taken once their type is known (a subscriber is enough); hidden not
    assert named.keys() == {'/chatter', '/silent', '/only_subscribed', '/trig/_service_event'}
    assert named['/chatter'] == MESSAGES and named['/silent'] == named['/only_subscribed'] == 0
    assert named['/trig/_service_event'] == 2 * CALLS  # request received, response sent
    assert regex == {'/alpha/one': MESSAGES, '/_hidden/x': MESSAGES}
    assert {'/chatter', '/silent', '/alpha/one', '/alpha/two_excluded', '/rosout',
            '/parameter_events', '/trig/_service_event'} <= every.keys()
    assert '/_hidden/x' not in every and '/only_subscribed' not in every  # no publisher
    assert every['/chatter'] == MESSAGES and every['/rosout'] >= MESSAGES

    info = yaml.safe_load((bags['named'] / 'metadata.yaml').read_text())[
        'rosbag2_bagfile_information']
    assert (info['compression_mode'], info['compression_format']) == ('MESSAGE', 'zstd')
    assert yaml.safe_load((bags['regex'] / 'metadata.yaml').read_text())[
        'rosbag2_bagfile_information']['custom_data'] == {'owner': 'test'}
    with (bags['all'] / 'all_0.mcap').open('rb') as stream:
        assert {c.compression for c in make_reader(stream).get_summary().chunk_indexes} == {
            'zstd'}
    verbose = subprocess.run([ROS2, 'bag', 'info', '--verbose', str(bags['named'])],
                             capture_output=True, text=True, timeout=60)
    assert (f'Service: /trig | Type: std_srvs/srv/Trigger | Request Count: {CALLS} | '
            f'Response Count: {CALLS} | Serialization Format: cdr') in verbose.stdout
    plain = subprocess.run([ROS2, 'bag', 'info', str(bags['named'])], capture_output=True,
                           text=True, timeout=60)
    assert f'\nMessages:          {MESSAGES}\n' in plain.stdout  # without the service events

    hello = [f'hello {i}' for i in range(MESSAGES)]
    seen = read_back(independent_readers, list(bags.values()))
    for name, bag in bags.items():
        assert seen[str(bag)]['counts'] == {t: c for t, c in counts(bag).items() if c}, name
    assert seen[str(bags['named'])]['rosbags']['/chatter'] == hello  # decompressed by rosbags
    assert seen[str(bags['regex'])]['mcap_ros2'] == {'/alpha/one': hello, '/_hidden/x': hello}
    assert seen[str(bags['all'])]['mcap_ros2']['/chatter'] == hello
    assert seen[str(bags['all'])]['rosbags']['/alpha/two_excluded'] == hello


def test_sim_time_waits_for_the_clock_and_stamps_with_it(
        spawn: Callable[..., Child], watcher: Watcher, tmp_path: Path,
        independent_readers: Path) -> None:
    node = watcher.node
    chatter = node.create_publisher(String, '/chatter', 10)
    clock = node.create_publisher(Clock, '/clock', QoSProfile(depth=1))
    bag = tmp_path / 'sim'
    recorder = spawn('recorder', ROS2, 'bag', 'record', '-o', str(bag), '--use-sim-time',
                     '--topics', '/chatter')
    assert watcher.spin_until(lambda: 'waiting for /clock' in recorder.output(), 30.0)
    watcher.spin_until(lambda: False, 2.0)  # long enough to have subscribed, had it not waited
    assert "Subscribed to topic '/chatter'" not in recorder.output()
    sim_start = 42_000_000_000
    started = time.monotonic()

    def sim_now() -> int:
        return sim_start + int((time.monotonic() - started) * 1e9)

    def tick() -> None:
        now = sim_now()
        clock.publish(Clock(clock=Time(sec=now // 10**9, nanosec=now % 10**9)))

    timer = node.create_timer(0.02, tick)
    assert watcher.spin_until(lambda: chatter.get_subscription_count() == 1, 30.0), \
        recorder.output()
    assert 'Sim time /clock found, starting recording.' in recorder.output()
    watcher.spin_until(lambda: False, 0.5)
    for i in range(MESSAGES):
        chatter.publish(String(data=f'hello {i}'))
        watcher.spin_until(lambda: False, 0.03)
    watcher.spin_until(lambda: False, 0.5)
    assert recorder.stop(timeout=20.0) == 0, recorder.output()
    node.destroy_timer(timer)
    stamps = [m.log_time for m in BagReader(bag).messages()]
    assert len(stamps) == MESSAGES
    assert sim_start < stamps[0] <= stamps[-1] <= sim_now()  # the clock's time, not the wall's
    assert read_back(independent_readers, [bag])[str(bag)]['rosbags']['/chatter'] == [
        f'hello {i}' for i in range(MESSAGES)]
