"""ros2 bag's options: which topics each selects (as Jazzy), help, and refusals.

The record filter cases are those of rosbag2's own
``rosbag2_transport/test/rosbag2_transport/test_topic_filter.cpp`` (jazzy), inputs and
expected topics verbatim; the refusal messages are ros2bag's (``ros2bag/verb/record.py``,
``ros2bag/api/__init__.py``, jazzy).
"""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest
from conftest import ROS2

from soccer_ros2cli.main import main as ros2
from soccer_rosbag2.topic_filter import PlayFilter, RecordFilter

# test_topic_filter.cpp: TestTopicFilter::topics_and_types_with_services_
WITH_SERVICES = {
    '/planning1': ['planning_topic_type'],
    '/planning2': ['planning_topic_type'],
    '/invalid_topic': ['invalid_topic_type'],
    '/invalidated_topic': ['invalidated_topic_type'],
    '/localization': ['localization_topic_type'],
    '/invisible': ['invisible_topic_type'],
    '/status': ['status_topic_type'],
    '/invalid_service/_service_event': ['service/srv/invalid_service_Event'],
    '/invalidated_service/_service_event': ['service/srv/invalidated_service_Event'],
    '/planning_service/_service_event': ['service/srv/planning_service_Event'],
}
HIDDEN = {'topic/a': ['type_a'], 'topic/b': ['type_b'], 'topic/c': ['type_c'],
          '_/topic/a': ['type_a'], '_/topic/b': ['type_b'], '_/topic/c': ['type_c']}
SEVERAL_TYPES = {'topic/a': ['type_a', 'type_a', 'type_a'], 'topic/b': ['type_b'],
                 'topic/c': ['type_c', 'type_c2'], 'topic/d': ['type_d', 'type_d', 'type_d2']}
TOPICS = {'topic/a': ['type_a'], 'topic/b': ['type_b'], 'topic/c': ['type_c'],
          '/service/a/_service_event': ['service/srv/type_a_Event']}
SERVICES = {'topic/a': ['type_a'], '/service/a/_service_event': ['service/srv/type_a_Event'],
            '/service/b/_service_event': ['service/srv/type_b_Event'],
            '/service/c/_service_event': ['service/srv/type_c_Event']}
PLANNING, PLANNING_SERVICE = ['/planning1', '/planning2'], '/planning_service/_service_event'

