"""Bags and the running graph: replaying, recording that is killed, replay determinism."""

from __future__ import annotations

import itertools
import shutil
import signal
import statistics
import subprocess
import time
from collections.abc import Callable
from pathlib import Path

import pytest
from conftest import ROOT, ROS2, wait_until
from listeners import Watcher
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from PIL import Image
from rclpy.serialization import deserialize_message
from rosbags.rosbag2 import Reader as RosbagsReader
from rosgraph_msgs.msg import Clock
from test_bags import world_models, write_bag
from test_learner_graph import start_graph

from learner_node.checkpoint import save
from learner_node.hierarchy import HierarchicalAgent
from learner_node.skills import SKILL_NAMES
from learner_node.trainer import pretrain
from sim_node.world import World
from soccer_bringup.processes import Child
from soccer_bringup.render_bag import main as render_bag
from soccer_interfaces.msg import Command, WorldModel
from soccer_rosbag2.reader import BagReader
from worldmodel_node.topics import (
    CLOCK_QOS,
    COMMAND,
    STREAM_PUBLISHER_QOS,
    STREAM_QOS,
    WORLD_MODEL,
)

pytestmark = [pytest.mark.ros, pytest.mark.timeout(240)]
SAMPLE = ROOT / 'bags' / 'sample'


def test_play_republishes_every_message_with_its_timing(
        watcher: Watcher, ros_env: dict[str, str], tmp_path: Path) -> None:
    models = world_models(20)
    write_bag(tmp_path / 'b', models)
    got: list[tuple[float, WorldModel]] = []
    clock: list[Clock] = []
    watcher.node.create_subscription(WorldModel, WORLD_MODEL,
                                      lambda m: got.append((time.monotonic(), m)), STREAM_QOS)
    watcher.node.create_subscription(Clock, '/clock', clock.append, CLOCK_QOS)
    play = Child('play', [ROS2, 'bag', 'play', str(tmp_path / 'b'), '--rate', '2',
                          '--clock', '50', '--delay', '1.5'], env=ros_env, out=None)
    try:
        assert watcher.spin_until(lambda: len(got) == 20, 30.0), play.output()
        assert watcher.spin_until(lambda: play.poll() is not None, 10.0)
    finally:
        play.stop()
    assert play.poll() == 0, play.output()
    assert [m for _, m in got] == models
    gaps = [b - a for (a, _), (b, _) in itertools.pairwise(got)]
    assert statistics.median(gaps) == pytest.approx(0.05, abs=0.01)  # 0.1 s apart, rate 2
    stamps = [c.clock.sec + c.clock.nanosec * 1e-9 for c in clock]
    assert len(stamps) >= 20 and stamps == sorted(stamps)
    assert stamps[0] >= 1_700_000_000.0 and stamps[-1] <= 1_700_000_002.0


def test_a_recorder_that_learns_of_a_publisher_late_still_gets_all_it_sent(
        spawn: Callable[..., Child], watcher: Watcher, tmp_path: Path) -> None:
    """The graph's publishers keep what their readers have not acknowledged.

    The recorder's reader is known here before the publisher exists, so the publisher sends to
    it at once, long before the recorder knows of the publisher (which a loaded machine
    stretches to seconds). With the subscribers' depth of 10 it got only the last 10.
    """
    node = watcher.node
    node.create_subscription(WorldModel, WORLD_MODEL, lambda _: None, STREAM_QOS)  # its type
    bag = tmp_path / 'late'
    recorder = spawn('recorder', ROS2, 'bag', 'record', '-o', str(bag), WORLD_MODEL)
    assert watcher.spin_until(lambda: node.count_subscribers('/' + WORLD_MODEL) == 2, 60.0), \
        recorder.output()
    models = world_models(200)
    publisher = node.create_publisher(WorldModel, WORLD_MODEL, STREAM_PUBLISHER_QOS)
    for model in models:
        publisher.publish(model)
    assert publisher.get_subscription_count() == 2  # matched on this side already
    watcher.spin_until(lambda: False, 3.0)
    recorder.stop()
    assert [deserialize_message(m.data, WorldModel) for m in BagReader(bag).messages()] == models


