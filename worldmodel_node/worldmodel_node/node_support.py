"""What every node of the graph does the same way: parameters, diagnostics, running ``main``.

Parameters are declared with a description and, for numbers, a range that rclpy enforces on
``ros2 param set``. ``diagnostics`` builds each node's ``/diagnostics`` message, stamped on
the node's clock (the simulated time with ``use_sim_time``); ``wall_timer`` paces what must go
by the wall clock whatever the node's clock says (a watchdog, a 10 Hz loop). ``run_node``
is the Jazzy main loop: spin until Ctrl-C or SIGTERM, then destroy the node and shut down,
exiting 0. Before spinning it answers ``--help`` with the node's parameters, refuses
arguments it does not know, and turns a parameter override that does not fit
(``-p seed:=notanint``, a value outside the range) into one line naming it, exit 2.
"""

from __future__ import annotations

import faulthandler
import signal
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.clock import Clock, ClockType
from rclpy.exceptions import ParameterException
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.signals import uninstall_signal_handlers
from rclpy.task import Task
from rclpy.timer import Timer
from rclpy.utilities import remove_ros_args

USAGE_ERROR = 2
"""Exit status of a node started with arguments or parameter values it cannot use."""


@dataclass(frozen=True)
class Declared:
    """One declared parameter, as ``--help`` lists it."""

    name: str
    default: bool | int | float | str
    description: str
    low: float | None
    high: float | None
    read_only: bool


_declared: list[Declared] = []
"""Parameters in the order the running process declared them (for ``--help``)."""


def declare(node: Node, name: str, default: bool | int | float | str, description: str, *,
            low: float | None = None, high: float | None = None,
            read_only: bool = False) -> bool | int | float | str:
    """Declare one parameter with its description and optional range; return its value."""
    descriptor = ParameterDescriptor(description=description, read_only=read_only)
    if low is not None and high is not None:
        if isinstance(default, bool) or not isinstance(default, int | float):
            raise TypeError(f'parameter {name}: a range needs a numeric default')
        if isinstance(default, int):
            descriptor.integer_range = [IntegerRange(from_value=int(low), to_value=int(high))]
        else:
            descriptor.floating_point_range = [
                FloatingPointRange(from_value=float(low), to_value=float(high))]
    _declared.append(Declared(name, default, description, low, high, read_only))
    return node.declare_parameter(name, default, descriptor).value


def diagnostics(node: Node, level: bytes, name: str, hardware_id: str, message: str,
                values: Sequence[tuple[str, object]]) -> DiagnosticArray:
    """One node's status as the /diagnostics message, stamped now; values shown with str()."""
    status = DiagnosticStatus(level=level, name=name, hardware_id=hardware_id, message=message,
                              values=[KeyValue(key=k, value=str(v)) for k, v in values])
    array = DiagnosticArray(status=[status])
    array.header.stamp = node.get_clock().now().to_msg()
    return array


DIAGNOSTICS_PERIOD = 1.0
"""Default seconds between a node's /diagnostics messages."""


def wall_timer(node: Node, period: float, callback: Callable[[], None]) -> Timer:
    """A timer every ``period`` wall-clock seconds, also under ``use_sim_time``.

    On simulated time a node's own timers would stop with the simulation (a watchdog that
    never fires) or race with it (diagnostics at 50 times their rate in lockstep).
    """
    return node.create_timer(period, callback, clock=Clock(clock_type=ClockType.STEADY_TIME))


def diagnostics_timer(node: Node, publish: Callable[[], None]) -> Timer:
    """Declare ``diagnostics_period`` and call ``publish`` at that period, set at run time too."""
    period = declare(node, 'diagnostics_period', DIAGNOSTICS_PERIOD,
                     'Wall-clock seconds between diagnostics messages.', low=0.1, high=60.0)
    timer = wall_timer(node, period, publish)

    def follow(params: list[Parameter]) -> None:
        for p in params:
            if p.name == 'diagnostics_period':
                timer.timer_period_ns = int(p.value * 1e9)
    node.add_post_set_parameters_callback(follow)
    return timer


def parameter_help(declared: Sequence[Declared]) -> str:
    """The ``--help`` text: one entry per parameter with its type, default, range and meaning."""
    lines = ['parameters (set with --ros-args -p name:=value):']
    for d in declared:
        bounds = f', in [{d.low:g}, {d.high:g}]' if d.low is not None else ''
        fixed = ', read-only' if d.read_only else ''
        lines.append(f'  {d.name} ({type(d.default).__name__}, default {d.default!r}'
                     f'{bounds}{fixed})\n      {d.description}')
    return '\n'.join(lines)


