"""Bags: real rosbag2 MCAP from ROS 2's own recorder, ours read by independent readers."""

from __future__ import annotations

import shutil
import subprocess
from collections import Counter
from pathlib import Path

import pytest
import yaml
from conftest import ROOT, ROS2
from mcap.reader import make_reader
from mcap.writer import Writer
from mcap_ros2.decoder import DecoderFactory
from rclpy.qos import QoSProfile
from rclpy.serialization import deserialize_message, serialize_message
from rosbags.rosbag2 import Reader as RosbagsReader
from std_srvs.srv import Trigger

from sim_node.scenarios import reset
from sim_node.world import World
from soccer_interfaces.msg import WorldModel
from soccer_ros2cli.api.message import import_type
from soccer_rosbag2.metadata import parse_metadata
from soccer_rosbag2.reader import BagError, BagReader
from soccer_rosbag2.summary import format_info
from soccer_rosbag2.writer import BagWriter
from worldmodel_node.model import EpisodeEnd
from worldmodel_node.msgconv import world_model_to_msg
from worldmodel_node.topics import STREAM_QOS

FIXTURES = ROOT / 'tests' / 'fixtures' / 'rosbag2'
GOOD_FIXTURES = ['talker', 'cdr_test', 'test_bag_for_seek', 'convert_a',
                 'bag_with_topics_and_service_events']


def world_models(count: int, seed: int = 1) -> list[WorldModel]:
    """Genuine world models of a simulated episode."""
    world = World(seed=seed)
    models = [reset(world, 'goalkeeper', EpisodeEnd.NONE)]
    while len(models) < count:
        models.append(world.step(0.5, 0.2, False))
    return [world_model_to_msg(m, 'field') for m in models]


def write_bag(directory: Path, models: list[WorldModel], close: bool = True,
              **options: object) -> BagWriter:
    """A bag of world models 0.1 s apart, as the recorder would write it."""
    writer = BagWriter(directory, **options)
    channel = writer.add_topic('/world_model', 'soccer_interfaces/msg/WorldModel',
                               [QoSProfile(depth=10, reliability=STREAM_QOS.reliability)])
    t0 = 1_700_000_000_000_000_000
    for i, msg in enumerate(models):
        writer.write(channel, serialize_message(msg), t0 + i * 100_000_000,
                     t0 + i * 100_000_000 - 1000)
    if close:
        writer.close()
    return writer


@pytest.mark.parametrize('name', GOOD_FIXTURES)
def test_real_bags_read_with_their_counts_and_decode_with_rclpy(name: str) -> None:
    reader = BagReader(FIXTURES / name)
    metadata = yaml.safe_load((FIXTURES / name / 'metadata.yaml').read_text())
    expected = {t['topic_metadata']['name']: (t['topic_metadata']['type'], t['message_count'])
                for t in metadata['rosbag2_bagfile_information']['topics_with_message_count']}
    info = reader.info()
    assert {t.name: (t.type, t.message_count) for t in info.topics} == expected
    counted: Counter = Counter()
    for message in reader.messages():
        msg = deserialize_message(message.data, import_type(message.type))
        again = deserialize_message(serialize_message(msg), import_type(message.type))
        assert again == msg
        counted[message.topic] += 1
    assert counted == Counter({n: c for n, (_, c) in expected.items() if c})
    assert not reader.recovered


def test_info_lays_out_a_real_bag_like_the_real_tool() -> None:
    reader = BagReader(FIXTURES / 'cdr_test')
    text = format_info(reader.info(), reader.size())
    lines = text.splitlines()
    assert lines[1] == 'Files:             cdr_test_0.mcap'
    assert 'Storage id:        mcap' in lines
    assert 'Duration:          0.151137181s' in lines
    assert 'Messages:          7' in lines
    assert lines[-4] == ('Topic information: Topic: /array_topic | Type: test_msgs/msg/Arrays | '
                         'Count: 4 | Serialization Format: cdr')
    assert lines[-3].startswith(' ' * 19 + 'Topic: /test_topic | Type: test_msgs/msg/BasicTypes')
    events = format_info(BagReader(FIXTURES / 'bag_with_topics_and_service_events').info(), 0)
    assert 'Service:           2' in events
    assert ('Service information: Service: /test_service1 | Type: test_msgs/srv/BasicTypes | '
            'Event Count: 4 | Serialization Format: cdr') in events


