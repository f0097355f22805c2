"""The ament resource index: which packages are installed where, their executables and resources.

Searched along ``AMENT_PREFIX_PATH``; with nothing sourced, the venv's own prefix, where
``make setup`` installs the workspace.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

_INDEX = Path('share', 'ament_index', 'resource_index')


def prefixes() -> list[Path]:
    """Install prefixes to search, in order: AMENT_PREFIX_PATH, else the interpreter's prefix."""
    value = os.environ.get('AMENT_PREFIX_PATH', '')
    found = [Path(p) for p in value.split(os.pathsep) if p]
    return found or [Path(sys.prefix)]


def resources(resource_type: str) -> dict[str, Path]:
    """Every resource of a type ('packages', 'rosidl_interfaces') with its prefix.

    The first prefix that has a resource wins, as ament_index_python's ``get_resources``.
    """
    found: dict[str, Path] = {}
    for prefix in prefixes():
        index = prefix / _INDEX / resource_type
        if index.is_dir():
            for marker in index.iterdir():
                found.setdefault(marker.name, prefix)
    return found


def resource(resource_type: str, name: str) -> str | None:
    """The content of one resource from the first prefix that has it, None when none has."""
    for prefix in prefixes():
        marker = prefix / _INDEX / resource_type / name
        if marker.is_file():
            return marker.read_text()
    return None


def packages() -> dict[str, Path]:
    """Every package name with the prefix it is installed in (the first prefix wins)."""
    return resources('packages')


def package_prefix(package: str) -> Path | None:
    """The prefix a package is installed in, or None when it is not installed."""
    for prefix in prefixes():
        if (prefix / _INDEX / 'packages' / package).is_file():
            return prefix
    return None


def executables(package: str) -> list[Path]:
    """The executables a package installs in ``<prefix>/lib/<package>/``, sorted by name."""
    prefix = package_prefix(package)
    if prefix is None:
        return []
    lib = prefix / 'lib' / package
    if not lib.is_dir():
        return []
    return sorted(p for p in lib.iterdir() if p.is_file() and os.access(p, os.X_OK))


DDS_PROFILE_VARIABLE = 'FASTRTPS_DEFAULT_PROFILES_FILE'


def dds_profile() -> Path | None:
    """The Fast DDS profile of soccer_ros2cli (fast discovery on loopback), if installed."""
    prefix = package_prefix('soccer_ros2cli')
    path = prefix / 'share' / 'soccer_ros2cli' / 'config' / 'fastdds.xml' if prefix else None
    return path if path is not None and path.is_file() else None


def apply_graph_defaults(env: dict[str, str] | os._Environ) -> None:
    """Fill in what the processes of a graph expect when the user has not set it.

    AMENT_PREFIX_PATH, so that started executables find their shares, and this package's Fast
    DDS profile (see config/fastdds.xml for why).
    """
    env.setdefault('AMENT_PREFIX_PATH', os.pathsep.join(str(p) for p in prefixes()))
    profile = dds_profile()
    if profile is not None:
        env.setdefault(DDS_PROFILE_VARIABLE, str(profile))


def child_environment() -> dict[str, str]:
    """The environment for a started executable: this one with the graph defaults filled in."""
    env = dict(os.environ)
    apply_graph_defaults(env)
    return env
