"""``ros2 bag reindex``: metadata.yaml rebuilt as Jazzy rebuilds it, killed recordings indexed.

Jazzy's own checks are those of ``rosbag2_tests/test/rosbag2_tests/test_reindexer.cpp``
(``test_multiple_files``: storage, version, distribution, custom data, files, counts and each
topic's name, count, QoS and type equal to the original metadata) and
``rosbag2_py/test/test_reindexer.py`` (its multiple-files bag gets a metadata.yaml). The rest is
beyond Jazzy, whose reindexer leaves a file without summary as it is: after reindexing, such a
file opens in the mcap library's indexed reader and in rosbags.
"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path
from typing import BinaryIO

import pytest
import yaml
from conftest import ROOT, ROS2
from mcap.exceptions import McapError
from mcap.reader import make_reader
from mcap.summary import Summary
from mcap_ros2.decoder import DecoderFactory
from rclpy.qos import QoSProfile
from rclpy.serialization import deserialize_message, serialize_message
from rosbags.rosbag2 import Reader as RosbagsReader
from std_msgs.msg import String
from test_bags import world_models, write_bag
from test_damaged_bags import chunk_data, chunk_indexes, flipped

from soccer_interfaces.msg import WorldModel
from soccer_rosbag2 import reindex as reindexing
from soccer_rosbag2.damage import Scan
from soccer_rosbag2.metadata import read_metadata
from soccer_rosbag2.reader import BagError, BagReader
from soccer_rosbag2.reindex import reindex
from soccer_rosbag2.writer import BagWriter

JAZZY = ROOT / 'tests' / 'fixtures' / 'rosbag2_jazzy'
COUNT = 600
T0, PERIOD = 1_700_000_000_000_000_000, 100_000_000


def killed(directory: Path, models: list[WorldModel], cut: float = 1.0,
           **options: object) -> Path:
    """The MCAP file of a bag as a recorder killed with kill -9 leaves it.

    Its flushed chunks, no summary, no metadata.yaml (with ``cut`` < 1, only that part of the
    file); a topic subscribed that never got a message, and the world models.
    """
    writer = BagWriter(directory / 'live', chunk_size=16 * 1024, **options)
    writer.add_topic('/silent', 'std_msgs/msg/String', [QoSProfile(depth=1)])
    channel = writer.add_topic('/world_model', 'soccer_interfaces/msg/WorldModel',
                               [QoSProfile(depth=10)])
    for i, msg in enumerate(models):
        writer.write(channel, serialize_message(msg), T0 + i * PERIOD, T0 + i * PERIOD)
    writer.flush()
    data = writer.path.read_bytes()
    bag = directory / 'killed'
    bag.mkdir()
    (bag / 'killed_0.mcap').write_bytes(data[:int(len(data) * cut)])
    return bag / 'killed_0.mcap'


def summary_of(file: Path) -> Summary | None:
    with file.open('rb') as stream:
        return make_reader(stream).get_summary()


def indexed_models(file: Path) -> list[WorldModel]:
    """The world models of a file, by its summary, through mcap-ros2-support's decoder."""
    with file.open('rb') as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        return [decoded.cycle for *_, decoded in reader.iter_decoded_messages(
            topics=['/world_model'])]


@pytest.mark.parametrize('cut', [1.0, 0.7])
def test_a_killed_recording_is_indexed_and_gets_its_metadata(tmp_path: Path, cut: float) -> None:
    models = world_models(COUNT)
    file = killed(tmp_path, models, cut)
    with pytest.raises(McapError):  # mcap's indexed reader has nothing to go by
        summary_of(file)
    before = [m.data for m in BagReader(file.parent).messages()]
    done = reindex(file.parent)
    assert done.rewritten == [file]
    summary = summary_of(file)
    assert summary is not None and summary.chunk_indexes
    assert summary.statistics.message_count == len(before) > 0
    cycles = indexed_models(file)  # every complete message there was, in order
    assert cycles == [m.cycle for m in models[:len(before)]]
    with RosbagsReader(file.parent) as reader:
        assert [raw for _, _, raw in reader.messages()] == before
        assert {c.topic: c.msgcount for c in reader.connections} == {
            '/world_model': len(before), '/silent': 0}
    info = read_metadata(file.parent / 'metadata.yaml')
    assert info.message_count == len(before) and info.ros_distro == 'jazzy'  # the first record
    assert [t.name for t in info.topics] == ['/silent', '/world_model']  # by name, as Jazzy
    assert info.topics[1].type_hash.startswith('RIHS01_')
    reader = BagReader(file.parent)
    assert reader.info() is reader.metadata and not reader.damage
    assert [deserialize_message(m.data, WorldModel).cycle
            for m in reader.messages(['/world_model'])] == cycles


