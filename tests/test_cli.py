"""The project's ros2 subset, without a running graph: lookup, errors, hand-over, YAML."""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest
from conftest import ROS2

from soccer_interfaces.msg import Command, LearnerStatus, Opponent, WorldModel
from soccer_ros2cli.api.graph import bounded_teardown
from soccer_ros2cli.api.message import MessageError, fill, import_type, parse_values, to_yaml
from soccer_ros2cli.main import build_parser, commands, main


def ros2(*args: str, env: dict[str, str] | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([ROS2, *args], capture_output=True, text=True, timeout=60,
                          env=env, cwd='/')


def test_pkg_executables_lists_the_nodes_from_the_ament_index() -> None:
    result = ros2('pkg', 'executables', 'sim_node')
    assert result.returncode == 0
    assert set(result.stdout.splitlines()) == {'sim_node sim_node', 'sim_node bench',
                                              'sim_node render'}
    full = ros2('pkg', 'executables', '--full-path', 'soccer_bringup').stdout.split()
    assert all(Path(p).parent.name == 'soccer_bringup' and os.access(p, os.X_OK) for p in full)
    assert {Path(p).name for p in full} >= {'soccer', 'demo', 'bench', 'render_bag', 'bag_bench'}


def test_pkg_list_and_prefix() -> None:
    names = ros2('pkg', 'list').stdout.split()
    assert {'sim_node', 'worldmodel_node', 'learner_node', 'robot_bridge', 'soccer_bringup',
            'soccer_interfaces', 'rclpy'} <= set(names)
    prefix = ros2('pkg', 'prefix', 'soccer_interfaces').stdout.strip()
    assert (Path(prefix) / 'share/soccer_interfaces/msg/WorldModel.msg').is_file()


def test_unknown_package_and_executable() -> None:
    result = ros2('run', 'no_such_pkg', 'x')
    assert (result.returncode, result.stderr.strip()) == (1, "Package 'no_such_pkg' not found")
    result = ros2('run', 'sim_node', 'no_such_exe')
    assert (result.returncode, result.stderr.strip()) == (1, 'No executable found')
    assert ros2('pkg', 'executables', 'no_such_pkg').returncode == 1


def test_unknown_command_names_what_is_supported() -> None:
    result = ros2('launch', 'x', 'y')
    assert result.returncode == 2
    assert "invalid choice: 'launch'" in result.stderr
    assert 'supports: run, pkg, node, topic, service, param, interface, bag' in result.stderr


def test_run_passes_arguments_through(tmp_path: Path) -> None:
    """With --prefix, the executable and every argument after it reach the prefix command."""
    result = ros2('run', '--prefix', 'echo', 'sim_node', 'sim_node', 'a', '--ros-args', '-p',
                  'seed:=3', '-r', 'command:=cmd2')
    assert result.returncode == 0
    words = result.stdout.split()
    assert Path(words[0]).name == 'sim_node'
    assert words[1:] == ['a', '--ros-args', '-p', 'seed:=3', '-r', 'command:=cmd2']


def test_hands_over_to_a_sourced_real_ros2(tmp_path: Path) -> None:
    fake = tmp_path / 'ros2'
    fake.write_text('#!/bin/sh\necho "real ros2: $*"\n')
    fake.chmod(0o755)
    env = dict(os.environ, PATH=f'{Path(ROS2).parent}:{tmp_path}:{os.environ["PATH"]}',
               ROS_DISTRO='jazzy')
    assert ros2('topic', 'list', env=env).stdout == 'real ros2: topic list\n'
    env['SOCCER_ROS2_SUBSET'] = '1'
    assert 'real ros2' not in ros2('pkg', 'list', env=env).stdout
    del env['ROS_DISTRO'], env['SOCCER_ROS2_SUBSET']
    assert 'real ros2' not in ros2('pkg', 'list', env=env).stdout


def test_yaml_output_has_the_shape_of_ros2_topic_echo() -> None:
    msg = Command(source='sim/learner', cycle=7, v=0.5, omega=-1.0, kick=True)
    msg.header.frame_id = 'field'
    assert to_yaml(msg) == (
        'header:\n  stamp:\n    sec: 0\n    nanosec: 0\n  frame_id: field\n'
        'source: sim/learner\ncycle: 7\nv: 0.5\nomega: -1.0\nkick: true\nsafety_stop: false\n')


def test_yaml_of_sequences_and_truncation() -> None:
    msg = WorldModel(opponents=[Opponent(id=i, x=float(i)) for i in range(3)])
    text = to_yaml(msg, truncate_length=2)
    assert 'opponents:\n- id: 0\n' in text
    assert text.count('- id:') == 2 and "- '...'" in text
    assert ("opponents: '<sequence type: soccer_interfaces/msg/Opponent, length: 3>'"
            in to_yaml(msg, no_arr=True))


def test_fill_sets_nested_fields_and_names_bad_ones() -> None:
    msg = Command()
    fill(msg, parse_values('{v: 1, omega: 0.5, header: {frame_id: f}, kick: true}'))
    assert (msg.v, msg.omega, msg.header.frame_id, msg.kick) == (1.0, 0.5, 'f', True)
    with pytest.raises(MessageError, match="no field 'speed'"):
        fill(msg, {'speed': 1.0})
    with pytest.raises(MessageError, match="'v'"):
        fill(msg, {'v': 'fast'})
    with pytest.raises(MessageError, match=r'\[0, 255\]'):
        fill(WorldModel(), {'last_episode_end': 300})
    with pytest.raises(MessageError, match='true or false'):
        fill(msg, {'kick': 1})
    status = LearnerStatus()
    fill(status, {'selector_q': [1, 2.5], 'skill_names': ['a', 'b']})
    assert list(status.selector_q) == [1.0, 2.5]
    world = WorldModel()
    fill(world, {'opponents': [{'id': 2, 'x': 1.5}]})
    assert (world.opponents[0].id, world.opponents[0].x) == (2, 1.5)
    with pytest.raises(MessageError, match=r'opponents\[0\]\.z'):
        fill(world, {'opponents': [{'z': 1}]})
    with pytest.raises(MessageError, match='not valid YAML'):
        parse_values('{v: [1')


def test_import_type_forms_and_errors() -> None:
    assert import_type('soccer_interfaces/msg/Command') is Command
    assert import_type('soccer_interfaces/Command') is Command
    with pytest.raises(MessageError, match='invalid or not installed'):
        import_type('soccer_interfaces/msg/Nope')
    with pytest.raises(MessageError, match='pkg/msg/Type'):
        import_type('Command')


def test_every_verb_answers_help_with_its_usage(capsys: pytest.CaptureFixture[str]) -> None:
    """``ros2 CMD [VERB] --help`` prints the usage and exits 0, for every command and verb."""
    parser = build_parser(commands())
    for name, command in parser.command_parsers.items():
        verbs = [action for action in command._actions
                 if isinstance(action, argparse._SubParsersAction)]
        for argv in [[name], *([name, verb] for action in verbs for verb in action.choices)]:
            with pytest.raises(SystemExit) as exit_:
                main([*argv, '--help'])
            out = capsys.readouterr().out
            assert exit_.value.code == 0, argv
            assert out.startswith(f'usage: ros2 {" ".join(argv)} '), (argv, out)


def test_a_command_without_verb_prints_its_help(capsys: pytest.CaptureFixture[str]) -> None:
    """As ros2cli's command extensions: no verb, the command's help and exit status 0."""
    for name in ('node', 'topic', 'service', 'param', 'interface', 'pkg'):
        assert main([name]) == 0
        assert capsys.readouterr().out.startswith(f'usage: ros2 {name} ')
    assert main([]) == 0
    assert capsys.readouterr().out.startswith('usage: ros2 ')


@pytest.mark.parametrize(('argv', 'message'), [
    (['service', 'call', '/x', 'nope_pkg/srv/Nope'], 'The passed service type is invalid\n'),
    (['service', 'call', '/x', 'soccer_interfaces/msg/Command'],
     'The passed type is not a service\n'),
    (['service', 'call', '/x', 'soccer_interfaces/srv/ResetEpisode', '{seed: [1'],
     'the values are not valid YAML'),
    (['service', 'call', '/x', 'soccer_interfaces/srv/ResetEpisode', '{speed: 1}'],
     "Failed to populate field 'speed'"),
    (['topic', 'echo', '/x', '--field', '.'], "Invalid field value '.'\n"),
    (['topic', 'echo', '/x', 'nope_pkg/msg/Nope'], 'The passed message type is invalid\n'),
    (['topic', 'echo', '/x', 'std_msgs/msg/String', '--filter', 'm.data +'],
     "Invalid filter expression 'm.data +'"),
    (['topic', 'pub', '/x', 'std_msgs/msg/String', '{data: 1}'], "'data'"),
    (['topic', 'echo', 'bad name!', 'std_msgs/msg/String'], 'topic name'),
    (['interface', 'proto', 'nope_pkg/msg/Nope'], 'is invalid or not installed\n'),
    (['param', 'load', '/nobody', 'x.yaml', '--spin-time', '0', '--timeout', '0'],
     'Node not found\n'),
])
def test_refusals_are_one_clear_line_and_exit_one(argv: list[str], message: str) -> None:
    """The message's first line says what (a YAML error goes on to show where)."""
    result = ros2(*argv)
    assert result.returncode == 1, result
    assert 'Traceback' not in result.stderr, result.stderr
    assert message.rstrip('\n') in result.stderr.splitlines()[0], result.stderr


def test_unknown_verbs_and_options_are_refused_by_argparse() -> None:
    """As ros2cli (argparse): exit status 2, naming what is supported."""
    unknown = ros2('topic', 'bw', '/x')
    assert unknown.returncode == 2
    assert "invalid choice: 'bw'" in unknown.stderr and "'echo'" in unknown.stderr
    option = ros2('service', 'call', '/x', 'std_srvs/srv/Empty', '--timeout', '1')
    assert option.returncode == 2 and 'unrecognized arguments: --timeout' in option.stderr


BOUNDED = """
import ctypes, sys, time
from soccer_ros2cli.api.graph import bounded_teardown
print('the output', end='')
with bounded_teardown(1.0):
    {body}
sys.exit(0)
"""


@pytest.mark.parametrize('body, hangs', [
    # libc's sleep through PyDLL keeps the GIL, as a hanging rcl_node_fini does.
    ('ctypes.PyDLL(None).sleep(60)', True),
    ('time.sleep(0.1)', False)])
def test_a_hung_teardown_ends_the_verb_with_its_output(body: str, hangs: bool) -> None:
    started = time.monotonic()
    result = subprocess.run([sys.executable, '-c', BOUNDED.format(body=body)],
                            capture_output=True, text=True, timeout=60)
    assert result.stdout == 'the output'
    if hangs:
        assert result.returncode == 1
        assert 'Timeout' in result.stderr
        assert time.monotonic() - started < 30
    else:
        assert (result.returncode, result.stderr) == (0, '')


def test_a_bounded_teardown_works_where_stderr_is_captured_in_memory(
        capsys: pytest.CaptureFixture[str]) -> None:
    """In-process callers (the bench, the tests) replace sys.stderr with one without a file."""
    with bounded_teardown(30.0):
        print('inside')
    assert capsys.readouterr().out == 'inside\n'