def test_a_bag_of_another_middleware_is_refused_naming_the_topic(tmp_path: Path) -> None:
    reader = BagReader(FIXTURES / 'wrong_rmw_test')
    assert {t.serialization_format for t in reader.info().topics} == {'wrong_format'}
    with pytest.raises(BagError, match=r"topic /\w+: serialization format 'wrong_format'"):
        next(reader.messages())
    shutil.copy(FIXTURES / 'wrong_rmw_test' / 'wrong_rmw_test_0.mcap', tmp_path)
    with pytest.raises(BagError, match=r"topic /\w+: message encoding 'wrong_format' is not cdr"):
        list(BagReader(tmp_path / 'wrong_rmw_test_0.mcap').messages())


def test_a_bag_without_metadata_is_counted_from_its_file(tmp_path: Path) -> None:
    shutil.copy(FIXTURES / 'cdr_test' / 'cdr_test_0.mcap', tmp_path)
    reader = BagReader(tmp_path)
    info = reader.info()
    assert info.message_count == 7 and not reader.recovered
    assert {t.name: t.message_count for t in info.topics} == {'/array_topic': 4,
                                                              '/test_topic': 3}
    assert 'Recovered:         no metadata.yaml' in format_info(info, reader.size(), False)


def test_not_a_bag_is_a_clear_error(tmp_path: Path) -> None:
    with pytest.raises(BagError, match='no such bag'):
        BagReader(tmp_path / 'nothing')
    (tmp_path / 'x.mcap').write_bytes(b'definitely not an MCAP file')
    with pytest.raises(BagError, match='not an MCAP file'):
        list(BagReader(tmp_path).messages())
    bag = tmp_path / 'bag'
    bag.mkdir()
    (bag / 'metadata.yaml').write_text('rosbag2_bagfile_information: {version: 9}\n')
    with pytest.raises(BagError, match='starting_time is missing'):
        BagReader(bag)


@pytest.mark.parametrize('options', [{}, {'chunk_compression': 'zstd'},
                                     {'compress_messages': True}])
def test_our_bags_read_back_in_independent_readers(tmp_path: Path, options: dict) -> None:
    models = world_models(300)
    bag = tmp_path / 'run'
    write_bag(bag, models, **options)
    info = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert info['version'] == 9 and info['message_count'] == 300
    assert info['topics_with_message_count'][0]['message_count'] == 300
    assert info['topics_with_message_count'][0]['topic_metadata']['type_description_hash'] \
        .startswith('RIHS01_')
    with RosbagsReader(bag) as reader:
        decoded = [deserialize_message(raw, WorldModel) for _, _, raw in reader.messages()]
    assert decoded == models
    assert [deserialize_message(m.data, WorldModel) for m in BagReader(bag).messages()] == models
    if not options.get('compress_messages'):
        with (bag / 'run_0.mcap').open('rb') as stream:
            reader = make_reader(stream, decoder_factories=[DecoderFactory()])
            ours = [decoded for *_, decoded in reader.iter_decoded_messages()]
        assert [(m.cycle, m.x, m.ball_x, len(m.opponents)) for m in ours] == [
            (m.cycle, m.x, m.ball_x, len(m.opponents)) for m in models]


def test_metadata_round_trips(tmp_path: Path) -> None:
    writer = write_bag(tmp_path / 'b', world_models(5))
    again = parse_metadata((tmp_path / 'b' / 'metadata.yaml').read_text(), 'b')
    assert again == writer.info