def _help(make_node: Callable[[], Node], program: str) -> int:
    """Build the node (its defaults only), list its parameters, and go without spinning."""
    _declared.clear()
    rclpy.init(args=[program, '--ros-args', '--log-level', 'fatal'])  # nothing runs: no logs
    node = None
    try:
        node = make_node()
    except (SystemExit, OSError, ParameterException) as exc:
        if not _declared:
            print(f'{program}: cannot list the parameters: {exc}', file=sys.stderr)
            return 1
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    print(f'usage: {program} [--help] [--ros-args ...]\n\n{parameter_help(_declared)}')
    return 0


def _unraisable(report: sys.UnraisableHookArgs) -> None:
    """Drop rclpy's half-built Task at Ctrl-C; report every other unraisable exception.

    A Ctrl-C inside ``rclpy.task.Task.__init__`` (the executor builds one per callback) leaves
    a Task without ``_exception``, whose ``__del__`` then raises AttributeError (seen once in
    CI, robot_bridge): rclpy's defect, not the node's, and nothing is lost.
    """
    if not (report.object is Task.__del__ and isinstance(report.exc_value, AttributeError)):
        sys.__unraisablehook__(report)


class _Interrupts:
    """Python's SIGINT handler while a node runs: it counts the Ctrl-Cs, then raises as usual.

    A Ctrl-C raises KeyboardInterrupt wherever Python code runs, also inside rclpy's native
    conversion of a message being taken; pybind11 then drops it and raises a bare RuntimeError
    ("Unable to convert call argument '0'", CI, worldmodel_node), before rclpy's signal thread
    has shut the context down. The count tells that RuntimeError from a real failure.
    """

    def __init__(self) -> None:
        self.count = 0

    def __call__(self, signum: int, frame: object) -> None:
        self.count += 1
        signal.default_int_handler(signum, frame)


def run_node(make_node: Callable[[], Node], args: Sequence[str] | None = None) -> int:
    """Initialise rclpy, build the node, spin until Ctrl-C/SIGTERM, clean up; exit status 0."""
    args = list(args) if args is not None else list(sys.argv)
    program = Path(args[0]).name if args else 'node'
    own = remove_ros_args(args=args)[1:]
    if '-h' in own or '--help' in own:
        return _help(make_node, program)
    if own:
        print(f'{program}: unknown arguments {" ".join(own)} (parameters go after --ros-args '
              '-p name:=value; see --help)', file=sys.stderr)
        return USAGE_ERROR
    # A crash in native code (Fast DDS, pymunk, the Foxglove SDK) prints every thread's Python
    # stack into the process's stderr before it dies, so that a segfault says where it was.
    faulthandler.enable(file=sys.__stderr__)
    sys.unraisablehook = _unraisable
    # Before rclpy.init, whose native handler passes each signal on to the one it replaces.
    interrupts = _Interrupts()
    previous_sigint = signal.signal(signal.SIGINT, interrupts)
    rclpy.init(args=args)
    node = None
    # Made before the node, which says it is ready: a Ctrl-C inside an executor's construction
    # leaves rclpy's half-built executor, whose __del__ prints tracebacks (seen once in CI).
    executor = SingleThreadedExecutor()
    try:
        node = make_node()
        rclpy.spin(node, executor)
    except ParameterException as exc:
        print(f'{program}: {exc}', file=sys.stderr)
        return USAGE_ERROR
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except (rclpy_implementation.RCLError, RuntimeError):
        # A failure while running is real. During shutdown it is not: a Ctrl-C can close the
        # context under a subscription being taken (rclpy raises RCLError, or pybind11's
        # RuntimeError converting the half-destroyed message), or interrupt the conversion
        # itself before the context is closed (see _Interrupts).
        if rclpy.ok() and not interrupts.count:
            raise
    finally:
        # rclpy's handlers hand each signal to a thread of rclpy's own, which triggers every
        # executor's guard condition and shuts every context down. Left running beside the
        # clean-up, it triggered a guard condition that the executor's shutdown had just freed
        # (the foxglove_bridge's SIGSEGV in CI, made to happen under gdb by pausing that
        # thread). Uninstalling them waits for that thread to end; SIGTERM is then ignored
        # until the clean-up is done, as rclpy's handler did (a second Ctrl-C still raises).
        uninstall_signal_handlers()
        previous = signal.signal(signal.SIGTERM, signal.SIG_IGN)
        try:
            executor.shutdown()
            if node is not None:
                node.destroy_node()
            rclpy.try_shutdown()
        finally:
            signal.signal(signal.SIGTERM, previous)
            signal.signal(signal.SIGINT, previous_sigint)
    return 0
