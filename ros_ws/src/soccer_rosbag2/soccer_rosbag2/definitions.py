"""Message definitions and type hashes of installed ROS 2 types, as bags store them.

rosbag2's MCAP schemas are ``ros2msg`` text, built as Jazzy's
``rosbag2_cpp/message_definitions/local_message_definition_source.cpp`` builds it: the type's
``.msg`` file as it is, then for each type it uses (in name order, depth first, each once) an
empty line, a line of 80 ``=``, ``MSG: pkg/Type`` and that type's text. A service's events
(``pkg/srv/Name_Event``) get the service's definition: a delimiter with ``SRV: pkg/srv/Name``,
the ``.srv`` file, then the message types it uses the same way. The type hash (``RIHS01_...``)
is the one rosidl wrote into the type's ``.json`` description.
"""

from __future__ import annotations

import json
import re
from functools import cache
from pathlib import Path

from soccer_ros2cli.api.ament import package_prefix
from soccer_rosbag2.service_events import EVENT_TYPE_SUFFIX, service_type

SEPARATOR = '=' * 80
PRIMITIVES = frozenset((
    'bool', 'byte', 'char', 'float32', 'float64', 'int8', 'uint8', 'int16', 'uint16', 'int32',
    'uint32', 'int64', 'uint64', 'string', 'wstring'))
_FIELD = re.compile(r'^\s*([A-Za-z][\w/]*)(?:<=\d+)?(?:\[[^\]]*\])?\s+(\w+)\s*(=)?')
"""A field or constant line: its type (without bounds and array marks), name, and '=' for a
constant."""


class UnknownTypeError(LookupError):
    """A message type that is not installed (or not a message or service event type)."""


def split_type(type_name: str) -> tuple[str, str, str]:
    """'std_msgs/msg/Header' or 'std_msgs/Header' -> ('std_msgs', 'msg', 'Header')."""
    parts = type_name.split('/')
    if len(parts) == 3 and parts[1] in ('msg', 'srv') and all(parts):
        return parts[0], parts[1], parts[2]
    if len(parts) == 2 and all(parts):
        return parts[0], 'msg', parts[1]
    raise UnknownTypeError(f'{type_name!r} is not a message type name (pkg/msg/Type)')


def _share_file(package: str, kind: str, name: str, suffix: str) -> Path:
    prefix = package_prefix(package)
    path = prefix / 'share' / package / kind / f'{name}{suffix}' if prefix else None
    if path is None or not path.is_file():
        raise UnknownTypeError(f'type {package}/{kind}/{name} is not installed (no {package}/'
                               f'{kind}/{name}{suffix} in the ament index)')
    return path


def _used_types(package: str, text: str) -> list[str]:
    """The message types a .msg or .srv text's fields use, as 'pkg/Type', sorted, once each."""
    used = set()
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
        used.add(kind)
    return sorted(used)


def _with_dependencies(package: str, text: str, seen: set[str]) -> str:
    """A definition's text followed by those of the message types it uses, not yet seen."""
    for dep in _used_types(package, text):
        if dep not in seen:
            seen.add(dep)
            dep_package, _, dep_name = split_type(dep)
            dep_text = _share_file(dep_package, 'msg', dep_name, '.msg').read_text()
            text += (f'\n{SEPARATOR}\nMSG: {dep}\n'
                     + _with_dependencies(dep_package, dep_text, seen))
    return text


def _described_in(type_name: str) -> tuple[str, str, str]:
    """(package, 'msg' or 'srv', file name) of the interface file describing a type."""
    package, kind, name = split_type(type_name)
    if kind == 'srv':
        if not name.endswith(EVENT_TYPE_SUFFIX):
            raise UnknownTypeError(f'{type_name!r} is not a message type: of a service, only '
                                   'its events (pkg/srv/Name_Event) are recorded')
        name = service_type(name)
    return package, kind, name


@cache
def message_definition(type_name: str) -> str:
    """The ros2msg schema text of an installed message or service event type."""
    package, kind, name = _described_in(type_name)
    text = _share_file(package, kind, name, f'.{kind}').read_text()
    head = f'{SEPARATOR}\nSRV: {package}/srv/{name}\n' if kind == 'srv' else ''
    return head + _with_dependencies(package, text, set())


@cache
def type_hash(type_name: str) -> str:
    """The RIHS01 type hash of an installed message or service event type."""
    package, kind, name = _described_in(type_name)
    full = '/'.join(split_type(type_name))
    description = json.loads(_share_file(package, kind, name, '.json').read_text())
    for entry in description.get('type_hashes', []):
        if entry.get('type_name') == full:
            return entry['hash_string']
    raise UnknownTypeError(f'{full}: no type hash in its type description')