def test_a_cut_off_recording_reads_to_its_last_chunk(tmp_path: Path) -> None:
    models = world_models(600)
    writer = write_bag(tmp_path / 'live', models, close=False, chunk_size=16 * 1024)
    writer.flush()
    data = writer.path.read_bytes()
    for fraction in (0.5, 0.9):
        cut = tmp_path / f'cut{fraction}'
        cut.mkdir()
        (cut / 'live_0.mcap').write_bytes(data[:int(len(data) * fraction)])
        reader = BagReader(cut)
        read = [deserialize_message(m.data, WorldModel) for m in reader.messages()]
        assert reader.recovered and 0 < len(read) < len(models)
        assert read == models[:len(read)]
        text = format_info(reader.info(), reader.size(), False, reader.damage)
        assert f'Messages:          {len(read)}' in text and 'Recovered:         yes' in text
        assert f'Damaged:           {cut / "live_0.mcap"}: the file ends early' in text


def test_bag_info_command(tmp_path: Path) -> None:
    ok = subprocess.run([ROS2, 'bag', 'info', str(FIXTURES / 'talker')], capture_output=True,
                        text=True, timeout=60)
    assert ok.returncode == 0, ok.stderr
    assert 'Topic: /topic | Type: std_msgs/msg/String | Count: 10' in ok.stdout
    missing = subprocess.run([ROS2, 'bag', 'info', str(tmp_path / 'none')],
                             capture_output=True, text=True, timeout=60)
    # ros2bag's check_path_exists, an argparse error (test_rosbag2_info_end_to_end.cpp:
    # "'does_not_exist' does not exist", a failing exit code)
    assert missing.returncode == 2
    assert f"Bag path '{tmp_path / 'none'}' does not exist!" in missing.stderr
    wrong = subprocess.run([ROS2, 'bag', 'play', str(FIXTURES / 'wrong_rmw_test')],
                           capture_output=True, text=True, timeout=60)
    assert wrong.returncode == 1 and "serialization format 'wrong_format'" in wrong.stderr


def test_the_files_of_a_split_bag_are_read_in_split_order(tmp_path: Path) -> None:
    models = world_models(12)
    for i in (10, 2, 1, 0):  # name_0, name_1, name_2, name_10: not in text order
        write_bag(tmp_path / f'part{i}', [models[i]])
        (tmp_path / f'part{i}' / f'part{i}_0.mcap').rename(tmp_path / f'run_{i}.mcap')
    cycles = [deserialize_message(m.data, WorldModel).cycle
              for m in BagReader(tmp_path).messages()]
    assert cycles == [models[i].cycle for i in (0, 1, 2, 10)]


def test_a_jazzy_service_schema_of_unknown_encoding_still_reads(tmp_path: Path) -> None:
    """A Jazzy service event schema: encoding 'unknown' (all fields primitive).

    So local_message_definition_source.cpp writes it; rosbags 0.11 cannot open such a file,
    the mcap library can.
    """
    file = tmp_path / 'events.mcap'
    event = Trigger.Event()
    event.response.append(Trigger.Response(success=True, message='done'))
    with file.open('wb') as stream:
        mcap = Writer(stream)
        mcap.start(profile='ros2', library='like rosbag2')
        schema = mcap.register_schema('std_srvs/srv/Trigger_Event', 'unknown', b'')
        channel = mcap.register_channel('/trig/_service_event', 'cdr', schema)
        mcap.add_message(channel, log_time=5, data=serialize_message(event), publish_time=5)
        mcap.finish()
    (message,) = BagReader(file).messages()
    assert (message.topic, message.type, message.log_time) == (
        '/trig/_service_event', 'std_srvs/srv/Trigger_Event', 5)
    assert deserialize_message(message.data, Trigger.Event).response[0].message == 'done'