def test_a_recorder_killed_mid_recording_leaves_a_readable_bag(
        spawn: Callable[..., Child], watcher: Watcher, tmp_path: Path,
        ros_env: dict[str, str]) -> None:
    bag = tmp_path / 'killed'
    recorder = spawn('recorder', ROS2, 'bag', 'record', '-o', str(bag), 'world_model', 'command')
    start_graph(spawn, watcher,
                ['-p', 'mode:=lockstep', '-p', 'min_subscribers:=2',
                 '-p', 'episode_timeout:=5.0'], [], ['-p', 'stale_timeout:=5.0'])
    # Several chunks' worth of the graph (256 KiB each), then kill -9.
    assert wait_until(lambda: sum(f.stat().st_size for f in bag.glob('*.mcap')) > 800_000,
                      60.0), recorder.output()
    recorder.signal(signal.SIGKILL)
    assert wait_until(lambda: recorder.poll() is not None, 5.0)
    assert not (bag / 'metadata.yaml').exists()
    reader = BagReader(bag)
    cycles = [deserialize_message(m.data, WorldModel).cycle
              for m in reader.messages(['/world_model'])]
    assert reader.recovered and len(cycles) > 500
    # nothing lost before the cut (a cycle sim_node sends again, when its readers reconnect on
    # a loaded machine, is recorded twice)
    once = [c for i, c in enumerate(cycles) if i == 0 or c != cycles[i - 1]]
    assert once == list(range(1, len(once) + 1))
    info = subprocess.run([ROS2, 'bag', 'info', str(bag)], capture_output=True, text=True,
                          env=ros_env, timeout=60)
    assert info.returncode == 0, info.stderr
    assert 'Recovered:         yes' in info.stdout
    assert 'Topic: /world_model | Type: soccer_interfaces/msg/WorldModel' in info.stdout

    # ros2 bag reindex: metadata.yaml, and files that indexed readers open, every message in
    read = [(m.topic, m.data) for m in reader.messages()]
    reindexed = subprocess.run([ROS2, 'bag', 'reindex', str(bag)], capture_output=True,
                               text=True, env=ros_env, timeout=120)
    assert reindexed.returncode == 0, reindexed.stderr
    assert reindexed.stdout.endswith('[INFO] [rosbag2_cpp]: Reindexing complete.\n')
    assert (bag / 'metadata.yaml').is_file()
    indexed = []
    for file in sorted(bag.glob('*.mcap')):
        with file.open('rb') as stream:
            mcap = make_reader(stream, decoder_factories=[DecoderFactory()])
            assert mcap.get_summary().statistics.message_count > 0
            indexed += [(channel.topic, message.data) for _, channel, message in
                        mcap.iter_messages(log_time_order=False)]
            assert [decoded.cycle for *_, decoded in mcap.iter_decoded_messages(
                topics=['/world_model'])] == cycles
    assert indexed == read
    with RosbagsReader(bag) as bag_reader:  # in log-time order, not file order: compare sets
        assert sorted((c.topic, raw) for c, _, raw in bag_reader.messages()) == sorted(read)
        world = [c for c in bag_reader.connections if c.topic == '/world_model']
        assert [deserialize_message(raw, WorldModel).cycle
                for _, _, raw in bag_reader.messages(world)] == cycles
    again = BagReader(bag)
    assert again.info() is again.metadata and not again.recovered
    assert again.info().message_count == len(read)


def test_replaying_recorded_world_models_reproduces_the_commands(
        spawn: Callable[..., Child], watcher: Watcher, tmp_path: Path,
        ros_env: dict[str, str]) -> None:
    """Learning off, same checkpoint and seed: the replayed graph answers as it did live."""
    agent = HierarchicalAgent(seed=4)
    pretrain(agent, World(seed=4), list(SKILL_NAMES), 100, show=False)
    pristine = save(agent, tmp_path / 'pretrained.npz')
    learner_args = ['-p', 'learn_skills:=false', '-p', 'learn_selection:=false',
                    '-p', 'seed:=5', '-p', 'checkpoint_every:=0']
    bag = tmp_path / 'live'
    shutil.copy(pristine, tmp_path / 'live.npz')
    recorder = spawn('recorder', ROS2, 'bag', 'record', '-o', str(bag), 'world_model', 'command')
    live = start_graph(spawn, watcher,
                       ['-p', 'mode:=lockstep', '-p', 'min_subscribers:=2', '-p', 'seed:=3',
                        '-p', 'episode_timeout:=6.0'],
                       [*learner_args, '-p', f'checkpoint:={tmp_path / "live.npz"}'],
                       ['-p', 'stale_timeout:=5.0'])
    assert wait_until(lambda: live['learner'].output().count('episode ') >= 4, 90.0)
    for name in ('sim', 'worldmodel', 'learner'):
        live[name].stop()
    time.sleep(0.5)
    recorder.stop()
    recorded = [deserialize_message(m.data, Command) for m in BagReader(bag).messages(
        ['/command'])]
    assert len(recorded) > 150

    replayed: list[Command] = []
    watcher.node.create_subscription(Command, COMMAND, replayed.append, 1000)
    shutil.copy(pristine, tmp_path / 'replay.npz')
    # Replayed at half speed: unlike the lockstep graph it was recorded from, a replay does
    # not wait for the graph, whose node queues (depth 10) overflow when a loaded machine
    # slows it; the world states do not depend on the speed, only staleness does (hence the
    # longest stale timeout allowed, 10 s, above the recording's pauses doubled).
    start_graph(spawn, watcher, None,
                [*learner_args, '-p', f'checkpoint:={tmp_path / "replay.npz"}'],
                ['-p', 'stale_timeout:=10.0'])
    play = spawn('play', ROS2, 'bag', 'play', str(bag), '--topics', '/world_model',
                 '--delay', '1.5', '--rate', '0.5')
    assert watcher.spin_until(lambda: len(replayed) >= len(recorded), 120.0), (
        f'{len(replayed)} of {len(recorded)} commands; first replayed '
        f'{[c.cycle for c in replayed[:5]]}; {play.output()}')
    assert [(c.cycle, c.v, c.omega, c.kick, c.safety_stop) for c in replayed] == [
        (c.cycle, c.v, c.omega, c.kick, c.safety_stop) for c in recorded]


def test_the_sample_bag_reads_and_renders(tmp_path: Path) -> None:
    reader = BagReader(SAMPLE)
    info = reader.info()
    counts = {t.name: t.message_count for t in info.topics}
    assert counts['/world_model'] >= 50 and counts['/command'] >= 50
    assert sum(1 for _ in reader.messages()) == info.message_count
    gif = tmp_path / 'sample.gif'
    assert render_bag([str(SAMPLE), '--out', str(gif), '--every', '5',
                       '--png', str(tmp_path / 'last.png')]) == 0
    with Image.open(gif) as image:
        assert image.n_frames == -(-counts['/world_model'] // 5)
    assert render_bag([str(tmp_path / 'none')]) == 1

