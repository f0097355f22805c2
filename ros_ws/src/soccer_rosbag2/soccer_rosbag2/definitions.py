"""Message definitions and type hashes of installed ROS 2 message types, as bags store them.

rosbag2's MCAP schemas are ``ros2msg`` text: the type's ``.msg`` file, then each type it uses
(depth first, once each) after a line of 80 ``=`` and ``MSG: pkg/Type``. The type hash
(``RIHS01_...``) is the one rosidl wrote into the type's ``.json`` description.
"""

from __future__ import annotations

import json
import re
from functools import cache
from pathlib import Path

from soccer_ros2cli.api.ament import package_prefix

SEPARATOR = '=' * 80
PRIMITIVES = frozenset((
    'bool', 'byte', 'char', 'float32', 'float64', 'int8', 'uint8', 'int16', 'uint16', 'int32',
    'uint32', 'int64', 'uint64', 'string', 'wstring'))
_FIELD = re.compile(r'^\s*([A-Za-z][\w/]*)(?:<=\d+)?(?:\[[^\]]*\])?\s+(\w+)\s*(=)?')
"""A field or constant line: its type (without bounds and array marks), name, and '=' for a
constant."""


class UnknownTypeError(LookupError):
    """A message type that is not installed (or not a message type)."""


def split_type(type_name: str) -> tuple[str, str]:
    """'std_msgs/msg/Header' or 'std_msgs/Header' -> ('std_msgs', 'Header')."""
    parts = type_name.split('/')
    if len(parts) == 3 and parts[1] == 'msg':
        return parts[0], parts[2]
    if len(parts) == 2:
        return parts[0], parts[1]
    raise UnknownTypeError(f'{type_name!r} is not a message type name (pkg/msg/Type)')


def _share_file(type_name: str, suffix: str) -> Path:
    package, name = split_type(type_name)
    prefix = package_prefix(package)
    path = prefix / 'share' / package / 'msg' / f'{name}{suffix}' if prefix else None
    if path is None or not path.is_file():
        raise UnknownTypeError(f'message type {type_name} is not installed (no {package}/msg/'
                          f'{name}{suffix} in the ament index)')
    return path


def _used_types(package: str, text: str) -> list[str]:
    """The message types a .msg text's fields use, as 'pkg/Type', in order."""
    used = []
    for line in text.splitlines():
        match = _FIELD.match(line.split('#', 1)[0])
        if match is None or match.group(3):
            continue
        kind = match.group(1)
        if kind in PRIMITIVES:
            continue
        if kind == 'Header':
            kind = 'std_msgs/Header'
        elif '/' not in kind:
            kind = f'{package}/{kind}'
        used.append(kind)
    return used


@cache
def message_definition(type_name: str) -> str:
    """The ros2msg schema text of an installed message type ('pkg/msg/Type')."""
    package, _ = split_type(type_name)
    main = _share_file(type_name, '.msg').read_text()
    seen: list[str] = []

    def visit(pkg: str, text: str) -> None:
        for dep in _used_types(pkg, text):
            if dep not in seen:
                seen.append(dep)
                dep_pkg, _ = split_type(dep)
                visit(dep_pkg, _share_file(dep, '.msg').read_text())

    visit(package, main)
    parts = [main.rstrip('\n')]
    for dep in seen:
        parts.append(f'{SEPARATOR}\nMSG: {dep}\n{_share_file(dep, ".msg").read_text().rstrip()}')
    return '\n'.join(parts) + '\n'


@cache
def type_hash(type_name: str) -> str:
    """The RIHS01 type hash of an installed message type."""
    package, name = split_type(type_name)
    full = f'{package}/msg/{name}'
    description = json.loads(_share_file(type_name, '.json').read_text())
    for entry in description.get('type_hashes', []):
        if entry.get('type_name') == full:
            return entry['hash_string']
    raise UnknownTypeError(f'{full}: no type hash in its type description')
