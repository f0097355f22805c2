"""``ros2 bag info`` against rosbag2's own expectations, on rosbag2's own bags (MCAP, sqlite3).

The expected texts are verbatim from rosbag2 (jazzy):
``rosbag2_tests/test/rosbag2_tests/test_rosbag2_info_end_to_end.cpp`` (run there for both
storages, ``kTestedStorageIDs``) and ``ros2bag/test/test_info.py``.
"""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest
from conftest import ROOT, ROS2

from soccer_rosbag2.metadata import parse_metadata
from soccer_rosbag2.reader import BagReader
from soccer_rosbag2.summary import format_bag_metadata, format_info

BAGS = {'mcap': ROOT / 'tests' / 'fixtures' / 'rosbag2',
        'sqlite3': ROOT / 'tests' / 'fixtures' / 'rosbag2_jazzy' / 'sqlite3'}
FILES = {'mcap': '{}.mcap', 'sqlite3': '{}.db3'}
"""rosbag2_test_common::bag_filename_for_storage_id."""
STORAGES = list(BAGS)


def info(*arguments: str) -> subprocess.CompletedProcess:
    return subprocess.run([ROS2, 'bag', 'info', *arguments], capture_output=True, text=True,
                          timeout=60)


@pytest.mark.parametrize('storage', STORAGES)
def test_info_end_to_end_test(storage: str) -> None:
    done = info(str(BAGS[storage] / 'cdr_test'))
    assert done.returncode == 0, done.stderr
    expected_file = FILES[storage].format('cdr_test_0')
    assert re.search(
        '\nFiles:             ' + expected_file +
        '\nBag size:          .*B'
        '\nStorage id:        ' + storage +
        '\nROS Distro:        ' + 'unknown' +
        '\nDuration:          0.151137181s'
        '\nStart:             Apr  .+ 2020 .*:.*:36.763032325 \\(1586406456.763032325\\)'
        '\nEnd:               Apr  .+ 2020 .*:.*:36.914169506 \\(1586406456.914169506\\)'
        '\nMessages:          7'
        '\nTopic information: ', done.stdout), done.stdout
    assert ('Topic: /test_topic | Type: test_msgs/msg/BasicTypes | Count: 3 | '
            'Serialization Format: cdr\n') in done.stdout
    assert ('Topic: /array_topic | Type: test_msgs/msg/Arrays | Count: 4 | '
            'Serialization Format: cdr') in done.stdout


@pytest.mark.parametrize('storage', STORAGES)
def test_info_with_verbose_option_and_topic_name_option(storage: str) -> None:
    done = info(str(BAGS[storage] / 'bag_with_topics_and_service_events'), '--verbose',
                '--topic-name')
    assert done.returncode == 0, done.stderr
    assert ("Warning! You have set both the '-t' and '-v' parameters. The '-t' parameter "
            'will be ignored.\n') in done.stdout
    expected_file = FILES[storage].format('bag_with_topics_and_service_events')
    assert re.search(
        '\nFiles:             ' + expected_file +
        '\nBag size:          .*B'
        '\nStorage id:        ' + storage +
        '\nROS Distro:        ' + 'unknown' +
        '\nDuration:          0\\.0706.*s'
        '\nStart:             Nov  7 2023 .*:30:36\\..* \\(1699345836\\..*\\)'
        '\nEnd:               Nov  7 2023 .*:30:36\\..* \\(1699345836\\..*\\)'
        '\nMessages:          2'
        '\nTopic information: ', done.stdout), done.stdout
    assert 'Service:           2\n' in done.stdout


@pytest.mark.parametrize('storage', STORAGES)
def test_info_with_verbose_option_end_to_end_test(storage: str) -> None:
    done = info(str(BAGS[storage] / 'bag_with_topics_and_service_events'), '--verbose')
    assert done.returncode == 0, done.stderr
    out = done.stdout
    for line in (
            'Topic: /events/write_split | Type: rosbag2_interfaces/msg/WriteSplitEvent | '
            'Count: 0 | Serialization Format: cdr\n',
            'Topic: /test_topic1 | Type: test_msgs/msg/Strings | Count: 1 | '
            'Serialization Format: cdr\n',
            'Topic: /test_topic2 | Type: test_msgs/msg/Strings | Count: 1 | '
            'Serialization Format: cdr\n',
            'Service:           2\n',
            'Service: /test_service1 | Type: test_msgs/srv/BasicTypes | Request Count: 2 | '
            'Response Count: 2 | Serialization Format: cdr\n',
            'Service: /test_service2 | Type: test_msgs/srv/BasicTypes | Request Count: 2 | '
            'Response Count: 2 | Serialization Format: cdr\n'):
        assert line in out, out


def test_info_fails_gracefully_if_bag_does_not_exist(tmp_path: Path) -> None:
    done = subprocess.run([ROS2, 'bag', 'info', 'does_not_exist'], capture_output=True,
                          text=True, timeout=60, cwd=tmp_path)
    assert done.returncode != 0
    assert "'does_not_exist' does not exist" in done.stderr


def test_info_with_topic_name_option() -> None:
    """ros2bag/test/test_info.py: EXPECTED_OUTPUT of ``info --topic-name`` on empty_bag."""
    done = info('--topic-name', str(BAGS['sqlite3'] / 'empty_bag'))
    assert done.returncode == 0, done.stderr
    assert done.stdout == '/parameter_events\n/rosout\n'


