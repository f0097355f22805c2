"""The ros2 subset prints what Jazzy's ros2cli prints, without a graph: messages and interfaces.

Expected text is quoted from ros2cli's own tests (jazzy branch) where they have it, and from
the source otherwise; each test says which. ros2cli's launch tests compare a line as
launch_testing does, so an expected line there is a part of the real line: ``matches`` below
does the same, and where the real line is known whole, the tests compare it whole.
"""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest
from conftest import ROS2
from test_msgs.msg import (
    Arrays,
    BasicTypes,
    BoundedSequences,
    Defaults,
    Strings,
    UnboundedSequences,
)

from soccer_interfaces.msg import Command, WorldModel
from soccer_ros2cli.api.message import to_csv, to_yaml
from soccer_ros2cli.main import main

Line = str | re.Pattern[str]


def matches(expected: list[Line], text: str, strict: bool = True) -> bool:
    """Whether ``text`` has the ``expected`` lines as launch_testing's ``expect_output`` sees it.

    An expected string is a part of its line, a pattern matches from the line's start. The
    lines come in this order; with ``strict`` one right after the other from the first line
    of the text, else with any lines between them.
    """
    lines = text.splitlines()
    position = 0
    for want in expected:
        found = next((i for i in range(position, len(lines))
                      if (want.match(lines[i]) if isinstance(want, re.Pattern)
                          else want in lines[i])), None)
        if found is None or (strict and found != position):
            return False
        position = found + 1
    return True


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    """Run the ros2 subset in this process: exit status, stdout, stderr."""
    status = main(list(argv))
    out, err = capsys.readouterr()
    return status, out, err


# --- topic echo: rosidl_runtime_py's message_to_yaml / message_to_csv ------------------------

# ros2topic/test/test_cli.py, test_no_arr_topic_echo_on_array_message (a default Arrays).
NO_ARR_ARRAYS = [
    "bool_values: '<array type: boolean[3]>'",
    "byte_values: '<array type: octet[3]>'",
    "char_values: '<array type: uint8[3]>'",
    "float32_values: '<array type: float[3]>'",
    "float64_values: '<array type: double[3]>'",
    "int8_values: '<array type: int8[3]>'",
    "uint8_values: '<array type: uint8[3]>'",
    "int16_values: '<array type: int16[3]>'",
    "uint16_values: '<array type: uint16[3]>'",
    "int32_values: '<array type: int32[3]>'",
    "uint32_values: '<array type: uint32[3]>'",
    "int64_values: '<array type: int64[3]>'",
    "uint64_values: '<array type: uint64[3]>'",
    "string_values: '<array type: string[3]>'",
    "basic_types_values: '<array type: test_msgs/msg/BasicTypes[3]>'",
    "constants_values: '<array type: test_msgs/msg/Constants[3]>'",
    "defaults_values: '<array type: test_msgs/msg/Defaults[3]>'",
    "bool_values_default: '<array type: boolean[3]>'",
    "byte_values_default: '<array type: octet[3]>'",
    "char_values_default: '<array type: uint8[3]>'",
    "float32_values_default: '<array type: float[3]>'",
    "float64_values_default: '<array type: double[3]>'",
    "int8_values_default: '<array type: int8[3]>'",
    "uint8_values_default: '<array type: uint8[3]>'",
    "int16_values_default: '<array type: int16[3]>'",
    "uint16_values_default: '<array type: uint16[3]>'",
    "int32_values_default: '<array type: int32[3]>'",
    "uint32_values_default: '<array type: uint32[3]>'",
    "int64_values_default: '<array type: int64[3]>'",
    "uint64_values_default: '<array type: uint64[3]>'",
    "string_values_default: '<array type: string[3]>'",
    'alignment_check: 0',
]
# ros2topic/test/test_cli.py, test_no_arr_topic_echo_on_seq_message (UnboundedSequences).
NO_ARR_SEQUENCES = [
    "bool_values: '<sequence type: boolean, length: 0>'",
    "byte_values: '<sequence type: octet, length: 0>'",
    "char_values: '<sequence type: uint8, length: 0>'",
    "float32_values: '<sequence type: float, length: 0>'",
    "float64_values: '<sequence type: double, length: 0>'",
    "int8_values: '<sequence type: int8, length: 0>'",
    "uint8_values: '<sequence type: uint8, length: 0>'",
    "int16_values: '<sequence type: int16, length: 0>'",
    "uint16_values: '<sequence type: uint16, length: 0>'",
    "int32_values: '<sequence type: int32, length: 0>'",
    "uint32_values: '<sequence type: uint32, length: 0>'",
    "int64_values: '<sequence type: int64, length: 0>'",
    "uint64_values: '<sequence type: uint64, length: 0>'",
    "string_values: '<sequence type: string, length: 0>'",
    "basic_types_values: '<sequence type: test_msgs/msg/BasicTypes, length: 0>'",
    "constants_values: '<sequence type: test_msgs/msg/Constants, length: 0>'",
    "defaults_values: '<sequence type: test_msgs/msg/Defaults, length: 0>'",
    "bool_values_default: '<sequence type: boolean, length: 3>'",
    "byte_values_default: '<sequence type: octet, length: 3>'",
    "char_values_default: '<sequence type: uint8, length: 3>'",
    "float32_values_default: '<sequence type: float, length: 3>'",
    "float64_values_default: '<sequence type: double, length: 3>'",
    "int8_values_default: '<sequence type: int8, length: 3>'",
    "uint8_values_default: '<sequence type: uint8, length: 3>'",
    "int16_values_default: '<sequence type: int16, length: 3>'",
    "uint16_values_default: '<sequence type: uint16, length: 3>'",
    "int32_values_default: '<sequence type: int32, length: 3>'",
    "uint32_values_default: '<sequence type: uint32, length: 3>'",
    "int64_values_default: '<sequence type: int64, length: 3>'",
    "uint64_values_default: '<sequence type: uint64, length: 3>'",
    "string_values_default: '<sequence type: string, length: 3>'",
    'alignment_check: 0',
]