RECORD_CASES = [  # (test name in test_topic_filter.cpp, graph, options, expected topics)
    ('filter_hidden_topics', HIDDEN, {'all_topics': True, 'include_hidden': True}, set(HIDDEN)),
    ('filter_hidden_topics', HIDDEN, {'all_topics': True}, {'topic/a', 'topic/b', 'topic/c'}),
    ('filter_topics_with_more_than_one_type', SEVERAL_TYPES, {'all_topics': True},
     {'topic/a', 'topic/b'}),
    ('filter_topics', TOPICS, {'topics': ['topic/a']}, {'topic/a'}),
    ('filter_topics', TOPICS, {'topics': ['topic/a', 'topic/b', 'topic/c']},
     {'topic/a', 'topic/b', 'topic/c'}),
    ('filter_topics', TOPICS, {'topics': ['topic/d', 'topic/e', 'topic/f']}, set()),
    ('filter_topics', TOPICS, {'topics': ['topic/a', 'topic/b', 'topic/d']},
     {'topic/a', 'topic/b'}),
    ('filter_services', SERVICES, {'services': ['/service/a/_service_event']},
     {'/service/a/_service_event'}),
    ('filter_services', SERVICES, {'services': [
        '/service/a/_service_event', '/service/b/_service_event', '/service/d/_service_event']},
     {'/service/a/_service_event', '/service/b/_service_event'}),
    ('all_topics_and_exclude_regex', WITH_SERVICES,
     {'exclude_regex': '/inv.*', 'all_topics': True},
     {'/planning1', '/planning2', '/localization', '/status'}),
    ('all_topics_and_exclude_topics', WITH_SERVICES,
     {'exclude_topics': ['/invalid_topic', '/invalidated_topic', '/invisible'],
      'all_topics': True}, {'/planning1', '/planning2', '/localization', '/status'}),
    ('all_topics_and_exclude_type_topics', WITH_SERVICES,
     {'exclude_topic_types': ['localization_topic_type', 'status_topic_type'],
      'all_topics': True},
     {'/planning1', '/planning2', '/invisible', '/invalidated_topic', '/invalid_topic'}),
    ('all_services_and_exclude_regex', WITH_SERVICES,
     {'exclude_regex': '/inv.*', 'all_services': True}, {PLANNING_SERVICE}),
    ('all_services_and_exclude_service_events', WITH_SERVICES,
     {'exclude_services': ['/invalid_service/_service_event',
                           '/invalidated_service/_service_event'], 'all_services': True},
     {PLANNING_SERVICE}),
    ('all_topics_all_services_and_exclude_regex', WITH_SERVICES,
     {'all_topics': True, 'all_services': True, 'exclude_regex': '/inv.*'},
     {*PLANNING, '/localization', '/status', PLANNING_SERVICE}),
    ('regex_and_exclude_regex', WITH_SERVICES,
     {'regex': '/invalid.*', 'exclude_regex': '.invalidated.*'},
     {'/invalid_topic', '/invalid_service/_service_event'}),
    ('regex_and_exclude_topics', WITH_SERVICES,
     {'regex': '/invalid.*', 'exclude_topics': ['/invalidated_topic']},
     {'/invalid_topic', '/invalid_service/_service_event',
      '/invalidated_service/_service_event'}),
    ('regex_and_exclude_service_events', WITH_SERVICES,
     {'regex': '/invalid.*', 'exclude_services': ['/invalidated_service/_service_event']},
     {'/invalid_topic', '/invalidated_topic', '/invalid_service/_service_event'}),
    ('regex_filter', WITH_SERVICES, {'regex': '^/inval'},
     {'/invalid_topic', '/invalidated_topic', '/invalid_service/_service_event',
      '/invalidated_service/_service_event'}),
    ('all_topics_overrides_regex', WITH_SERVICES, {'regex': '/status', 'all_topics': True},
     {t for t in WITH_SERVICES if not t.endswith('_service_event')}),
    ('topic_types', WITH_SERVICES, {'topic_types': ['planning_topic_type']}, set(PLANNING)),
    ('topic_types_topic_names_and_regex', WITH_SERVICES,
     {'topic_types': ['planning_topic_type'], 'topics': ['/localization'], 'regex': '^/stat'},
     {*PLANNING, '/localization', '/status'}),
    ('topic_types_do_not_overlap_with_services', WITH_SERVICES,
     {'topic_types': ['planning_topic_type', 'service/srv/planning_service_Event'],
      'services': ['/invalidated_service/_service_event']},
     {*PLANNING, '/invalidated_service/_service_event'}),
    ('all_topics_overrides_topic_types', WITH_SERVICES,
     {'topic_types': ['planning_topic_type'], 'all_topics': True},
     {t for t in WITH_SERVICES if not t.endswith('_service_event')}),
    ('all_services_overrides_topic_types', WITH_SERVICES,
     {'topic_types': ['planning_topic_type', 'service/srv/planning_service_Event'],
      'all_services': True},
     {*PLANNING, *(t for t in WITH_SERVICES if t.endswith('_service_event'))}),
]


@pytest.mark.parametrize(('case', 'graph', 'options', 'expected'), RECORD_CASES,
                         ids=[f'{c[0]}-{i}' for i, c in enumerate(RECORD_CASES)])
def test_record_selects_the_topics_jazzy_selects(case: str, graph: dict[str, list[str]],
                                                 options: dict, expected: set[str]) -> None:
    selection = RecordFilter(**options)
    assert {t for t, types in graph.items() if selection.selects(t, types)} == expected


def test_record_waits_for_a_publisher_unless_told_not_to() -> None:
    """topic_filter.cpp: unpublished topics are left until one appears; leaf topics on ask."""
    every = RecordFilter(all_topics=True)
    assert not every.takes('/a', ['t'], publishers=0, subscribers=1)
    assert every.takes('/a', ['t'], publishers=1, subscribers=0)
    assert RecordFilter(all_topics=True, include_unpublished=True).takes('/a', ['t'], 0, 1)
    assert not RecordFilter(regex='/a').takes('/a', ['t'], 0, 1)
    # not Jazzy's: a named topic is taken once its type is known (the launcher relies on it)
    assert RecordFilter(topics=['/a']).takes('/a', ['t'], 0, 1)
    assert RecordFilter(services=['/s/_service_event']).takes(
        '/s/_service_event', ['p/srv/S_Event'], 0, 1)
    assert not RecordFilter(all_topics=True, ignore_leaf=True).takes('/a', ['t'], 1, 0)
    # -a is every topic: /rosout and /parameter_events included (no special case in Jazzy)
    assert every.selects('/rosout', ['rcl_interfaces/msg/Log'])
    assert every.selects('/parameter_events', ['rcl_interfaces/msg/ParameterEvent'])


