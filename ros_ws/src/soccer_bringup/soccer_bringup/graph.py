"""The soccer graph, described once: which nodes run, with which parameters.

Both ``ros2 run soccer_bringup soccer`` (the launcher here) and ``launch/soccer.launch.py``
(for a full ROS 2 install) build their processes from ``describe(options)``, so the two cannot
drift apart. Options arrive either typed (the launcher's command line) or as strings (launch
arguments); ``GraphOptions.from_strings`` converts and checks the latter the same way.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from sim_node.config import KICKERS
from sim_node.scenarios import SCENARIOS
from soccer_ros2cli.api.ament import package_prefix

PACKAGE = 'soccer_bringup'

SOURCES = ('sim', 'external')
"""sim: start the simulator; external: world models come from elsewhere (robot bridge, bag)."""
MODES = ('realtime', 'lockstep')
RECORDED_TOPICS = ('world_model', 'world_state', 'command', 'learner_status',
                   'learner_episodes')
"""What a recording of the graph holds: everything needed to replay or plot a run."""
LOCKSTEP_VIEW_RATE = 25.0
"""World models field_view draws per wall-clock second in lockstep (it draws all in realtime)."""
VIEW_TOPICS = ('field_markers', 'odom', '/tf', '/tf_static')
"""What field_view draws; recorded too when the view runs, so a bag shows the scene."""

Value = bool | int | float | str
CHOICES: dict[str, tuple[str, ...]] = {
    'scenario': tuple(SCENARIOS), 'kicker': tuple(KICKERS), 'mode': MODES, 'source': SOURCES}
"""The allowed values of the options that have a fixed set."""


def _option(default: Value, help_text: str) -> Any:
    """A GraphOptions field with its help text (shown by the launcher and the launch file)."""
    return field(default=default, metadata={'help': help_text})


@dataclass(frozen=True)
class GraphOptions:
    """What a user chooses when starting the graph."""

    scenario: str = _option('goalkeeper', 'simulator scenario: ' + ', '.join(SCENARIOS))
    kicker: str = _option('normal', 'kicker of the learner robot: ' + ', '.join(KICKERS))
    mode: str = _option('realtime', 'realtime (10 Hz) or lockstep (the simulator waits for '
                        'each command)')
    source: str = _option('sim', 'sim: start the simulator; external: world models come from '
                          'elsewhere (robot bridge, bag)')
    seed: int = _option(0, 'seed of the simulator and the learner')
    checkpoint: str = _option('', 'learner checkpoint to load at start and save to; empty: none')
    checkpoint_every: int = _option(10, 'save the checkpoint every N episodes (0: on exit only)')
    learn_skills: bool = _option(True, 'learn inside the skills (true/false)')
    learn_selection: bool = _option(True, 'learn the skill selection (true/false)')
    episode_timeout: float = _option(0.0, "simulated seconds per episode; 0: the scenario's")
    record: str = _option('', 'record the graph into this bag directory; empty: no recording')
    view: bool = _option(True, 'draw the game for Foxglove and RViz: field_markers, odom, /tf '
                         '(field_view; true/false)')
    foxglove: bool = _option(False, 'serve the graph to Foxglove on ws://127.0.0.1:8765 '
                             '(foxglove_bridge; true/false)')
    foxglove_port: int = _option(8765, "the Foxglove bridge's TCP port on 127.0.0.1")

    def __post_init__(self) -> None:
        for name, allowed in CHOICES.items():
            value = getattr(self, name)
            if value not in allowed:
                raise ValueError(f'{name} {value!r}: one of {", ".join(allowed)}')
        if self.checkpoint_every < 0:
            raise ValueError(f'checkpoint_every {self.checkpoint_every}: must be >= 0')
        if not 1 <= self.foxglove_port <= 65535:
            raise ValueError(f'foxglove_port {self.foxglove_port}: 1 to 65535')
        if not 0.0 <= self.episode_timeout <= 3600.0:
            raise ValueError(f'episode_timeout {self.episode_timeout}: 0 to 3600 s')

    @classmethod
    def from_strings(cls, values: dict[str, str]) -> GraphOptions:
        """Options from text (launch arguments, command line); ValueError names a bad one."""
        known = {f.name: f for f in dataclasses.fields(cls)}
        typed: dict[str, Any] = {}
        for name, text in values.items():
            if name not in known:
                raise ValueError(f'unknown option {name!r}; known: {", ".join(known)}')
            typed[name] = parse_value(name, known[name].type, text)
        return cls(**typed)


_TYPES = {'bool': bool, 'int': int, 'float': float, 'str': str}


def parse_value(name: str, kind: str, text: str) -> Value:
    """One option's text as its type (``kind``: the field's annotation, 'int', 'bool', ...)."""
    kind = _TYPES[kind]
    if kind is bool:
        if text.lower() not in ('true', 'false'):
            raise ValueError(f'{name} {text!r}: true or false')
        return text.lower() == 'true'
    try:
        return kind(text)
    except ValueError:
        raise ValueError(f'{name} {text!r}: not a {kind.__name__}') from None


@dataclass(frozen=True)
class NodeSpec:
    """One process of the graph: a ``ros2 run`` executable with its parameters."""

    package: str
    executable: str
    name: str
    parameters: dict[str, Value] = field(default_factory=dict)
    after_graph: bool = False
    """Start once the others are connected, so that no first message is lost."""

    @property
    def params_file(self) -> Path:
        """The node's parameter file (config/<executable>.yaml); ``parameters`` override it."""
        return config_file(self.executable)

    def command(self, ros2: str) -> list[str]:
        """The ``ros2 run`` command line of this process."""
        cmd = [ros2, 'run', self.package, self.executable, '--ros-args',
               '-r', f'__node:={self.name}', '--params-file', str(self.params_file)]
        for key, value in self.parameters.items():
            cmd += ['-p', f'{key}:={format_value(value)}']
        return cmd


