"""``ros2 launch soccer_bringup soccer.launch.py``: the soccer graph for a full ROS 2 install.

The same graph as ``ros2 run soccer_bringup soccer``: both are built from
``soccer_bringup.graph.describe``, and every launch argument is a ``GraphOptions`` field
(``ros2 launch soccer_bringup soccer.launch.py mode:=lockstep record:=bags/run``). Any node's
exit shuts the whole launch down, as the launcher does.
"""

from dataclasses import fields

from launch import LaunchContext, LaunchDescription
from launch.actions import (
    DeclareLaunchArgument,
    ExecuteProcess,
    OpaqueFunction,
    Shutdown,
    TimerAction,
)
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from soccer_bringup.graph import GraphOptions, describe, option_text, record_arguments

SIMULATOR_DELAY = 2.0
"""Seconds the simulator waits for the learner and the world-model node to connect."""


def _graph(context: LaunchContext) -> list:
    options = GraphOptions.from_strings(
        {f.name: LaunchConfiguration(f.name).perform(context) for f in fields(GraphOptions)})
    actions = []
    record = record_arguments(options)
    if record is not None:
        actions.append(ExecuteProcess(cmd=['ros2', *record], name='recorder', output='screen'))
    for spec in describe(options):
        node = Node(package=spec.package, executable=spec.executable, name=spec.name,
                    parameters=[str(spec.params_file), spec.parameters],
                    output='screen',
                    on_exit=Shutdown(reason=f'{spec.name} exited'))
        actions.append(TimerAction(period=SIMULATOR_DELAY, actions=[node])
                       if spec.after_graph else node)
    return actions


def generate_launch_description() -> LaunchDescription:
    """One launch argument per graph option, then the graph's processes."""
    arguments = [DeclareLaunchArgument(f.name, default_value=option_text(f.default),
                                       description=f.metadata['help'])
                 for f in fields(GraphOptions)]
    return LaunchDescription([*arguments, OpaqueFunction(function=_graph)])
