"""The ros2 subset against a running graph prints what Jazzy's ros2cli prints, exit codes too.

Each test starts the fixture nodes of ros2cli's own tests (jazzy: ros2service/test/fixtures,
ros2node/test/fixtures, ros2param/test/fixtures, ros2topic/test/fixtures), rebuilt here as
nodes of this process spun by a thread, runs the ``ros2`` command on them as a user would and
compares with the expected output of those tests, quoted; ``matches`` compares as
launch_testing does. The project's own nodes are called the same way (sim_node's ``~/reset``,
learner_node's ``~/save``).

Discovery has no daemon here: a verb that looks for one node, topic or service is given a long
``--spin-time``/``--timeout`` (it stops waiting as soon as it sees it, so that costs nothing),
and a verb that lists the whole graph is tried again when discovery was not complete yet, as
ros2cli's tests retry (``retry_on_failure``).
"""

from __future__ import annotations

import gc
import re
import signal
import subprocess
import threading
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest
import rclpy
import yaml
from conftest import ROS2, wait_until
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.action import ActionServer
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import PARAMETER_SEPARATOR_STRING
from rclpy.qos import qos_profile_system_default
from std_msgs.msg import String
from test_cli_output import NO_ARR_ARRAYS, matches
from test_graph import ros2
from test_msgs.action import Fibonacci
from test_msgs.msg import Arrays, Defaults, Strings
from test_msgs.srv import BasicTypes

from soccer_bringup.processes import Child

pytestmark = [pytest.mark.ros, pytest.mark.timeout(180)]
FIND = ('--spin-time', '20')
"""Options of a verb that looks for one thing: wait long, it ends when found."""
NODE = ('--spin-time', '20', '--timeout', '0')
"""The same for ``ros2 param``'s verbs (``--timeout`` counts after the spin time)."""