def test_no_arr_names_arrays_and_sequences_as_ros2_topic_echo() -> None:
    assert to_yaml(Arrays(), no_arr=True).splitlines() == NO_ARR_ARRAYS
    assert to_yaml(UnboundedSequences(), no_arr=True).splitlines() == NO_ARR_SEQUENCES
    # ros2topic/test/test_cli.py, test_no_arr_topic_echo_on_bounded_seq_message: the same
    # with the bound, e.g. "bool_values: '<sequence type: boolean[3], length: 0>'".
    bounded = [re.sub(r'type: ([\w/]+),', r'type: \1[3],', line) for line in NO_ARR_SEQUENCES]
    assert to_yaml(BoundedSequences(), no_arr=True).splitlines() == bounded


def test_no_str_and_truncation_as_ros2_topic_echo() -> None:
    # ros2topic/test/test_cli.py, test_no_str_topic_echo: "data: '<string length: <\d+>>'".
    assert to_yaml(Strings(string_value='Hello World: 7'), no_str=True).splitlines()[0] == \
        "string_value: '<string length: <14>>'"
    # test_truncate_length_topic_echo: 'data: Hello...' with --truncate-length 5.
    assert to_yaml(Strings(string_value='Hello World: 7'), truncate_length=5).splitlines()[0] \
        == 'string_value: Hello...'
    # Sequences keep their first items and a last '...'; --full-length (None) keeps all.
    text = to_yaml(UnboundedSequences(int32_values=list(range(5))), truncate_length=2)
    assert "int32_values:\n- 0\n- 1\n- '...'\n" in text
    assert '- 4\n' in to_yaml(UnboundedSequences(int32_values=list(range(5))),
                              truncate_length=None)


def test_bytes_print_as_characters_and_csv_as_python_does() -> None:
    # rosidl_runtime_py's _convert_value makes bytes text, one character a byte; a byte
    # sequence is a list of such one-character strings.
    assert 'byte_value: A\n' in to_yaml(BasicTypes(byte_value=b'A'))
    assert 'byte_values_default:\n- "\\0"\n- "\\x01"\n- ÿ\n' in to_yaml(UnboundedSequences())
    # ros2topic/test/test_cli.py, test_csv_topic_echo (a default Defaults).
    assert to_csv(Defaults()) == \
        "True,b'2',100,1.125,1.125,-50,200,-1000,2000,-30000,60000,-40000000,50000000"
    # message_to_csv puts a comma only after a non-empty start: an empty first string is
    # no field, an empty one later is.
    assert to_csv(Strings()).startswith("Hello world!,Hello'world!,")
    assert to_csv(Command(source='sim')).startswith('0,0,,sim,0,')
    assert to_csv(WorldModel(), no_str=True).startswith('0,0,<string length: <0>>,')


