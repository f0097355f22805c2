"""``ros2 bag play`` with Jazzy's options, and the keyboard controls of play and record.

Keys are typed into a pseudo-terminal that is the process's stdin, with the byte sequences of
keyboard_handler's Unix key map; the key help lines are those Jazzy's player and recorder log
(``Press SPACE for Pause/Resume`` ...: ``add_keyboard_callbacks`` in player.cpp, recorder.cpp).
"""

from __future__ import annotations

import contextlib
import os
import pty
import signal
import subprocess
import termios
import threading
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest
from conftest import ROOT, ROS2
from listeners import Watcher
from rclpy.qos import QoSProfile
from rclpy.serialization import serialize_message
from std_msgs.msg import String

from soccer_bringup.processes import Child
from soccer_rosbag2.reader import BagReader
from soccer_rosbag2.writer import BagWriter

pytestmark = [pytest.mark.ros, pytest.mark.timeout(240)]
T0 = 1_700_000_000_000_000_000
PERIOD = 100_000_000
"""Nanoseconds between a bag's messages."""
SPACE, CURSOR_RIGHT, CURSOR_UP = b' ', b'\x1b[C', b'\x1b[A'
TALKER = ROOT / 'tests' / 'fixtures' / 'rosbag2_jazzy' / 'sqlite3' / 'talker'


def strings_bag(directory: Path, topics: list[str], count: int) -> Path:
    """A bag of ``count`` strings ('<topic> <i>') per topic, PERIOD apart."""
    writer = BagWriter(directory)
    channels = {t: writer.add_topic(t, 'std_msgs/msg/String', [QoSProfile(depth=10)])
                for t in topics}
    for i in range(count):
        for topic, channel in channels.items():
            writer.write(channel, serialize_message(String(data=f'{topic} {i}')),
                         T0 + i * PERIOD, T0 + i * PERIOD)
    writer.close()
    return directory


def listen(watcher: Watcher, topics: list[str]) -> dict[str, list[str]]:
    """What arrives on each topic, kept as it comes."""
    got: dict[str, list[str]] = {t: [] for t in topics}
    for topic in topics:
        watcher.node.create_subscription(String, topic,
                                         lambda m, t=topic: got[t].append(m.data),
                                         QoSProfile(depth=100))
    return got


def test_play_starts_at_the_offset_remaps_and_filters(
        spawn: Callable[..., Child], watcher: Watcher, tmp_path: Path) -> None:
    bag = strings_bag(tmp_path / 'bag', ['/a', '/ab', '/b'], 20)
    got = listen(watcher, ['/a', '/ab', '/b', '/renamed'])
    play = spawn('play', ROS2, 'bag', 'play', str(bag), '--start-offset', '1.0', '--remap',
                 '/a:=/renamed', '-x', '/ab', '--rate', '4', '--delay', '1.5')
    assert watcher.spin_until(lambda: play.poll() is not None, 60.0), play.output()
    watcher.spin_until(lambda: False, 0.5)
    assert play.poll() == 0, play.output()
    assert got['/renamed'] == [f'/a {i}' for i in range(10, 20)]  # from 1.0 s into the bag
    assert got['/b'] == [f'/b {i}' for i in range(10, 20)]
    assert got['/a'] == [] and got['/ab'] == []  # remapped away; excluded (the whole name)

    got = listen(watcher, ['/c', '/cd', '/d'])
    bag = strings_bag(tmp_path / 'bag2', ['/c', '/cd', '/d'], 5)
    play = spawn('play2', ROS2, 'bag', 'play', str(bag), '-e', '/c.*', '--exclude-topics', '/c',
                 '--delay', '1.5', '--rate', '10')
    assert watcher.spin_until(lambda: play.poll() is not None, 60.0), play.output()
    watcher.spin_until(lambda: False, 0.5)
    assert got == {'/c': [], '/cd': [f'/cd {i}' for i in range(5)], '/d': []}
    assert 'played 5 messages' in play.output()


def test_a_sqlite3_bag_of_ros2_plays(spawn: Callable[..., Child], watcher: Watcher) -> None:
    """rosbag2's own talker bag (.db3, metadata version 4), read with rosbags."""
    got = listen(watcher, ['/topic'])
    play = spawn('play', ROS2, 'bag', 'play', str(TALKER), '--topics', '/topic', '--rate', '5',
                 '--delay', '1.5')
    assert watcher.spin_until(lambda: play.poll() is not None, 60.0), play.output()
    watcher.spin_until(lambda: len(got['/topic']) == 10, 5.0)
    assert play.poll() == 0 and len(got['/topic']) == 10, play.output()
    assert got['/topic'][0].startswith('Hello, world!')


