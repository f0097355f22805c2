"""Damaged bags: info and play say what was recovered and lost; garbage metadata.yaml is named."""

from __future__ import annotations

import random
import re
import shutil
import subprocess
from collections.abc import Callable
from pathlib import Path

import pytest
from conftest import ROOT, ROS2
from mcap.reader import make_reader
from mcap.records import ChunkIndex
from rclpy.qos import QoSProfile
from rclpy.serialization import deserialize_message
from test_bags import world_models, write_bag

from soccer_interfaces.msg import WorldModel
from soccer_ros2cli.api.graph import cli_node
from soccer_rosbag2.player import Player, PlayOptions
from soccer_rosbag2.reader import BagError, BagReader
from soccer_rosbag2.summary import format_info

ONE_CHUNK = ROOT / 'tests' / 'fixtures' / 'one_chunk'
"""The graph's first sample bag (one zstd chunk, 404 messages), kept for the damage tests."""
COUNT = 600
"""World models in each bag written here: 0.1 s apart, in chunks of 16 KiB (about 40 each)."""
PERIOD_NS = 100_000_000
CHUNK_HEADER = 9 + 8 + 8 + 8 + 4 + 4
"""Bytes of a chunk record before its compression's name: opcode, length, times, size, CRC."""


def recorded(directory: Path, chunk_compression: str = 'none') -> tuple[Path, list[WorldModel]]:
    """A closed bag of world models in several chunks; its MCAP file and its models."""
    models = world_models(COUNT)
    write_bag(directory, models, chunk_size=16 * 1024, chunk_compression=chunk_compression)
    return directory / f'{directory.name}_0.mcap', models


def damaged(file: Path, directory: Path, damage: Callable[[bytearray], None]) -> Path:
    """A copy of the bag of ``file`` whose MCAP file ``damage`` has changed; the copy's file."""
    shutil.copytree(file.parent, directory, copy_function=shutil.copyfile)
    copy = directory / file.name
    data = bytearray(copy.read_bytes())
    damage(data)
    copy.write_bytes(bytes(data))
    return copy


def chunk_indexes(file: Path) -> list[ChunkIndex]:
    """Where the chunks of an intact file are, by its summary."""
    with file.open('rb') as stream:
        return make_reader(stream).get_summary().chunk_indexes