@pytest.mark.parametrize('storage', STORAGES)
def test_services_are_indented_two_more_and_not_counted_as_messages(storage: str) -> None:
    """format_bag_metadata.cpp: services indented 19 + 2, their events not in Messages:."""
    reader = BagReader(BAGS[storage] / 'bag_with_topics_and_service_events')
    text = format_bag_metadata(reader.info(), reader.size())
    assert text.endswith(
        'Service:           2\n'
        'Service information: Service: /test_service1 | Type: test_msgs/srv/BasicTypes | '
        'Event Count: 4 | Serialization Format: cdr\n'
        '                     Service: /test_service2 | Type: test_msgs/srv/BasicTypes | '
        'Event Count: 4 | Serialization Format: cdr\n')
    assert reader.info().message_count == 10 and '\nMessages:          2\n' in text
    # print(metadata) adds a newline; without services the text ends with the empty label
    plain = BagReader(BAGS[storage] / 'cdr_test')
    assert format_info(plain.info(), plain.size()).endswith(
        'Service:           0\nService information: \n')


def test_db3_and_mcap_bags_of_the_same_recording_read_alike() -> None:
    """rosbag2 keeps some bags in both storages: the messages read from each are equal."""
    for name in ('cdr_test', 'talker'):
        mcap = [(m.topic, m.log_time, m.data) for m in BagReader(BAGS['mcap'] / name).messages()]
        db3 = [(m.topic, m.log_time, m.data) for m in BagReader(BAGS['sqlite3'] / name).messages()]
        assert sorted(mcap) == sorted(db3) and mcap, name


# rosbag2_cpp/test/rosbag2_cpp/test_info.cpp (jazzy), read_metadata_supports_version_2 and _6:
# the metadata texts verbatim (storage identifier as the test's parameter), their expectations.
VERSION_2 = (
    'rosbag2_bagfile_information:\n'
    '  version: 2\n'
    '  storage_identifier: {storage}\n'
    '  relative_file_paths:\n'
    '    - some_relative_path\n'
    '    - some_other_relative_path\n'
    '  duration:\n'
    '    nanoseconds: 100\n'
    '  starting_time:\n'
    '    nanoseconds_since_epoch: 1000000\n'
    '  message_count: 50\n'
    '  topics_with_message_count:\n'
    '    - topic_metadata:\n'
    '        name: topic1\n'
    '        type: type1\n'
    '        serialization_format: rmw1\n'
    '      message_count: 100\n'
    '    - topic_metadata:\n'
    '        name: topic2\n'
    '        type: type2\n'
    '        serialization_format: rmw2\n'
    '      message_count: 200\n')
QOS_6 = ('"- history: 1\\n  depth: 1\\n  reliability: 1\\n  durability: '
         '2\\n  deadline:\\n    sec: 0\\n    nsec: 0\\n  lifespan:\\n    sec: 0\\n    nsec: 0\\n  '
         'liveliness: 0\\n  liveliness_lease_duration:\\n    sec: 0\\n    nsec: 0\\n  '
         'avoid_ros_namespace_conventions: false"')
VERSION_6 = (
    'rosbag2_bagfile_information:\n'
    '  version: 6\n'
    '  storage_identifier: {storage}\n'
    '  relative_file_paths:\n'
    '    - some_relative_path\n'
    '    - some_other_relative_path\n'
    '  duration:\n'
    '    nanoseconds: 100\n'
    '  starting_time:\n'
    '    nanoseconds_since_epoch: 1000000\n'
    '  message_count: 50\n'
    '  topics_with_message_count:\n'
    '    - topic_metadata:\n'
    '        name: topic1\n'
    '        type: type1\n'
    '        serialization_format: rmw1\n'
    f'        offered_qos_profiles: {QOS_6}\n'
    '      message_count: 100\n'
    '    - topic_metadata:\n'
    '        name: topic2\n'
    '        type: type2\n'
    '        serialization_format: rmw2\n'
    f'        offered_qos_profiles: {QOS_6}\n'
    '      message_count: 200\n'
    '  compression_format: "zstd"\n'
    '  compression_mode: "FILE"\n'
    '  files:\n'
    '    - path: test.testbag\n'
    '      starting_time:\n'
    '        nanoseconds_since_epoch: 0\n'
    '      duration:\n'
    '        nanoseconds: 100000000\n'
    '      message_count: 200\n'
    '  custom_data:\n'
    '    key1: value1\n'
    '    key2: value2\n')


@pytest.mark.parametrize('storage', STORAGES)
@pytest.mark.parametrize('text', [VERSION_2, VERSION_6], ids=['version_2', 'version_6'])
def test_read_metadata_supports_old_versions(text: str, storage: str) -> None:
    info = parse_metadata(text.format(storage=storage), 'metadata.yaml')
    assert info.version == int(text.split('version: ')[1][0])
    assert info.storage_identifier == storage
    assert info.files == ['some_relative_path', 'some_other_relative_path']
    assert (info.duration_ns, info.start_ns, info.message_count) == (100, 1000000, 50)
    assert [(t.name, t.type, t.serialization_format, t.message_count) for t in info.topics] == [
        ('topic1', 'type1', 'rmw1', 100), ('topic2', 'type2', 'rmw2', 200)]
    if info.version == 6:
        assert info.custom_data == {'key1': 'value1', 'key2': 'value2'}
        assert [(f.path, f.start_ns, f.duration_ns, f.message_count)
                for f in info.file_details] == [('test.testbag', 0, 100000000, 200)]
        assert info.topics[0].offered_qos[0]['reliability'] == 'reliable'  # rmw enum 1