class Terminal:
    """A process whose stdin is a pseudo-terminal we type into; its output kept."""

    def __init__(self, cmd: list[str], env: dict[str, str]) -> None:
        self.master, self.slave = pty.openpty()
        self.process = subprocess.Popen(cmd, env=env, stdin=self.slave, stdout=subprocess.PIPE,
                                        stderr=subprocess.STDOUT, text=True,
                                        start_new_session=True)
        self.lines: list[str] = []
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self) -> None:
        for line in self.process.stdout:
            self.lines.append(line.rstrip('\n'))

    def output(self) -> str:
        """Everything printed so far."""
        return '\n'.join(self.lines)

    def type(self, keys: bytes) -> None:
        """Press keys (their terminal byte sequences)."""
        os.write(self.master, keys)

    def stop(self) -> int:
        """SIGINT, then SIGKILL after 10 s; the exit code."""
        with contextlib.suppress(ProcessLookupError):
            os.killpg(self.process.pid, signal.SIGINT)
        try:
            self.process.wait(10.0)
        except subprocess.TimeoutExpired:
            os.killpg(self.process.pid, signal.SIGKILL)
            self.process.wait()
        self._reader.join(timeout=2.0)
        return self.process.returncode

    def close(self) -> None:
        """Stop the process if it still runs; close the terminal."""
        if self.process.poll() is None:
            self.stop()
        os.close(self.master)
        os.close(self.slave)


@pytest.fixture
def terminal(ros_env: dict[str, str]) -> Iterator[Callable[..., Terminal]]:
    """Start processes on pseudo-terminals in the test's domain; all stopped at teardown."""
    started: list[Terminal] = []

    def start(*cmd: str) -> Terminal:
        started.append(Terminal(list(cmd), ros_env))
        return started[-1]

    yield start
    for one in started:
        one.close()


def test_play_pauses_steps_and_changes_rate_from_the_keyboard(
        terminal: Callable[..., Terminal], watcher: Watcher, tmp_path: Path) -> None:
    bag = strings_bag(tmp_path / 'bag', ['/k'], 10)
    got = listen(watcher, ['/k'])
    play = terminal(ROS2, 'bag', 'play', str(bag), '-p', '--delay', '1.0')
    for action in ('Press SPACE for Pause/Resume', 'Press CURSOR_RIGHT for Play Next Message',
                   'Press CURSOR_UP for Increase Rate 10%',
                   'Press CURSOR_DOWN for Decrease Rate 10%'):
        assert watcher.spin_until(lambda a=action: a in play.output(), 30.0), play.output()
    assert watcher.spin_until(lambda: watcher.node.count_publishers('/k') == 1, 20.0)
    watcher.spin_until(lambda: False, 2.5)  # the delay passes: still paused, nothing played
    assert got['/k'] == []
    play.type(CURSOR_RIGHT)  # one message, at once
    assert watcher.spin_until(lambda: len(got['/k']) == 1, 10.0), play.output()
    watcher.spin_until(lambda: False, 1.0)
    assert got['/k'] == ['/k 0']
    play.type(CURSOR_UP)
    assert watcher.spin_until(lambda: 'Set rate to 1.1' in play.output(), 10.0)
    play.type(SPACE)
    assert watcher.spin_until(lambda: len(got['/k']) == 10, 20.0), play.output()
    assert '[INFO] [rosbag2_player]: Resuming play.' in play.output()
    assert got['/k'] == [f'/k {i}' for i in range(10)]
    assert watcher.spin_until(lambda: play.process.poll() is not None, 20.0)
    assert play.process.returncode == 0 and 'played 10 messages' in play.output()
    assert termios.tcgetattr(play.slave)[3] & termios.ICANON  # the terminal restored


def test_record_starts_paused_and_resumes_from_the_keyboard(
        terminal: Callable[..., Terminal], watcher: Watcher, tmp_path: Path) -> None:
    chatter = watcher.node.create_publisher(String, '/chatter', 10)
    bag = tmp_path / 'paused'
    record = terminal(ROS2, 'bag', 'record', '-o', str(bag), '--start-paused', '--topics',
                      '/chatter')
    assert watcher.spin_until(lambda: chatter.get_subscription_count() == 1, 30.0), \
        record.output()
    out = record.output()
    assert 'Press SPACE for pausing/resuming' in out
    assert 'Wait for recording: Press SPACE to start.' in out
    for i in range(5):
        chatter.publish(String(data=f'before {i}'))
        watcher.spin_until(lambda: False, 0.05)
    watcher.spin_until(lambda: False, 0.5)
    record.type(SPACE)
    assert watcher.spin_until(lambda: 'Resuming recording.' in record.output(), 10.0)
    for i in range(5):
        chatter.publish(String(data=f'after {i}'))
        watcher.spin_until(lambda: False, 0.05)
    watcher.spin_until(lambda: False, 0.5)
    assert record.stop() == 0, record.output()
    recorded = [m.data for m in BagReader(bag).messages()]
    assert recorded == [serialize_message(String(data=f'after {i}')) for i in range(5)]