# --- interface show / list: ros2interface ----------------------------------------------------

# ros2cli's ros2cli_test_interfaces package (jazzy), the files as they are there.
TEST_INTERFACES = {
    'msg/ShortVaried.msg':
        '# A constant\n'
        'bool BOOL_CONST=true # Comment - Nesting Level 1: 1 of 2\n'
        '\n'
        '# Bool and array of bools\n'
        'bool bool_value\n'
        'bool[<=3] bool_values # Comment - Nesting Level 1: 2 of 2\n'
        '\n'
        '# Trailing comment\n',
    'msg/ShortVariedNested.msg':
        '# A short, varied type\n'
        'ShortVaried short_varied # Comment - Nesting Level 2: 1 of 1\n'
        '# Trailing comment\n',
    'msg/ShortVariedMultiNested.msg':
        '# A short, varied, and nested type\n'
        'ShortVariedNested short_varied_nested # Comment - Nesting Level 3: 1 of 1\n'
        '# Trailing comment\n',
    'srv/ShortVariedMultiNested.srv':
        '# Request\n'
        'ShortVariedNested short_varied_nested # Comment - Nesting Level 3: 1 of 2\n'
        '---\n'
        '# Response\n'
        'bool bool_value # Comment - Nesting Level 3: 2 of 2\n',
    'action/ShortVariedMultiNested.action':
        '# Goal definition\n'
        'ShortVariedNested short_varied_nested # Comment - Nesting Level 3: 1 of 2\n'
        '---\n'
        '# Result definition\n'
        'bool bool_value # Comment - Nesting Level 3: 2 of 2\n'
        '---\n'
        '# Feedback definition\n'
        'bool[3] bool_values\n',
}