BAG = ['/a', '/ab', '/b', '/clock', '/srv/_service_event']


@pytest.mark.parametrize(('options', 'expected'), [
    ({}, BAG),
    ({'topics': ['/a']}, ['/a', '/srv/_service_event']),  # --topics leaves services alone
    ({'services': ['/srv/_service_event']}, ['/a', '/ab', '/b', '/clock',
                                             '/srv/_service_event']),
    ({'topics': ['/a'], 'services': ['/other/_service_event']}, ['/a']),
    ({'regex': '/a'}, ['/a']),  # the whole name must match (std::regex_match)
    ({'regex': '/a.*'}, ['/a', '/ab']),
    ({'topics': ['/b'], 'regex': '/a.*'}, ['/a', '/ab', '/b']),
    ({'exclude_regex': '/a.*'}, ['/b', '/clock', '/srv/_service_event']),
    ({'exclude_topics': ['/b', '/clock']}, ['/a', '/ab', '/srv/_service_event']),
    ({'exclude_services': ['/srv/_service_event']}, ['/a', '/ab', '/b', '/clock']),
])
def test_play_selects_the_topics_jazzy_replays(options: dict, expected: list[str]) -> None:
    """allow_topic of player.cpp and the MCAP storage's read filter (mcap_storage.cpp)."""
    selection = PlayFilter(**options)
    assert [t for t in BAG if selection.allows(t)] == expected


