"""Imports flow one way: the ros2 and bag packages know nothing of the soccer packages."""

from __future__ import annotations

import ast

import pytest
from conftest import ROOT

SOCCER_PACKAGES = {'soccer_bringup', 'soccer_interfaces', 'sim_node', 'worldmodel_node',
                   'learner_node', 'robot_bridge'}
SOURCES = ROOT / 'ros_ws' / 'src'


def imported_packages(package: str) -> dict[str, set[str]]:
    """Each top-level package the modules of ``package`` import -> the modules importing it."""
    found: dict[str, set[str]] = {}
    for path in sorted((SOURCES / package / package).rglob('*.py')):
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                names = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names = [node.module]
            else:
                continue
            for name in names:
                found.setdefault(name.split('.')[0], set()).add(path.name)
    return found


@pytest.mark.parametrize(('package', 'forbidden'), [
    ('soccer_ros2cli', SOCCER_PACKAGES | {'soccer_rosbag2'}),
    ('soccer_rosbag2', SOCCER_PACKAGES),
])
def test_the_ros2_and_bag_packages_import_no_soccer_package(package: str,
                                                            forbidden: set[str]) -> None:
    imported = imported_packages(package)
    assert {name: imported[name] for name in forbidden & imported.keys()} == {}


def test_bring_up_uses_both() -> None:
    assert {'soccer_ros2cli', 'soccer_rosbag2'} <= imported_packages('soccer_bringup').keys()