def test_a_topic_without_messages_keeps_its_count_of_0(tmp_path: Path) -> None:
    writer = BagWriter(tmp_path / 'quiet')
    writer.add_topic('/never', 'std_msgs/msg/String', [QoSProfile(depth=1)])
    loud = writer.add_topic('/loud', 'std_msgs/msg/String', [QoSProfile(depth=1)])
    writer.write(loud, serialize_message(String(data='x')), 5, 5)
    writer.flush()
    bag = tmp_path / 'bag'
    bag.mkdir()
    shutil.copy(writer.path, bag / 'bag_0.mcap')
    reindex(bag)
    counts = {t['topic_metadata']['name']: t['message_count'] for t in yaml.safe_load(
        (bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information'][
        'topics_with_message_count']}
    assert counts == {'/loud': 1, '/never': 0}


def test_per_message_compression_is_kept_from_the_recording(tmp_path: Path) -> None:
    """Compressed messages stay readable (Jazzy's reindexer does not support such bags).

    The recording's opening rosbag2 record says the messages are compressed.
    """
    models = world_models(200)
    file = killed(tmp_path, models, compress_messages=True)
    info = reindex(file.parent).info
    assert (info.compression_mode, info.compression_format) == ('MESSAGE', 'zstd')
    with RosbagsReader(file.parent) as reader:
        connections = [c for c in reader.connections if c.topic == '/world_model']
        decoded = [deserialize_message(raw, WorldModel) for _, _, raw in
                   reader.messages(connections)]
    assert decoded == models


def test_a_damaged_file_is_rewritten_with_what_can_be_read(tmp_path: Path) -> None:
    models = world_models(COUNT)
    write_bag(tmp_path / 'run', models, chunk_size=16 * 1024)
    file = tmp_path / 'run' / 'run_0.mcap'
    flip = flipped(*chunk_data(chunk_indexes(file)[3]))
    data = bytearray(file.read_bytes())
    flip(data)
    file.write_bytes(bytes(data))
    done = reindex(file.parent)
    assert done.rewritten == [file] and len(done.damage) == 1
    assert 'fails its CRC check' in done.damage[0].describe()
    cycles = indexed_models(file)
    assert 0 < len(cycles) < COUNT and cycles == sorted(cycles)
    assert read_metadata(file.parent / 'metadata.yaml').message_count == len(cycles)


def test_an_intact_bag_gets_back_the_metadata_it_had(tmp_path: Path) -> None:
    """test_reindexer.cpp test_multiple_files: the regenerated metadata equals the original."""
    writer = BagWriter(tmp_path / 'bag', custom_data={'name': 'value'})
    channel = writer.add_topic('/test_topic', 'std_msgs/msg/String', [QoSProfile(depth=10)])
    for i in range(48):
        writer.write(channel, serialize_message(String(data=f'msg{i}')), i * 10_000_000,
                     i * 10_000_000)
    writer.close()
    bag = tmp_path / 'bag'
    original = read_metadata(bag / 'metadata.yaml')
    file_before = (bag / 'bag_0.mcap').read_bytes()
    (bag / 'metadata.yaml').unlink()
    done = reindex(bag)
    generated = read_metadata(bag / 'metadata.yaml')
    assert done.rewritten == [] and (bag / 'bag_0.mcap').read_bytes() == file_before
    assert generated.storage_identifier == 'mcap'
    assert (generated.version, generated.ros_distro, generated.custom_data) == (
        original.version, original.ros_distro, original.custom_data)
    assert generated.files == original.files
    assert generated.message_count == original.message_count
    assert [(t.name, t.message_count, t.offered_qos, t.type) for t in generated.topics] == [
        (t.name, t.message_count, t.offered_qos, t.type) for t in original.topics]
    assert (generated.start_ns, generated.end_ns) == (original.start_ns, original.end_ns)


def test_reindexer_multiple_files(tmp_path: Path) -> None:
    """rosbag2_py/test/test_reindexer.py on its bag of three MCAP files (no metadata.yaml)."""
    bag = tmp_path / 'multiple_files'
    shutil.copytree(JAZZY / 'mcap' / 'reindex_multiple_files', bag)
    counts = []
    for file in sorted(bag.iterdir()):
        with RosbagsReader(file) as reader:
            counts.append(reader.message_count)
    reindex(bag)
    assert (bag / 'metadata.yaml').exists()
    info = BagReader(bag).info()
    assert info.files == [f'multiple_files_{i}.mcap' for i in range(3)]
    assert info.message_count == sum(counts) == sum(d.message_count for d in info.file_details)
    assert [t.name for t in info.topics] == ['/chatter']


def test_a_sqlite3_bag_is_reindexed_from_its_database(tmp_path: Path) -> None:
    bag = tmp_path / 'cdr_test'
    shutil.copytree(JAZZY / 'sqlite3' / 'cdr_test', bag)
    original = read_metadata(bag / 'metadata.yaml')
    (bag / 'metadata.yaml').unlink()
    reindex(bag)
    generated = read_metadata(bag / 'metadata.yaml')
    assert generated.storage_identifier == 'sqlite3'
    assert (generated.message_count, generated.start_ns, generated.end_ns) == (
        original.message_count, original.start_ns, original.end_ns)
    assert sorted((t.name, t.type, t.message_count) for t in generated.topics) == sorted(
        (t.name, t.type, t.message_count) for t in original.topics)


def test_a_failed_rewrite_leaves_the_file_as_it_was(tmp_path: Path,
                                                    monkeypatch: pytest.MonkeyPatch) -> None:
    file = killed(tmp_path, world_models(300), 0.8)
    before = file.read_bytes()
    real = reindexing._rewrite

    def broken(scan: Scan, out: BinaryIO) -> None:
        out.write(b'half a file')
        real(scan, out)
        raise OSError('disk full')

    monkeypatch.setattr(reindexing, '_rewrite', broken)
    with pytest.raises(OSError, match='disk full'):
        reindex(file.parent)
    assert file.read_bytes() == before
    assert sorted(p.name for p in file.parent.iterdir()) == [file.name]


def test_a_file_with_nothing_readable_is_an_error_and_is_left_alone(tmp_path: Path) -> None:
    bag = tmp_path / 'bag'
    bag.mkdir()
    garbage = bag / 'bag_0.mcap'
    garbage.write_bytes(b'\x89MCAP0\r\n' + bytes(range(256)) * 10)
    with pytest.raises(BagError, match='not one message can be read'):
        reindex(bag)
    assert garbage.read_bytes() == b'\x89MCAP0\r\n' + bytes(range(256)) * 10
    assert sorted(p.name for p in bag.iterdir()) == ['bag_0.mcap']


def test_ros2_bag_reindex_says_what_jazzy_says(tmp_path: Path) -> None:
    file = killed(tmp_path, world_models(100))
    done = subprocess.run([ROS2, 'bag', 'reindex', str(file.parent)], capture_output=True,
                          text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    assert done.stdout.splitlines() == [
        f'[INFO] [rosbag2_cpp]: Beginning reindexing bag in directory: {file.parent}',
        f'[INFO] [rosbag2_cpp]: Rewrote {file} with an index and summary',
        '[INFO] [rosbag2_cpp]: Reindexing complete.']
    info = subprocess.run([ROS2, 'bag', 'info', str(file.parent)], capture_output=True,
                          text=True, timeout=60)
    assert 'ROS Distro:        jazzy' in info.stdout and 'Recovered' not in info.stdout