def held(file: Path, index: ChunkIndex) -> slice:
    """Which of a bag's models (0.1 s apart) a chunk of its file holds, by their log times."""
    first = chunk_indexes(file)[0].message_start_time
    return slice((index.message_start_time - first) // PERIOD_NS,
                 (index.message_end_time - first) // PERIOD_NS + 1)


def cut_at(offset: int) -> Callable[[bytearray], None]:
    """A damage: the file ends at ``offset``."""
    return lambda data: data.__delitem__(slice(offset, None))


def flipped(start: int, end: int, count: int = 20) -> Callable[[bytearray], None]:
    """A damage: ``count`` bytes picked at random (always the same) in [start, end) inverted."""
    def flip(data: bytearray) -> None:
        for i in random.Random(1).sample(range(start, end), count):
            data[i] ^= 0xFF
    return flip


def chunk_data(index: ChunkIndex) -> tuple[int, int]:
    """Where a chunk's (compressed) records are in its file."""
    start = index.chunk_start_offset + CHUNK_HEADER + len(index.compression) + 8
    return start, index.chunk_start_offset + index.chunk_length


def decoded(reader: BagReader) -> list[WorldModel]:
    """The world models that can be read from a bag."""
    return [deserialize_message(m.data, WorldModel) for m in reader.messages()]


def lost(recovered: int, promised: int = COUNT) -> str:
    """How a damaged file's line ends."""
    return f'; recovered {recovered} of {promised} messages ({promised - recovered} lost)'


@pytest.mark.parametrize('compression', ['none', 'zstd'])
def test_a_truncated_bag_reads_to_the_cut_and_info_says_what_was_lost(
        tmp_path: Path, compression: str) -> None:
    file, models = recorded(tmp_path / 'run', compression)
    chunk = chunk_indexes(file)[len(chunk_indexes(file)) // 2]
    end = chunk.chunk_start_offset + chunk.chunk_length // 2
    before = held(file, chunk).start  # the models of the chunks before the one it is cut in
    cut = damaged(file, tmp_path / 'cut', cut_at(end))
    reader = BagReader(cut.parent)
    info = reader.info()
    read = decoded(reader)
    assert before <= len(read) < held(file, chunk).stop and read == models[:len(read)]
    if compression == 'none':  # the complete records of the chunk it is cut in, too
        assert len(read) > before
    assert info.message_count == info.topics[0].message_count == len(read)
    assert info.topics[0].offered_qos == reader.metadata.topics[0].offered_qos
    assert reader.recovered and [d.describe() for d in reader.damage] == [
        f'{cut}: the file ends early, at byte {end}, without its footer; it is cut off in the '
        f'chunk at byte {chunk.chunk_start_offset}, of which {len(read) - before} messages '
        f'could be read' + lost(len(read))]
    text = format_info(info, reader.size(), True, reader.damage)
    assert f'Messages:          {len(read)}' in text
    assert f'Damaged:           {cut}: the file ends early' in text


@pytest.mark.ros
def test_playing_a_truncated_bag_plays_what_is_left(ros_domain: int, tmp_path: Path) -> None:
    file, models = recorded(tmp_path / 'run')
    chunk = chunk_indexes(file)[2]
    cut = damaged(file, tmp_path / 'cut', cut_at(chunk.chunk_start_offset + 9000))
    reader = BagReader(cut.parent)
    got: list[WorldModel] = []
    with cli_node() as cli:
        cli.node.create_subscription(WorldModel, '/world_model', got.append,
                                     QoSProfile(depth=COUNT))
        player = Player(cli, reader, PlayOptions(rate=100.0))
        assert cli.wait_for(lambda: cli.node.count_publishers('/world_model') > 0, 10.0)
        stats = player.play()
        assert cli.wait_for(lambda: len(got) == stats.published, 10.0)
    assert held(file, chunk).start < stats.published < held(file, chunk).stop
    assert got == models[:stats.published]
    assert reader.damage[0].describe().endswith(lost(stats.published))


def test_ros2_bag_info_and_play_report_a_truncated_bag(
        tmp_path: Path, ros_env: dict[str, str]) -> None:
    file, _ = recorded(tmp_path / 'run')
    cut = damaged(file, tmp_path / 'cut', cut_at(chunk_indexes(file)[3].chunk_start_offset))
    count = held(file, chunk_indexes(file)[3]).start
    info = subprocess.run([ROS2, 'bag', 'info', str(cut.parent)], capture_output=True,
                          text=True, env=ros_env, timeout=60)
    assert info.returncode == 0, info.stderr
    assert f'Messages:          {count}\n' in info.stdout
    assert f'Damaged:           {cut}: the file ends early' in info.stdout
    assert info.stdout.rstrip().endswith(lost(count))
    play = subprocess.run([ROS2, 'bag', 'play', str(cut.parent), '--rate', '100'],
                          capture_output=True, text=True, env=ros_env, timeout=60)
    assert play.returncode == 0, play.stderr
    assert f'played {count} messages' in play.stdout
    assert f'[WARN] [rosbag2_player]: damaged: {cut}: the file ends early' in play.stderr
    assert play.stderr.rstrip().endswith(lost(count)) and 'Traceback' not in play.stderr


@pytest.mark.parametrize('compression', ['none', 'zstd'])
def test_flipped_bytes_in_a_chunk_lose_that_chunk_only(tmp_path: Path, compression: str) -> None:
    file, models = recorded(tmp_path / 'run', compression)
    intact = BagReader(file.parent)
    assert intact.info() is intact.metadata and not intact.damage  # trusted, once checked
    chunk = chunk_indexes(file)[2]
    flips = damaged(file, tmp_path / 'flips', flipped(*chunk_data(chunk)))
    reader = BagReader(flips.parent)
    info = reader.info()
    gone = held(file, chunk)
    skipped = gone.stop - gone.start
    assert decoded(reader) == models[:gone.start] + models[gone.stop:]
    assert info.message_count == COUNT - skipped
    [damage] = reader.damage
    problem = damage.problems[('chunk', chunk.chunk_start_offset)]
    assert problem.startswith(f'the chunk at byte {chunk.chunk_start_offset} ')
    assert problem.endswith(f': its {skipped} messages are skipped')
    assert damage.describe() == f'{flips}: {problem}' + lost(COUNT - skipped)


@pytest.mark.parametrize('summary', ['intact', 'damaged'])
def test_a_broken_chunk_header_is_read_by_the_summary_when_it_holds(
        tmp_path: Path, summary: str) -> None:
    file, models = recorded(tmp_path / 'run')
    chunk = chunk_indexes(file)[2]
    summary_start = int.from_bytes(file.read_bytes()[-28:-20], 'little')  # by the footer

    def damage(data: bytearray) -> None:
        data[chunk.chunk_start_offset + 8] ^= 0xFF  # the top byte of the chunk's length
        if summary == 'damaged':
            data[summary_start + 100] ^= 0xFF

    broken = damaged(file, tmp_path / 'broken', damage)
    reader = BagReader(broken.parent)
    read = decoded(reader)
    [found] = reader.damage
    if summary == 'intact':  # its index says where the chunk ends
        assert read == models
        assert found.describe() == (
            f'{broken}: the record at byte {chunk.chunk_start_offset} is not the chunk its '
            'summary indexes there' + lost(COUNT))
    else:  # nothing says where the next record starts
        assert read == models[:held(file, chunk).start]
        rest = broken.stat().st_size - chunk.chunk_start_offset
        assert found.describe() == (
            f'{broken}: its summary section fails its CRC check; no record can be read at '
            f'byte {chunk.chunk_start_offset}: the {rest} bytes from there on are lost'
            + lost(len(read)))


def sample_copy(directory: Path, damage: Callable[[bytearray], None]) -> Path:
    """A copy of the one-chunk sample bag (404 messages) with its MCAP file damaged."""
    return damaged(ONE_CHUNK / 'sample_0.mcap', directory, damage)


def test_a_bag_with_nothing_readable_is_an_error_naming_the_file(
        tmp_path: Path, ros_env: dict[str, str]) -> None:
    [chunk] = chunk_indexes(ONE_CHUNK / 'sample_0.mcap')
    cut = sample_copy(tmp_path / 'cut', cut_at(30_000))  # the cases
    flips = sample_copy(tmp_path / 'flips', flipped(*chunk_data(chunk)))
    garbage = tmp_path / 'garbage.mcap'
    garbage.write_bytes(b'\x89MCAP0\r\n' + bytes(range(256)) * 10)
    for file in (cut, flips):
        with pytest.raises(BagError, match=rf'^nothing can be read from the bag: damaged: '
                                           rf'{re.escape(str(file))}: .*; recovered 0 of 404 '
                                           'messages'):
            BagReader(file.parent).info()
    with pytest.raises(BagError, match=rf'damaged: {re.escape(str(garbage))}: the file ends '
                                       'early, at byte 2568, without its footer; no record can '
                                       'be read at byte 8'):
        list(BagReader(garbage).messages())
    for verb in ('info', 'play'):
        result = subprocess.run([ROS2, 'bag', verb, str(cut.parent)], capture_output=True,
                                text=True, env=ros_env, timeout=60)
        assert result.returncode == 1
        assert result.stderr.startswith(
            f'[ERROR] [ros2bag]: nothing can be read from the bag: damaged: {cut}: the file '
            'ends early, at byte 30000')
        assert 'Traceback' not in result.stderr


@pytest.mark.parametrize(('text', 'problem'), [
    (random.Random(7).randbytes(300), r'not UTF-8 text, so not a metadata.yaml \(byte 0x'),
    (b'version: 9\nstorage_identifier: \x00\n',
     r'not YAML: line 2: special characters are not allowed'),
    (b'a: [1, 2\nb: }\n', r"not YAML: line 2, column 2: while parsing a flow sequence, "
                         r"expected ',' or '\]', but got ':'"),
    (b'- a list\n- of things\n', r'not a rosbag2 metadata.yaml: the document is a list'),
    (b'version: 9\nstarting_time: {nanoseconds_since_epoch: 0}\nduration: {nanoseconds: 1}\n'
     b'message_count: lots\ntopics_with_message_count: []\nrelative_file_paths: [a.mcap]\n',
     r"message_count 'lots' is not a message count"),
    (b'version: 9\nstarting_time: {nanoseconds_since_epoch: 0}\nduration: {nanoseconds: 1}\n'
     b'topics_with_message_count: []\nrelative_file_paths: a.mcap\n',
     'relative_file_paths names no files'),
], ids=['binary', 'nul', 'syntax', 'list', 'count', 'files'])
def test_a_garbage_metadata_yaml_is_named_with_what_is_wrong(
        tmp_path: Path, text: bytes, problem: str) -> None:
    (tmp_path / 'metadata.yaml').write_bytes(text)
    where = re.escape(str(tmp_path / 'metadata.yaml'))
    with pytest.raises(BagError, match=rf'^{where}: {problem}'):
        BagReader(tmp_path)


def test_ros2_bag_info_names_a_garbage_metadata_yaml(tmp_path: Path) -> None:
    (tmp_path / 'metadata.yaml').write_bytes(random.Random(7).randbytes(300))
    result = subprocess.run([ROS2, 'bag', 'info', str(tmp_path)], capture_output=True,
                            text=True, timeout=60)
    assert result.returncode == 1 and 'Traceback' not in result.stderr
    assert result.stderr.startswith(
        f'[ERROR] [ros2bag]: {tmp_path / "metadata.yaml"}: not UTF-8 text')