def config_file(executable: str) -> Path:
    """Where soccer_bringup installs the parameter file of a node (share/.../config)."""
    prefix = package_prefix(PACKAGE)
    if prefix is None:
        raise RuntimeError(f'{PACKAGE} is not installed: run make setup')
    return prefix / 'share' / PACKAGE / 'config' / f'{executable}.yaml'


def option_text(value: Value) -> str:
    """An option's value as the text ``GraphOptions.from_strings`` reads (launch arguments)."""
    if isinstance(value, bool):
        return 'true' if value else 'false'
    return str(value)


def format_value(value: Value) -> str:
    """A parameter value as ``-p name:=value`` text, which rcl reads as YAML.

    Strings are always single-quoted, so none is read as something else ('', 'true', '1e5').
    """
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, str):
        return "'" + value.replace("'", "''") + "'"
    return str(value)


def describe(options: GraphOptions) -> list[NodeSpec]:
    """The graph's processes for these options, in start order.

    In lockstep every node runs on the simulator's ``/clock`` (``use_sim_time``), so headers,
    ``/diagnostics`` and logs share one time base; in realtime they run on the wall clock.
    """
    nodes = [NodeSpec('learner_node', 'learner_node', 'learner_node', {
        'seed': options.seed,
        'checkpoint': options.checkpoint,
        'checkpoint_every': options.checkpoint_every,
        'learn_skills': options.learn_skills,
        'learn_selection': options.learn_selection,
    })]
    lockstep = options.mode == 'lockstep'
    nodes.append(NodeSpec('worldmodel_node', 'worldmodel_node', 'worldmodel_node', {
        'source': 'auto',
        # In lockstep the simulator may pause (a slow learner, a checkpoint save): not stale.
        'stale_timeout': 5.0 if lockstep else 0.3,
    }))
    if options.view:
        # Lockstep runs at hundreds of cycles a second: a viewer needs no more than this.
        nodes.append(NodeSpec('worldmodel_node', 'field_view', 'field_view', {
            'max_rate': LOCKSTEP_VIEW_RATE if lockstep else 0.0}))
    if options.foxglove:
        nodes.append(NodeSpec(PACKAGE, 'foxglove_bridge', 'foxglove_bridge',
                              {'port': options.foxglove_port}))
    if options.source == 'sim':
        nodes.append(NodeSpec('sim_node', 'sim_node', 'sim_node', {
            'scenario': options.scenario,
            'kicker': options.kicker,
            'mode': options.mode,
            'seed': options.seed,
            'episode_timeout': options.episode_timeout,
            # With a recorder, every reader (the recorder and the view too) must have matched
            # before the first cycle, or the bag would miss the first cycles; 2 or more ask
            # sim_node to hold the first cycle until all acknowledged it (up to a heartbeat,
            # which a graph without a recording need not pay: a viewer loses nothing).
            'min_subscribers': world_model_readers(options) if options.record else 1,
            **({'lockstep_timeout': 5.0} if lockstep else {}),
        }, after_graph=True))
    if lockstep:
        for node in nodes:
            node.parameters['use_sim_time'] = True
    return nodes


def world_model_readers(options: GraphOptions) -> int:
    """How many of the graph's nodes read world_model: the world-model node, view, recorder."""
    return 1 + int(options.view) + int(bool(options.record))


def recorded_topics(options: GraphOptions) -> tuple[str, ...]:
    """The topics a recording of this graph holds."""
    return RECORDED_TOPICS + (VIEW_TOPICS if options.view else ())


def record_arguments(options: GraphOptions) -> list[str] | None:
    """The ``ros2 bag record`` arguments recording this graph, or None when not recording."""
    if not options.record:
        return None
    return ['bag', 'record', '-s', 'mcap', '--storage-preset-profile', 'zstd_fast',
            '-o', options.record, *recorded_topics(options)]