@pytest.fixture
def test_interfaces(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """ros2cli_test_interfaces installed in a prefix of its own, ahead of the venv's."""
    share = tmp_path / 'share'
    index = share / 'ament_index' / 'resource_index'
    for kind in ('packages', 'rosidl_interfaces'):
        (index / kind).mkdir(parents=True)
    (index / 'packages' / 'ros2cli_test_interfaces').write_text('')
    (index / 'rosidl_interfaces' / 'ros2cli_test_interfaces').write_text(
        '\n'.join(TEST_INTERFACES) + '\n')
    for name, text in TEST_INTERFACES.items():
        path = share / 'ros2cli_test_interfaces' / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    from soccer_ros2cli.api import ament
    monkeypatch.setenv('AMENT_PREFIX_PATH', f'{tmp_path}:{":".join(map(str, ament.prefixes()))}')
    return tmp_path


# ros2interface/test/test_cli.py, test_show_message / _with_all_comments / _with_no_comments.
SHOW_MESSAGE = [
    '# A short, varied, and nested type',
    'ShortVariedNested short_varied_nested # Comment - Nesting Level 3: 1 of 1',
    '\tShortVaried short_varied',
    '\t\tbool BOOL_CONST=true',
    '\t\tbool bool_value',
    '\t\tbool[<=3] bool_values',
    '# Trailing comment',
]
SHOW_MESSAGE_ALL_COMMENTS = [
    '# A short, varied, and nested type',
    'ShortVariedNested short_varied_nested # Comment - Nesting Level 3: 1 of 1',
    '\t# A short, varied type',
    '\tShortVaried short_varied # Comment - Nesting Level 2: 1 of 1',
    '\t\t# A constant',
    '\t\tbool BOOL_CONST=true # Comment - Nesting Level 1: 1 of 2',
    '',
    '\t\t# Bool and array of bools',
    '\t\tbool bool_value',
    '\t\tbool[<=3] bool_values # Comment - Nesting Level 1: 2 of 2',
    '',
    '\t\t# Trailing comment',
    '\t# Trailing comment',
    '# Trailing comment',
]
SHOW_MESSAGE_NO_COMMENTS = [
    'ShortVariedNested short_varied_nested',
    '\tShortVaried short_varied',
    '\t\tbool BOOL_CONST=true',
    '\t\tbool bool_value',
    '\t\tbool[<=3] bool_values',
]
# test_show_service, test_show_action_with_no_comments.
SHOW_SERVICE = [
    '# Request',
    'ShortVariedNested short_varied_nested # Comment - Nesting Level 3: 1 of 2',
    '\tShortVaried short_varied',
    '\t\tbool BOOL_CONST=true',
    '\t\tbool bool_value',
    '\t\tbool[<=3] bool_values',
    '---',
    '# Response',
    'bool bool_value # Comment - Nesting Level 3: 2 of 2',
]
SHOW_ACTION_NO_COMMENTS = [
    'ShortVariedNested short_varied_nested',
    '\tShortVaried short_varied',
    '\t\tbool BOOL_CONST=true',
    '\t\tbool bool_value',
    '\t\tbool[<=3] bool_values',
    '---',
    'bool bool_value',
    '---',
    'bool[3] bool_values',
]


@pytest.mark.usefixtures('test_interfaces')
def test_interface_show_as_ros2interface(capsys: pytest.CaptureFixture[str]) -> None:
    name = 'ros2cli_test_interfaces/{}/ShortVariedMultiNested'
    for argv, expected in (([name.format('msg')], SHOW_MESSAGE),
                           ([name.format('msg'), '--all-comments'], SHOW_MESSAGE_ALL_COMMENTS),
                           ([name.format('msg'), '--no-comments'], SHOW_MESSAGE_NO_COMMENTS),
                           ([name.format('srv')], SHOW_SERVICE),
                           ([name.format('action'), '--no-comments'],
                            SHOW_ACTION_NO_COMMENTS)):
        status, out, err = run(capsys, 'interface', 'show', *argv)
        assert (status, err) == (0, ''), argv
        assert matches(expected, out), (argv, out)
        assert len(out.splitlines()) == len(expected), (argv, out)
    # Whole, a trailing comment cut by --no-comments keeps its '#': ros2interface's show.py
    # cuts the line one character before the comment's text, which rosidl_adapter keeps
    # without the blank after the '#' (ros2cli's test sees only the start of the line).
    assert run(capsys, 'interface', 'show', name.format('msg'), '--no-comments')[1] == (
        'ShortVariedNested short_varied_nested #\n\tShortVaried short_varied #\n'
        '\t\tbool BOOL_CONST=true #\n\t\tbool bool_value\n\t\tbool[<=3] bool_values #\n')


def test_interface_show_refusals_and_stdin() -> None:
    # ros2interface/test/test_cli.py: test_show_not_a_package, test_show_not_an_interface,
    # test_show_stdin; exit status 1 with the message alone.
    def show(*argv: str, stdin: str | None = None) -> subprocess.CompletedProcess:
        return subprocess.run([ROS2, 'interface', 'show', *argv], input=stdin,
                              capture_output=True, text=True, timeout=60)

    missing = show('not_a_package/msg/String')
    assert (missing.returncode, missing.stdout, missing.stderr) == (
        1, '', "Unknown package 'not_a_package'\n")
    unknown = show('test_msgs/msg/NotAMessageTypeName')
    assert unknown.returncode == 1
    assert re.fullmatch(r"Could not find the interface '.+NotAMessageTypeName\.idl'\n",
                        unknown.stderr)
    short = show('std_msgs/String')
    assert (short.returncode, short.stderr) == (
        1, "Invalid name 'std_msgs/String'. Expected three parts separated by '/'\n")
    piped = show('-', stdin='test_msgs/msg/BasicTypes\n')
    assert (piped.returncode, piped.stdout.splitlines()) == (0, [
        'bool bool_value', 'byte byte_value', 'char char_value', 'float32 float32_value',
        'float64 float64_value', 'int8 int8_value', 'uint8 uint8_value', 'int16 int16_value',
        'uint16 uint16_value', 'int32 int32_value', 'uint32 uint32_value',
        'int64 int64_value', 'uint64 uint64_value'])


def test_interface_show_expands_the_soccer_interfaces(capsys: pytest.CaptureFixture[str]) -> None:
    """Nested types one tab deeper, without their comments; a package's own types found."""
    status, out, _ = run(capsys, 'interface', 'show', 'soccer_interfaces/msg/WorldModel')
    assert status == 0
    lines = out.splitlines()
    header = lines.index(next(line for line in lines if line.startswith('std_msgs/Header')))
    assert lines[header + 1:header + 5] == [
        '\tbuiltin_interfaces/Time stamp', '\t\tint32 sec', '\t\tuint32 nanosec',
        '\tstring frame_id']
    opponents = next(i for i, line in enumerate(lines) if line.startswith('Opponent[] opponents'))
    assert lines[opponents + 1].startswith('\t') and not lines[opponents + 1].startswith('\t#')


@pytest.mark.usefixtures('test_interfaces')
def test_interface_list_and_package_as_ros2interface(capsys: pytest.CaptureFixture[str]) -> None:
    # ros2interface/test/test_cli.py, test_list_*: a heading, then '    pkg/kind/Name' lines.
    status, out, _ = run(capsys, 'interface', 'list')
    lines = out.splitlines()
    assert status == 0 and lines[0] == 'Messages:'
    assert [line for line in lines if line.endswith(':')] == ['Messages:', 'Services:',
                                                             'Actions:']
    assert all(re.fullmatch(r'    [A-z0-9_]+(/[A-z0-9_]+)+', line)
               for line in lines if not line.endswith(':'))
    for name in ('test_msgs/msg/BasicTypes', 'test_msgs/msg/Constants', 'test_msgs/msg/Strings',
                 'test_msgs/srv/Arrays', 'test_msgs/srv/BasicTypes', 'test_msgs/srv/Empty',
                 'test_msgs/action/Fibonacci',
                 'ros2cli_test_interfaces/action/ShortVariedMultiNested'):
        assert f'    {name}' in lines
    for flag, heading, kind in (('-m', 'Messages:', 'msg'), ('-s', 'Services:', 'srv'),
                                ('-a', 'Actions:', 'action')):
        only = run(capsys, 'interface', 'list', flag)[1].splitlines()
        assert only[0] == heading and all(f'/{kind}/' in line for line in only[1:])
    both = run(capsys, 'interface', 'list', '-s', '-m')[1].splitlines()
    assert [line for line in both if line.endswith(':')] == ['Messages:', 'Services:']
    # test_package_on_test_msgs_only_msgs, test_packages, test_package_on_nonexistent_package.
    status, out, _ = run(capsys, 'interface', 'package', 'test_msgs', '-m')
    assert status == 0 and 'test_msgs/msg/BasicTypes' in out.splitlines()
    assert all(re.fullmatch(r'test_msgs/msg/[A-z0-9_]+', line) for line in out.splitlines())
    assert run(capsys, 'interface', 'package', 'soccer_interfaces')[1].splitlines()[-2:] == [
        'soccer_interfaces/srv/ResetEpisode', 'soccer_interfaces/srv/SaveCheckpoint']
    assert 'test_msgs' in run(capsys, 'interface', 'packages', '-a')[1].splitlines()
    assert 'soccer_interfaces' not in run(capsys, 'interface', 'packages', '-a')[1]
    assert run(capsys, 'interface', 'package', 'not_a_package') == (
        1, '', "Unknown package 'not_a_package'\n")


def test_interface_proto_as_ros2interface(capsys: pytest.CaptureFixture[str]) -> None:
    # ros2interface/verb/proto.py: message_to_yaml of a default instance (a service's
    # request, an action's goal), between double quotes unless --no-quotes.
    assert run(capsys, 'interface', 'proto', 'soccer_interfaces/srv/ResetEpisode') == (
        0, '"scenario: \'\'\nseed: -1\n"\n', '')
    assert run(capsys, 'interface', 'proto', 'test_msgs/action/Fibonacci', '--no-quotes') == (
        0, 'order: 0\n\n', '')