class InTestGraph:
    """Nodes in this process, in a context of their own, spun by a thread until closed.

    One thread runs the callbacks too (a single-threaded executor), so that once it has
    joined none is left running. A multi-threaded executor's pool went on with a callback
    after ``close`` had destroyed its node; the callback's InvalidHandle then printed "The
    following exception was never retrieved" into a later test's output when its task was
    garbage-collected (rclpy's ``Executor.shutdown`` does not wait for outstanding callbacks).
    """

    def __init__(self) -> None:
        self.context = Context()
        rclpy.init(args=[], context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.nodes: list[Node] = []
        self._thread = threading.Thread(target=self.executor.spin, daemon=True)

    def node(self, name: str, namespace: str = '/') -> Node:
        """A new node of this graph (create them all before ``start``)."""
        node = Node(name, namespace=namespace, context=self.context)
        self.nodes.append(node)
        self.executor.add_node(node)
        return node

    def start(self) -> None:
        """Spin the nodes in the background."""
        self._thread.start()

    def close(self) -> None:
        """Stop spinning, destroy the nodes and the context."""
        self.executor.shutdown()
        self._thread.join(timeout=5.0)
        for node in self.nodes:
            node.destroy_node()
        rclpy.try_shutdown(context=self.context)


@pytest.fixture
def graph(ros_domain: int) -> Iterator[InTestGraph]:
    """An in-test graph in the test's own domain, closed afterwards."""
    nodes = InTestGraph()
    yield nodes
    nodes.close()
    gc.collect()  # what the graph leaves behind speaks up in this test, not in a later one


def ros2_all(env: dict[str, str], *commands: tuple[str, ...],
             timeout: float = 60.0) -> list[subprocess.CompletedProcess]:
    """Run several ros2 commands at once (they mostly wait on the graph); every one ends.

    One that does not end in ``timeout`` seconds fails the test with its output and, aborted,
    the Python stack of each of its threads (faulthandler: ``ros_env`` enables it in children).
    """
    procs = [subprocess.Popen([ROS2, *argv], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                              text=True, env=env, cwd='/') for argv in commands]
    try:
        results = []
        for proc in procs:
            try:
                out, err = proc.communicate(timeout=timeout)
            except subprocess.TimeoutExpired:
                proc.send_signal(signal.SIGABRT)
                out, err = proc.communicate(timeout=10.0)
                pytest.fail(f'{" ".join(proc.args[1:])} did not end in {timeout:.0f} s\n'
                            f'stdout:\n{out}\nstderr:\n{err}')
            results.append(subprocess.CompletedProcess(proc.args, proc.returncode, out, err))
        return results
    finally:
        for proc in procs:
            if proc.poll() is None:
                proc.kill()
                proc.wait()


Check = Callable[[subprocess.CompletedProcess], bool]


def ros2_until(env: dict[str, str], *checks: tuple[Check, tuple[str, ...]],
               attempts: int = 4) -> list[subprocess.CompletedProcess]:
    """Listing verbs, run at once; those whose output is not the expected one yet, again.

    Again means one at a time: each running ``ros2`` is a hidden node of the graph, so a
    listing with ``-a`` run beside others counts them (as ros2cli's counts its daemon).
    """
    results = dict(enumerate(ros2_all(env, *(argv for _, argv in checks))))
    for _ in range(attempts - 1):
        pending = [i for i in results if not checks[i][0](results[i])]
        if not pending:
            break
        for i in pending:
            results[i] = ros2_all(env, checks[i][1])[0]
    return [results[i] for i in range(len(checks))]


def exactly(lines: list[str]) -> Check:
    """A check for ``ros2_until``: this output, exit status 0."""
    return lambda result: result.returncode == 0 and result.stdout.splitlines() == lines


# --- ros2 service -----------------------------------------------------------------------------

BUILTIN_SERVICES = {
    'describe_parameters': 'rcl_interfaces/srv/DescribeParameters',
    'get_parameter_types': 'rcl_interfaces/srv/GetParameterTypes',
    'get_parameters': 'rcl_interfaces/srv/GetParameters',
    'get_type_description': 'type_description_interfaces/srv/GetTypeDescription',
    'list_parameters': 'rcl_interfaces/srv/ListParameters',
    'set_parameters': 'rcl_interfaces/srv/SetParameters',
    'set_parameters_atomically': 'rcl_interfaces/srv/SetParametersAtomically',
}
"""ros2service/test/test_cli.py's ``expected_builtin_services``."""


def builtin_services(namespace: str, with_types: bool = False) -> list[str]:
    """ros2service/test/test_cli.py's ``get_expected_builtin_services``."""
    return [f'{namespace}/{name}' + (f' [{kind}]' if with_types else '')
            for name, kind in BUILTIN_SERVICES.items()]


def echo_call_output(**fields: object) -> list[str]:
    """ros2service/test/test_cli.py's ``get_echo_call_output``."""
    request, response = BasicTypes.Request(**fields), BasicTypes.Response(**fields)
    return ['requester: making request: ' + repr(request), '', 'response:', repr(response), '']


def start_echo_servers(graph: InTestGraph) -> None:
    """ros2service/test/fixtures/echo_server.py: /my_ns/echo_server and /my_ns/_hidden_echo_server.

    The hidden one serves '_echo' (ros2service's test launches these two).
    """
    def echo(request: BasicTypes.Request, response: BasicTypes.Response) -> BasicTypes.Response:
        for field in request.get_fields_and_field_types():
            setattr(response, field, getattr(request, field))
        return response

    for name, service in (('echo_server', 'echo'), ('_hidden_echo_server', '_echo')):
        graph.node(name, '/my_ns').create_service(BasicTypes, service, echo)
    graph.start()


def without_waiting(text: str) -> str:
    """A call's output without the line ros2service's test filters out too."""
    return text.replace('waiting for service to become available...\n', '', 1)


def test_service_verbs_as_ros2service(graph: InTestGraph, ros_env: dict[str, str]) -> None:
    start_echo_servers(graph)
    # ros2service/test/test_cli.py: test_list_services, test_list_hidden, test_list_with_types,
    # test_list_count.
    listed = ['/my_ns/echo', *builtin_services('/my_ns/echo_server')]
    hidden = ['/my_ns/_echo', *builtin_services('/my_ns/_hidden_echo_server'), *listed]
    typed = ['/my_ns/echo [test_msgs/srv/BasicTypes]',
             *builtin_services('/my_ns/echo_server', with_types=True)]
    checks = ((exactly(listed), ('service', 'list')),
              (exactly(hidden), ('service', 'list', '--include-hidden-services')),
              (exactly(typed), ('service', 'list', '-t')),
              (exactly(['8']), ('service', 'list', '-c')))
    for (check, argv), result in zip(checks, ros2_until(ros_env, *checks), strict=True):
        assert check(result), (argv, result)

    kind, hidden_kind, missing, empty, call = ros2_all(
        ros_env, ('service', 'type', '/my_ns/echo'),
        ('service', '--include-hidden-services', 'type', '/my_ns/_echo'),
        ('service', 'type', '/not_a_service'),
        ('service', 'call', '/my_ns/echo', 'test_msgs/srv/BasicTypes'),
        ('service', 'call', '/my_ns/echo', 'test_msgs/srv/BasicTypes',
         '{bool_value: false, int32_value: -1, float64_value: 0.1, string_value: bazbar}'))
    assert (kind.returncode, kind.stdout) == (0, 'test_msgs/srv/BasicTypes\n')
    assert (hidden_kind.returncode, hidden_kind.stdout) == (0, 'test_msgs/srv/BasicTypes\n')
    assert (missing.returncode, missing.stdout, missing.stderr) == (1, '', '')
    assert empty.returncode == 0 and empty.stderr == ''
    assert without_waiting(empty.stdout).splitlines() == echo_call_output()
    assert call.returncode == 0
    assert without_waiting(call.stdout).splitlines() == echo_call_output(
        bool_value=False, int32_value=-1, float64_value=0.1, string_value='bazbar')


def test_a_service_call_repeats_at_its_rate(graph: InTestGraph, spawn: Callable[..., Child],
                                            ros_env: dict[str, str]) -> None:
    """ros2service/test/test_cli.py, test_repeated_call (at 1 Hz there): two calls in a row."""
    start_echo_servers(graph)
    caller = spawn('call', ROS2, 'service', 'call', '-r', '5', '/my_ns/echo',
                   'test_msgs/srv/BasicTypes',
                   '{bool_value: true, int32_value: 1, float64_value: 1.0, string_value: foobar}')
    expected = 2 * echo_call_output(bool_value=True, int32_value=1, float64_value=1.0,
                                    string_value='foobar')
    assert wait_until(lambda: matches(expected, without_waiting(caller.output()), strict=False),
                      30.0), caller.output()
    assert caller.poll() is None  # still calling: -r repeats until interrupted
    assert interrupt(caller) == 2  # Ctrl-C: ros2cli's main returns signal.SIGINT


def interrupt(child: Child, timeout: float = 10.0) -> int:
    """Ctrl-C a child and return its exit code.

    One still running ``timeout`` seconds later is aborted, failing the test with its output
    and its threads' stacks (faulthandler).
    """
    child.signal(signal.SIGINT)
    try:
        return child.process.wait(timeout)
    except subprocess.TimeoutExpired:
        child.signal(signal.SIGABRT)
        child.process.wait(10.0)
        time.sleep(0.5)  # the output reader takes the stacks' last lines
        pytest.fail(f'{" ".join(child.cmd[1:])} still ran {timeout:.0f} s after Ctrl-C:\n'
                    f'{child.output()}')


# --- ros2 node --------------------------------------------------------------------------------

def start_complex_nodes(graph: InTestGraph) -> None:
    """ros2node/test/fixtures/complex_node.py as /complex_node and /_hidden_complex_node."""
    for name in ('complex_node', '_hidden_complex_node'):
        node = graph.node(name)
        publisher = node.create_publisher(Arrays, 'arrays', qos_profile_system_default)
        node.create_subscription(Strings, 'strings', lambda msg: None,
                                 qos_profile_system_default)
        node.create_service(BasicTypes, 'basic', lambda request, response: response)
        ActionServer(node, Fibonacci, 'fibonacci',
                     lambda goal: (goal.succeed(), Fibonacci.Result())[1])
        node.create_timer(1.0, lambda publisher=publisher: publisher.publish(Arrays()))
    graph.start()


def info_lines(name: str, hidden: bool = False) -> list[str | re.Pattern[str]]:
    """ros2node/test/test_cli.py's expected ``node info`` (test_info_node, ..._hidden_flag)."""
    parameters = [re.compile(rf'\s*{name}/.*parameter.*: rcl_interfaces/srv/.*Parameter.*')] * 6
    services = (['  Service Servers:', *parameters, '    /basic: test_msgs/srv/BasicTypes']
                if hidden else
                ['  Service Servers:', '    /basic: test_msgs/srv/BasicTypes', *parameters])
    return [name, '  Subscribers:', '    /strings: test_msgs/msg/Strings', '  Publishers:',
            '    /arrays: test_msgs/msg/Arrays',
            '    /parameter_events: rcl_interfaces/msg/ParameterEvent',
            '    /rosout: rcl_interfaces/msg/Log', *services, '  Service Clients:',
            *([] if hidden else ['']), '  Action Servers:',
            '    /fibonacci: test_msgs/action/Fibonacci', '  Action Clients:', '']


def test_node_verbs_as_ros2node(graph: InTestGraph, ros_env: dict[str, str]) -> None:
    start_complex_nodes(graph)
    # Whole (ros2node/verb/info.py): sorted endpoints, an empty section is an empty line.
    complex_info = [
        '/complex_node', '  Subscribers:', '    /strings: test_msgs/msg/Strings',
        '  Publishers:', '    /arrays: test_msgs/msg/Arrays',
        '    /parameter_events: rcl_interfaces/msg/ParameterEvent',
        '    /rosout: rcl_interfaces/msg/Log', '  Service Servers:',
        '    /basic: test_msgs/srv/BasicTypes',
        *(f'    /complex_node/{name}: {kind}' for name, kind in BUILTIN_SERVICES.items()),
        '  Service Clients:', '', '  Action Servers:',
        '    /fibonacci: test_msgs/action/Fibonacci', '  Action Clients:', '']
    # ros2node/test/test_cli.py: test_list_nodes, test_list_all_nodes, test_list_node_count,
    # test_list_all_nodes_count (3 there: its daemon's node is the third; there is none here),
    # test_info_node, test_info_hidden_node_no_hidden_flag, test_info_hidden_node_hidden_flag.
    checks = ((exactly(['/complex_node']), ('node', 'list')),
              (exactly(['/_hidden_complex_node', '/complex_node']), ('node', 'list', '-a')),
              (exactly(['1']), ('node', 'list', '-c')),
              (exactly(['2']), ('node', 'list', '-c', '-a')),
              (exactly(complex_info), ('node', 'info', '/complex_node')),
              (lambda r: r.returncode == 0 and matches(info_lines('/_hidden_complex_node', True),
                                                       r.stdout, strict=False),
               ('node', 'info', '/_hidden_complex_node', '--include-hidden')),
              (lambda r: (r.returncode, r.stdout, r.stderr) == (
                  1, '', "Unable to find node '/_hidden_complex_node'\n"),
               ('node', 'info', '/_hidden_complex_node')),
              # ros2node takes the name as given: without its '/' no node has it.
              (lambda r: (r.returncode, r.stderr) == (1, "Unable to find node 'complex_node'\n"),
               ('node', 'info', 'complex_node')))
    results = ros2_until(ros_env, *checks)
    for (check, argv), result in zip(checks, results, strict=True):
        assert check(result), (argv, result)
    assert matches(info_lines('/complex_node'), results[4].stdout, strict=False)


# --- ros2 param -------------------------------------------------------------------------------

# ros2param/test/test_verb_dump.py, EXPECTED_PARAMETER_FILE; test_verb_load.py, the input files.
EXPECTED_PARAMETER_FILE = (
    '/foo/test_node:\n'
    '  ros__parameters:\n'
    '    bool_array_param:\n'
    '    - false\n'
    '    - false\n'
    '    - true\n'
    '    bool_param: true\n'
    '    double_array_param:\n'
    '    - 3.125\n'
    '    - 6.25\n'
    '    - 12.5\n'
    '    double_param: 1.23\n'
    '    foo:\n'
    '      bar:\n'
    '        str_param: foobar\n'
    '      str_param: foo\n'
    '    int_array_param:\n'
    '    - 1\n'
    '    - 2\n'
    '    - 3\n'
    '    int_param: 42\n'
    '    start_type_description_service: true\n'
    '    str_array_param:\n'
    '    - foo\n'
    '    - bar\n'
    '    - baz\n'
    '    str_param: Hello World\n'
    '    use_sim_time: false\n'
)
INPUT_PARAMETER_FILE = (
    '/foo/test_node:\n'
    '  ros__parameters:\n'
    '    bool_array_param:\n'
    '    - true\n'
    '    - false\n'
    '    - false\n'
    '    bool_param: false\n'
    '    double_array_param:\n'
    '    - 2.125\n'
    '    - 1.25\n'
    '    - 2.5\n'
    '    double_param: 1.3\n'
    '    foo:\n'
    '      bar:\n'
    '        str_param: foo_bar\n'
    '      str_param: foobar\n'
    '    int_array_param:\n'
    '    - 42\n'
    '    - 3\n'
    '    - 3\n'
    '    int_param: -42\n'
    '    start_type_description_service: true\n'
    '    str_array_param:\n'
    '    - a_foo\n'
    '    - a_bar\n'
    '    - baz\n'
    '    str_param: Bye World\n'
    '    use_sim_time: false\n'
)
INPUT_WILDCARD_PARAMETER_FILE = (
    '/**:\n'
    '  ros__parameters:\n'
    '    str_param: Wildcard\n'
    '    int_param: 12345\n'
)
INPUT_NODE_OVERLAY_PARAMETER_FILE = (
    '/foo/test_node:\n'
    '  ros__parameters:\n'
    '    str_param: Override\n'
)
# ros2param/test/test_verb_list.py, test_verb_list.
LISTED = ['  bool_array_param', '  bool_param', '  double_array_param', '  double_param',
          '  foo.bar.str_param', '  foo.str_param', '  int_array_param', '  int_param',
          '  start_type_description_service', '  str_array_param', '  str_param',
          '  use_sim_time']


def start_parameter_nodes(graph: InTestGraph) -> None:
    """ros2param/test/fixtures/parameter_node.py as /foo/test_node, and /described_node.

    /described_node has descriptors like the project's nodes declare (a description, a
    range, read-only).
    """
    node = graph.node('test_node', '/foo')
    for name, value in (('bool_param', True), ('int_param', 42), ('double_param', 1.23),
                        ('str_param', 'Hello World'), ('bool_array_param', [False, False, True]),
                        ('int_array_param', [1, 2, 3]), ('str_array_param', ['foo', 'bar', 'baz']),
                        ('double_array_param', [3.125, 6.25, 12.5]),
                        ('foo' + PARAMETER_SEPARATOR_STRING + 'str_param', 'foo'),
                        (PARAMETER_SEPARATOR_STRING.join(('foo', 'bar', 'str_param')), 'foobar')):
        node.declare_parameter(name, value)
    described = graph.node('described_node')
    described.declare_parameter('rate', 1.0, ParameterDescriptor(
        description='Cycles per second.',
        floating_point_range=[FloatingPointRange(from_value=0.1, to_value=20.0, step=0.1)]))
    described.declare_parameter('count', 3, ParameterDescriptor(
        integer_range=[IntegerRange(from_value=1, to_value=100)]))
    described.declare_parameter('seed', 0, ParameterDescriptor(
        description='Fixed at start.', read_only=True, additional_constraints='never changes'))
    graph.start()


def test_param_list_get_set_describe_as_ros2param(graph: InTestGraph,
                                                  ros_env: dict[str, str]) -> None:
    start_parameter_nodes(graph)
    listed, filtered, invalid, invalid_ns, got, hidden_type, unset = ros2_all(
        ros_env, ('param', 'list', '/foo/test_node', *FIND),
        ('param', 'list', '/foo/test_node', '--filter', 'bool.*', *FIND),
        ('param', 'list', 'invalid_node'), ('param', 'list', 'invalid_ns/test_node'),
        ('param', 'get', '/foo/test_node', 'int_array_param', *NODE),
        ('param', 'get', 'foo/test_node', 'str_param', '--hide-type', *NODE),
        ('param', 'get', '/foo/test_node', 'no_such_param', *NODE))
    assert (listed.returncode, listed.stdout.splitlines()) == (0, LISTED)
    assert filtered.stdout.splitlines() == ['  bool_array_param', '  bool_param']
    for result in (invalid, invalid_ns):  # test_verb_list_invalid_node
        assert (result.returncode, result.stdout, result.stderr) == (1, '', 'Node not found\n')
    assert (got.returncode, got.stdout) == (0, 'Integer values are: [1, 2, 3]\n')
    assert (hidden_type.returncode, hidden_type.stdout) == (0, 'Hello World\n')
    assert (unset.returncode, unset.stdout, unset.stderr) == (1, '', 'Parameter not set\n')

    [every] = ros2_until(ros_env, (lambda r: '/foo/test_node:' in r.stdout.splitlines(),
                                   ('param', 'list', '--param-type')))
    lines = every.stdout.splitlines()
    assert lines[lines.index('/foo/test_node:') + 1] == '  bool_array_param (type: boolean array)'
    assert lines[lines.index('/described_node:') + 1] == '  count (type: integer)'

    done, refused, read_only, typed, described = ros2_all(
        ros_env, ('param', 'set', '/foo/test_node', 'int_param', '7', *NODE),
        ('param', 'set', '/described_node', 'rate', '50.0', *NODE),
        ('param', 'set', '/described_node', 'seed', '4', *NODE),
        ('param', 'set', '/foo/test_node', 'int_param', 'text', *NODE),
        ('param', 'describe', '/described_node', 'rate', 'count', 'seed', *NODE))
    assert (done.returncode, done.stdout, done.stderr) == (0, 'Set parameter successful\n', '')
    # A refusal: ros2param's set.py prints it on stderr and returns nothing, exit status 0.
    assert (refused.returncode, refused.stdout) == (0, '')
    assert refused.stderr == ('Setting parameter failed: Parameter rate out of range Min: 0.1, '
                              'Max: 20.0, value: 50.0\n')
    assert (read_only.returncode, read_only.stderr) == (
        0, 'Setting parameter failed: Trying to set a read-only parameter: seed.\n')
    assert typed.returncode == 0 and typed.stderr.startswith('Setting parameter failed: ')
    # ros2param/verb/describe.py's layout.
    assert (described.returncode, described.stdout.splitlines()) == (0, [
        'Parameter name: rate', '  Type: double', '  Description: Cycles per second.',
        '  Constraints:', '    Min value: 0.1', '    Max value: 20.0', '    Step: 0.1',
        'Parameter name: count', '  Type: integer', '  Constraints:', '    Min value: 1',
        '    Max value: 100',
        'Parameter name: seed', '  Type: integer', '  Description: Fixed at start.',
        '  Constraints:', '    Read only: true', '    Additional constraints: never changes'])


def test_param_dump_and_load_as_ros2param(graph: InTestGraph, ros_env: dict[str, str],
                                          tmp_path: Path) -> None:
    start_parameter_nodes(graph)

    def dump() -> subprocess.CompletedProcess:
        return ros2(ros_env, 'param', 'dump', '/foo/test_node', *NODE)

    dumped, invalid, missing_args, missing_file, bad_path = ros2_all(
        ros_env, ('param', 'dump', '/foo/test_node', *NODE), ('param', 'dump', 'invalid_node'),
        ('param', 'load', 'some_node'),
        ('param', 'load', '/foo/test_node', 'invalid_path', *NODE),
        ('param', 'load', 'invalid_node', 'invalid_path', '--timeout', '2'))
    # test_verb_dump: the file, and the blank line print() adds after yaml.dump's text.
    assert (dumped.returncode, dumped.stdout) == (0, EXPECTED_PARAMETER_FILE + '\n')
    assert (invalid.returncode, invalid.stderr) == (1, 'Node not found\n')
    assert missing_args.returncode == 2
    assert ('ros2 param load: error: the following arguments are required: parameter_file'
            in missing_args.stderr)
    assert missing_file.returncode == 1 and 'No such file or directory' in missing_file.stderr
    # test_verb_load_timeout
    assert (bad_path.returncode, bad_path.stderr) == (1, 'Node not found\n')

    # test_verb_load: load the input file, then dump gives it back; the read-only
    # start_type_description_service is refused on stderr and the exit status stays 0.
    params = tmp_path / 'params.yaml'
    params.write_text(INPUT_PARAMETER_FILE)
    loaded = ros2(ros_env, 'param', 'load', '/foo/test_node', str(params), *NODE)
    assert loaded.returncode == 0, loaded.stderr
    assert 'Set parameter str_param successful' in loaded.stdout.splitlines()
    assert loaded.stderr == ('Set parameter start_type_description_service failed: Trying to '
                             'set a read-only parameter: start_type_description_service.\n')
    assert dump().stdout == INPUT_PARAMETER_FILE + '\n'

    # test_verb_load_wildcard.
    params.write_text(INPUT_WILDCARD_PARAMETER_FILE)
    refused = ros2(ros_env, 'param', 'load', '/foo/test_node', str(params), '--no-use-wildcard',
                   *NODE)
    assert refused.returncode == 1
    assert 'Param file does not contain selected parameters' in refused.stderr
    assert ros2(ros_env, 'param', 'load', '/foo/test_node', str(params), *NODE).returncode == 0
    loaded_params = yaml.safe_load(dump().stdout)['/foo/test_node']['ros__parameters']
    assert (loaded_params['str_param'], loaded_params['int_param']) == ('Wildcard', 12345)
    params.write_text(INPUT_WILDCARD_PARAMETER_FILE + '\n' + INPUT_NODE_OVERLAY_PARAMETER_FILE)
    assert ros2(ros_env, 'param', 'load', '/foo/test_node', str(params), *NODE).returncode == 0
    loaded_params = yaml.safe_load(dump().stdout)['/foo/test_node']['ros__parameters']
    assert (loaded_params['str_param'], loaded_params['int_param']) == ('Override', 12345)


# --- ros2 topic -------------------------------------------------------------------------------

def start_talkers(graph: InTestGraph) -> None:
    """ros2topic/test/fixtures: talker_node.py and repeater_node.py, at 10 Hz (1 Hz there).

    Talkers on /chatter and, hidden, /_hidden_chatter; repeaters on /arrays and /defaults.
    """
    for topic in ('chatter', '_hidden_chatter'):
        node = graph.node('talker_node')
        publisher = node.create_publisher(String, topic, 10)
        count = iter(range(1, 1_000_000))
        node.create_timer(0.1, lambda p=publisher, c=count: p.publish(
            String(data=f'Hello World: {next(c)}')))
    for name, msg_type, topic in (('array_repeater', Arrays, '/arrays'),
                                  ('defaults_repeater', Defaults, '/defaults')):
        node = graph.node(name)
        publisher = node.create_publisher(msg_type, topic, qos_profile_system_default)
        node.create_timer(0.1, lambda p=publisher, t=msg_type: p.publish(t()))
    graph.start()


# ros2topic/test/test_cli.py, test_topic_endpoint_info_verbose (std_msgs/msg/String.json).
STD_MSGS_STRING_TYPE_HASH_STR = \
    'RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18'
INFO_VERBOSE = [
    'Type: std_msgs/msg/String',
    '',
    'Publisher count: 1',
    '',
    re.compile(r'Node name: \w+'),
    'Node namespace: /',
    'Topic type: std_msgs/msg/String',
    f'Topic type hash: {STD_MSGS_STRING_TYPE_HASH_STR}',
    re.compile(r'Endpoint type: (INVALID|PUBLISHER|SUBSCRIPTION)'),
    re.compile(r'GID: [\w\.]+'),
    'QoS profile:',
    re.compile(r'  Reliability: (RELIABLE|BEST_EFFORT|SYSTEM_DEFAULT|UNKNOWN)'),
    re.compile(r'  History \(Depth\): (KEEP_LAST|KEEP_ALL|SYSTEM_DEFAULT|UNKNOWN)[\s\(\d\)]?'),
    re.compile(r'  Durability: (VOLATILE|TRANSIENT_LOCAL|SYSTEM_DEFAULT|UNKNOWN)'),
    '  Lifespan: Infinite',
    '  Deadline: Infinite',
    re.compile(r'  Liveliness: (AUTOMATIC|MANUAL_BY_TOPIC|SYSTEM_DEFAULT|UNKNOWN)'),
    '  Liveliness lease duration: Infinite',
    '',
    'Subscription count: 0',
    '',
]


def test_topic_list_info_type_as_ros2topic(graph: InTestGraph, ros_env: dict[str, str]) -> None:
    start_talkers(graph)
    # ros2topic/test/test_cli.py, test_list_topics / test_list_all_topics / test_list_with_types
    # (there with more fixtures), test_list_count.
    # ros2topic/test/test_cli.py: test_list_topics, test_list_all_topics, test_list_with_types
    # (there with more fixtures), test_list_count, test_list_with_verbose,
    # test_topic_endpoint_info.
    topics = ['/arrays', '/chatter', '/defaults', '/parameter_events', '/rosout']
    typed = ['/arrays [test_msgs/msg/Arrays]', '/chatter [std_msgs/msg/String]',
             '/defaults [test_msgs/msg/Defaults]',
             '/parameter_events [rcl_interfaces/msg/ParameterEvent]',
             '/rosout [rcl_interfaces/msg/Log]']
    checks = ((exactly(topics), ('topic', 'list')),
              (exactly(['/_hidden_chatter', *topics]),
               ('topic', 'list', '--include-hidden-topics')),
              (exactly(typed), ('topic', 'list', '-t')),
              (exactly(['5']), ('topic', 'list', '-c')),
              (lambda r: matches(['Published topics:', ' * /arrays [test_msgs/msg/Arrays] 1 '
                                  'publisher', ' * /chatter [std_msgs/msg/String] 1 publisher',
                                  ' * /defaults [test_msgs/msg/Defaults] 1 publisher'],
                                 r.stdout) and r.stdout.endswith('\n\nSubscribed topics:\n\n'),
               ('topic', 'list', '-v')),
              (exactly(['Type: std_msgs/msg/String', 'Publisher count: 1',
                        'Subscription count: 0']), ('topic', 'info', '/chatter')))
    for (check, argv), result in zip(checks, ros2_until(ros_env, *checks), strict=True):
        assert check(result), (argv, result)
    verbose, unknown, relative, kind, hidden, hidden_shown = ros2_all(
        ros_env, ('topic', 'info', '-v', '/chatter'), ('topic', 'info', '/unknown_topic'),
        ('topic', 'info', 'chatter'), ('topic', 'type', '/chatter', *FIND),
        ('topic', 'type', '/_hidden_chatter'),
        ('topic', '--include-hidden-topics', 'type', '/_hidden_chatter', *FIND))
    assert verbose.returncode == 0
    assert matches(INFO_VERBOSE, verbose.stdout), verbose.stdout
    assert len(verbose.stdout.splitlines()) == len(INFO_VERBOSE)
    assert (unknown.returncode, unknown.stderr) == (1, "Unknown topic '/unknown_topic'\n")
    # ros2topic's info takes the name as given: 'chatter' is no topic's name.
    assert (relative.returncode, relative.stderr) == (1, "Unknown topic 'chatter'\n")
    assert (kind.returncode, kind.stdout) == (0, 'std_msgs/msg/String\n')
    assert (hidden.returncode, hidden.stdout) == (1, '')  # test_hidden_topic_type
    assert (hidden_shown.returncode, hidden_shown.stdout) == (0, 'std_msgs/msg/String\n')


def test_topic_echo_options_as_ros2topic(graph: InTestGraph, ros_env: dict[str, str]) -> None:
    start_talkers(graph)
    quiet = ('--no-lost-messages', *FIND)  # no 'A message was lost!!!' among what is compared
    (plain, no_str, csv, no_arr, truncated, field, not_member, no_field, no_publisher, raw,
     filtered, timed_out, info) = ros2_all(
        ros_env, ('topic', 'echo', '/chatter', '--once', *FIND),
        ('topic', 'echo', '--no-str', '/chatter', '--once', *FIND),
        ('topic', 'echo', '--csv', '/defaults', '--once', *quiet),
        ('topic', 'echo', '--no-arr', '/arrays', '--once', *quiet),
        ('topic', 'echo', '--truncate-length', '5', '/chatter', '--once', *quiet),
        ('topic', 'echo', '/arrays', '--field', 'alignment_check', '--once', *quiet),
        ('topic', 'echo', '/arrays', '--field', 'not_member', *quiet),
        ('topic', 'echo', '/arrays', '--field', '.'),
        ('topic', 'echo', '/this_topic_has_no_pub', '--spin-time', '1'),
        ('topic', 'echo', '/chatter', '--raw', '--once', *quiet),
        ('topic', 'echo', '/chatter', '--field', 'data', '--once', *quiet,
         '--filter', 'm.endswith("0")'),
        ('topic', 'echo', '/chatter', '--timeout', '1', '--filter', 'False', *quiet),
        ('topic', 'echo', '/chatter', '--once', '-i', *quiet))
    # ros2topic/test/test_cli.py: test_topic_echo, test_no_str_topic_echo, test_csv_topic_echo,
    # test_no_arr_topic_echo_on_array_message, test_truncate_length_topic_echo,
    # test_topic_echo_field, test_topic_echo_field_not_a_member, test_topic_echo_field_invalid,
    # test_topic_echo_no_publisher.
    assert plain.returncode == 0
    assert matches([re.compile(r"data: 'Hello World: \d+'"), '---'], plain.stdout,
                   strict=False), plain.stdout
    assert matches([re.compile(r"data: '<string length: <\d+>>'"), '---'], no_str.stdout,
                   strict=False), no_str.stdout
    assert csv.stdout == ("True,b'2',100,1.125,1.125,-50,200,-1000,2000,-30000,60000,-40000000,"
                          '50000000\n')
    assert no_arr.stdout.splitlines() == [*NO_ARR_ARRAYS, '---']
    assert matches([re.compile(r'data: Hello...'), '---'], truncated.stdout)
    assert truncated.stdout == 'data: Hello...\n---\n'
    assert field.stdout == '0\n---\n'
    assert (not_member.returncode, not_member.stderr) == (
        1, "Invalid field 'not_member': 'Arrays' object has no attribute 'not_member'\n")
    assert (no_field.returncode, no_field.stderr) == (1, "Invalid field value '.'\n")
    assert no_publisher.returncode == 1
    assert no_publisher.stderr == 'Could not determine the type for the passed topic\n'
    # ros2topic/verb/echo.py: raw bytes printed as Python shows them, a filter on the field.
    assert raw.stdout.startswith("b'\\x00\\x01\\x00\\x00") and raw.stdout.endswith("'\n---\n")
    assert re.fullmatch(r'Hello World: \d*0\n---\n', filtered.stdout), filtered.stdout
    assert (timed_out.returncode, timed_out.stdout) == (0, '')
    head, _, body = info.stdout.partition('---\n')
    assert set(yaml.safe_load(head)) == {'publication_sequence_number', 'received_timestamp',
                                         'reception_sequence_number', 'source_timestamp'}
    assert re.fullmatch(r"data: 'Hello World: \d+'\n---\n", body)


# --- the project's nodes' services ------------------------------------------------------------

def test_the_nodes_services_are_called_from_a_shell(spawn: Callable[..., Child],
                                                    ros_env: dict[str, str],
                                                    tmp_path: Path) -> None:
    """sim_node's ~/reset and learner_node's ~/save through ``ros2 service call``."""
    sim = spawn('sim_node', ROS2, 'run', 'sim_node', 'sim_node')
    learner = spawn('learner_node', ROS2, 'run', 'learner_node', 'learner_node')
    assert wait_until(lambda: 'simulating' in sim.output(), 30.0), sim.output()
    assert wait_until(lambda: 'learning:' in learner.output(), 30.0), learner.output()
    checkpoint = tmp_path / 'saved.npz'
    reset, save, refused = ros2_all(
        ros_env, ('service', 'call', '/sim_node/reset', 'soccer_interfaces/srv/ResetEpisode',
                  '{scenario: shootGoal, seed: 3}'),
        ('service', 'call', '/learner_node/save', 'soccer_interfaces/srv/SaveCheckpoint',
         f'{{path: {checkpoint}}}'),
        ('service', 'call', '/sim_node/reset', 'soccer_interfaces/srv/ResetEpisode',
         '{scenario: basketball}'))
    assert reset.returncode == 0, reset.stderr
    lines = without_waiting(reset.stdout).splitlines()
    assert lines[:3] == ["requester: making request: soccer_interfaces.srv.ResetEpisode_Request("
                         "scenario='shootGoal', seed=3)", '', 'response:']
    assert re.fullmatch(r"soccer_interfaces\.srv\.ResetEpisode_Response\(success=True, "
                        r"message='episode (\d+) of shootGoal started', episode=\1\)", lines[3])
    assert lines[4:] == ['']
    assert save.returncode == 0, save.stderr
    assert 'soccer_interfaces.srv.SaveCheckpoint_Response(success=True, ' in save.stdout
    assert checkpoint.is_file()
    # The node's own refusal is a response like any other: exit status 0.
    assert refused.returncode == 0 and 'success=False' in refused.stdout