@pytest.mark.parametrize('verb', ['record', 'play', 'info', 'reindex'])
def test_every_verb_has_help(verb: str, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as done:
        ros2(['bag', verb, '--help'])
    assert done.value.code == 0
    assert capsys.readouterr().out.startswith(f'usage: ros2 bag {verb}')


def test_bag_without_a_verb_lists_the_verbs(capsys: pytest.CaptureFixture[str]) -> None:
    """ros2bag's BagCommand: no verb prints the help and returns 0."""
    assert ros2(['bag']) == 0
    out = capsys.readouterr().out
    assert out.startswith('usage: ros2 bag') and all(
        v in out for v in ('info', 'play', 'record', 'reindex'))


REFUSALS = [  # (arguments, what stderr says); ros2bag's messages unless said otherwise
    (['record'], '[ERROR] [ros2bag]: Need to specify at least one option out of --all, '
                 '--all-topics, --all-services, --services, --topics, --topic-types or --regex'),
    (['record', '--topics', '/a', '--exclude-regex', 'b'],
     '[ERROR] [ros2bag]: --exclude-regex argument requires either --all, --all-topics, '
     '--topic-types, --all-services or --regex'),
    (['record', '--topics', '/a', '--exclude-topics', '/b'],
     '[ERROR] [ros2bag]: --exclude-topics argument requires either --all, --all-topics, '
     '--topic-types or --regex'),
    (['record', '--services', '/s', '--exclude-services', '/t'],
     '[ERROR] [ros2bag]: --exclude-services argument requires either --all, --all-services '
     'or --regex'),
    (['record', '-a', '--use-sim-time', '--no-discovery'],
     '[ERROR] [ros2bag]: --use-sim-time and --no-discovery both set, but are incompatible '
     'settings. The /clock topic needs to be discovered to record with sim time.'),
    (['record', '-a', '--compression-format', 'zstd'],
     '[ERROR] [ros2bag]: Invalid choice: Cannot specify compression format without a '
     'compression mode.'),
    (['record', '-a', '--compression-mode', 'file', '--compression-format', 'zstd'],
     '[ERROR] [ros2bag]: --compression-mode file is not supported'),  # this recorder's
    (['record', '-a', '--custom-data', 'novalue'],
     "[ERROR] [ros2bag]: --custom-data 'novalue': not of the form KEY=VALUE"),  # this one's
]


@pytest.mark.parametrize(('arguments', 'message'), REFUSALS)
def test_record_refuses_what_jazzy_refuses(arguments: list[str], message: str, tmp_path: Path,
                                           capsys: pytest.CaptureFixture[str]) -> None:
    assert ros2(['bag', *arguments, '-o', str(tmp_path / 'bag')]) == 1
    assert capsys.readouterr().err.startswith(message)
    assert not (tmp_path / 'bag').exists()


def test_record_refuses_an_existing_output_folder(tmp_path: Path,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    assert ros2(['bag', 'record', '-a', '-o', str(tmp_path)]) == 1
    assert capsys.readouterr().err == (f"[ERROR] [ros2bag]: Output folder '{tmp_path}' "
                                       'already exists.\n')


def test_record_warns_as_jazzy_when_all_overrides(tmp_path: Path,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    assert ros2(['bag', 'record', '-a', '--topics', '/a', '-e', 'x', '-o', str(tmp_path)]) == 1
    out = capsys.readouterr().out
    assert '[WARN] [ros2bag]: --all or --all-topics will override --topics\n' in out
    assert '[WARN] [ros2bag]: --all, --all-topics or --all-services will override --regex' in out


def test_positional_topics_and_topics_are_exclusive(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as done:
        ros2(['bag', 'record', '/a', '--topics', '/b'])
    assert done.value.code == 2
    assert 'not allowed with argument' in capsys.readouterr().err


@pytest.mark.parametrize(('arguments', 'message'), [
    (['play', '{bag}', '--rate', '0'], 'argument -r/--rate: 0 is not in the valid range (> 0.0)'),
    (['play', '{bag}', '--start-offset', '-1'],
     'argument --start-offset: Value -1 is less than zero.'),
    (['play', '{bag}', '--delay', 'x'], 'argument -d/--delay: x is not the valid type (float)'),
    (['info', '{none}'], "argument bag_path: Bag path '{none}' does not exist!"),
    (['reindex', '{none}'], "argument bag_path: Bag path '{none}' does not exist!"),
])
def test_bad_values_are_argparse_errors_as_in_ros2bag(arguments: list[str], message: str,
                                                      tmp_path: Path,
                                                      capsys: pytest.CaptureFixture[str]) -> None:
    names = {'bag': str(tmp_path), 'none': str(tmp_path / 'none')}
    with pytest.raises(SystemExit) as done:
        ros2(['bag', *(a.format(**names) for a in arguments)])
    assert done.value.code == 2
    assert message.format(**names) in capsys.readouterr().err


def test_play_refuses_a_malformed_remapping(tmp_path: Path,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    assert ros2(['bag', 'play', str(tmp_path), '--remap', '/a=/b']) == 1
    assert capsys.readouterr().err == ("[ERROR] [ros2bag]: --remap '/a=/b': a remapping is of "
                                       'the form old_topic:=new_topic\n')


def test_reindex_refuses_what_is_not_a_bag_directory(tmp_path: Path,
                                                     capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / 'file.mcap').write_bytes(b'')
    assert ros2(['bag', 'reindex', str(tmp_path / 'file.mcap')]) == 1
    assert capsys.readouterr().err == '[ERROR] [ros2bag]: Must specify a bag directory\n'
    (tmp_path / 'empty').mkdir()
    assert ros2(['bag', 'reindex', str(tmp_path / 'empty')]) == 1
    assert 'empty directory' in capsys.readouterr().err
    assert ros2(['bag', 'reindex', str(tmp_path)]) == 1
    assert 'no storage files found for reindexing' in capsys.readouterr().err


def test_refusals_from_the_command_line_have_no_traceback(tmp_path: Path) -> None:
    """The same refusals through the ros2 executable: exit codes and stderr as above."""
    for arguments, code in ((['record'], 1), (['play', str(tmp_path), '--rate', '-2'], 2),
                            (['reindex', str(tmp_path)], 1)):
        done = subprocess.run([ROS2, 'bag', *arguments], capture_output=True, text=True,
                              timeout=60)
        assert done.returncode == code, done.stderr
        assert done.stderr and 'Traceback' not in done.stderr
