"""The nodes' parameter files (soccer_bringup/config) match what the nodes declare; used."""

from __future__ import annotations

import pytest
import yaml

from learner_node.node import LearnerNode
from robot_bridge.node import RobotBridge
from sim_node.node import SimNode
from soccer_bringup.graph import GraphOptions, config_file, describe
from worldmodel_node import node_support
from worldmodel_node.field_view import FieldViewNode
from worldmodel_node.node import WorldModelNode

pytestmark = [pytest.mark.ros, pytest.mark.timeout(60)]

NODES = {'sim_node': SimNode, 'worldmodel_node': WorldModelNode, 'learner_node': LearnerNode,
         'robot_bridge': RobotBridge, 'field_view': FieldViewNode}


@pytest.mark.parametrize('name', list(NODES))
def test_each_config_file_lists_every_declared_parameter_with_its_default(
        name: str, in_process: None) -> None:
    node_support._declared.clear()
    node = NODES[name]()
    try:
        declared = {d.name: d.default for d in node_support._declared}
    finally:
        node.destroy_node()
    listed = yaml.safe_load(config_file(name).read_text())
    assert list(listed) == [name]
    assert listed[name]['ros__parameters'] == declared


def test_the_graph_passes_each_node_its_config_file_before_its_own_settings() -> None:
    for spec in describe(GraphOptions(record='x')):
        command = spec.command('ros2')
        at = command.index('--params-file')
        assert command[at + 1] == str(config_file(spec.executable))
        assert config_file(spec.executable).is_file()
        assert at < command.index('-p')  # the graph's own values come after and win
