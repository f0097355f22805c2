"""Message types by name, and messages to and from YAML the way ros2cli prints and parses them."""

from __future__ import annotations

import array
import importlib
import re
from collections import OrderedDict
from collections.abc import Iterable
from typing import Any

import numpy as np
import yaml
from rosidl_parser import definition

from soccer_ros2cli.api.defaults import TRUNCATE_LENGTH
from soccer_ros2cli.api.errors import CliError


class MessageError(CliError, ValueError):
    """A type name or field value that cannot be used; the message says which and why."""


def import_type(name: str, kind: str = 'msg') -> type:
    """The interface class for 'pkg/kind/Type' ('pkg/Type': of ``kind``); MessageError if none."""
    parts = name.split('/')
    if len(parts) == 2:
        parts = [parts[0], kind, parts[1]]
    if len(parts) != 3 or not all(parts):
        raise MessageError(
            f"The passed message type '{name}' is invalid (expected pkg/{kind}/Type)")
    package, kind, type_name = parts
    try:
        module = importlib.import_module(f'{package}.{kind}')
        return getattr(module, type_name)
    except (ImportError, AttributeError) as exc:
        raise MessageError(f"The message type '{name}' is invalid or not installed") from exc


_SEQUENCE_VALUES = (list, tuple, array.array, np.ndarray)
"""How rclpy holds arrays and sequences: lists, array.array (numeric sequences), numpy arrays
(numeric arrays)."""


def to_dict(msg: Any, truncate_length: int | None = None, no_arr: bool = False,
            no_str: bool = False) -> OrderedDict:
    """Fields of a message as an ordered mapping of plain values, nested messages as mappings.

    As rosidl_runtime_py's ``message_to_ordereddict``, which ``ros2 topic echo`` prints:
    strings and bytes cut after ``truncate_length`` characters with '...', sequences after as
    many items with a last '...', bytes as text of one character a byte; ``no_str`` and
    ``no_arr`` put a placeholder for every string and every array field.
    """
    out: OrderedDict = OrderedDict()
    for field, slot in zip(msg.get_fields_and_field_types(), msg.SLOT_TYPES, strict=True):
        out[field] = _plain(getattr(msg, field), slot, truncate_length, no_arr, no_str)
    return out


def _plain(value: Any, slot: Any, truncate_length: int | None, no_arr: bool,
           no_str: bool) -> Any:
    """One field value for YAML; ``slot`` is its rosidl type (None for a sequence's item)."""
    if isinstance(value, bytes):
        return _cut(''.join(chr(byte) for byte in value), truncate_length)
    if isinstance(value, str):
        return _string_placeholder(value) if no_str else _cut(value, truncate_length)
    if isinstance(value, _SEQUENCE_VALUES):
        if no_arr and slot is not None:
            return _sequence_placeholder(value, slot)
        items = [_plain(v, None, truncate_length, no_arr, no_str)
                 for v in value[:truncate_length]]
        if truncate_length is not None and len(value) > truncate_length:
            items.append('...')
        return items
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, bool | int | float):
        return value
    return to_dict(value, truncate_length, no_arr, no_str)


def _cut(text: Any, truncate_length: int | None) -> Any:
    """A string or bytes cut after ``truncate_length`` items, with '...' when it was longer."""
    if truncate_length is None or len(text) <= truncate_length:
        return text
    return text[:truncate_length] + (b'...' if isinstance(text, bytes) else '...')


def _string_placeholder(value: str) -> str:
    """What ``--no-str`` shows instead of a string (rosidl_runtime_py's text, brackets and all)."""
    return f'<string length: <{len(value)}>>'


def _type_name(element: Any) -> str:
    """The name rosidl_runtime_py gives an array's element type ('double', 'pkg/msg/Type')."""
    if isinstance(element, definition.BasicType):
        return element.typename
    if isinstance(element, definition.AbstractString):
        return 'string'
    if isinstance(element, definition.AbstractWString):
        return 'wstring'
    if isinstance(element, definition.NamedType):
        return element.name
    if isinstance(element, definition.NamespacedType):
        return '/'.join(element.namespaced_name())
    return 'unknown'


def _sequence_placeholder(value: Any, slot: Any) -> str:
    """What ``--no-arr`` shows instead of an array or sequence field."""
    element = _type_name(slot.value_type)
    if isinstance(slot, definition.Array):
        return f'<array type: {element}[{slot.size}]>'
    if isinstance(slot, definition.BoundedSequence):
        return f'<sequence type: {element}[{slot.maximum_size}], length: {len(value)}>'
    return f'<sequence type: {element}, length: {len(value)}>'


class _OrderedDumper(yaml.SafeDumper):
    """Dumps OrderedDicts as plain mappings in their order."""


_OrderedDumper.add_representer(
    OrderedDict, lambda dumper, data: dumper.represent_dict(data.items()))


def to_yaml(msg: Any, truncate_length: int | None = TRUNCATE_LENGTH, no_arr: bool = False,
            no_str: bool = False, flow_style: bool = False) -> str:
    """A message as ``ros2 topic echo`` prints it (without the '---' separator)."""
    return yaml.dump(to_dict(msg, truncate_length, no_arr, no_str), Dumper=_OrderedDumper,
                     default_flow_style=flow_style, width=float('inf'), allow_unicode=True,
                     sort_keys=False)


def to_csv(msg: Any, truncate_length: int | None = TRUNCATE_LENGTH, no_arr: bool = False,
           no_str: bool = False) -> str:
    """A message as ``ros2 topic echo --csv`` prints it: every leaf value, comma-separated.

    As rosidl_runtime_py's ``message_to_csv``: values are Python's ``str`` of them (bytes as
    ``b'..'``), nested messages and sequences flattened in place, and a comma goes before a
    value only when something precedes it that is not empty.
    """
    return _joined(_csv(getattr(msg, field), slot, truncate_length, no_arr, no_str)
                   for field, slot in zip(msg.get_fields_and_field_types(), msg.SLOT_TYPES,
                                          strict=True))


def _csv(value: Any, slot: Any, truncate_length: int | None, no_arr: bool,
         no_str: bool) -> str:
    """One field value for CSV; ``slot`` is its rosidl type (None for a sequence's item)."""
    if isinstance(value, _SEQUENCE_VALUES):
        if no_arr and slot is not None:
            return _sequence_placeholder(value, slot)
        parts = [_csv(v, None, truncate_length, no_arr, no_str) for v in value[:truncate_length]]
        if truncate_length is not None and len(value) > truncate_length:
            parts.append('...')
        return _joined(parts)
    if isinstance(value, bool | bytes | float | int | str | np.number):
        if no_str and isinstance(value, str):
            return _string_placeholder(value)
        return str(_cut(value, truncate_length) if isinstance(value, bytes | str) else value)
    return to_csv(value, truncate_length, no_arr, no_str)


def _joined(parts: Iterable[str]) -> str:
    """Parts joined by commas, a comma only after a non-empty start (message_to_csv's way)."""
    text = ''
    for part in parts:
        if text:
            text += ','
        text += part
    return text


def fill(msg: Any, values: Any, now: Any = None, path: str = '') -> None:
    """Set a message's fields from a mapping, recursively; MessageError names a bad field.

    Values are checked against the field types (rclpy does not check by default), so a wrong
    type or an out-of-range integer never reaches the wire. A ``builtin_interfaces/Time``
    field given as the string 'now' gets ``now`` (a Time).
    """
    if values is None:
        return
    if not isinstance(values, dict):
        raise MessageError(f"Failed to populate field '{path or type(msg).__name__}': "
                           f'expected a mapping, got {values!r}')
    fields = msg.get_fields_and_field_types()
    for name, value in values.items():
        where = f'{path}.{name}' if path else name
        if name not in fields:
            raise MessageError(f"Failed to populate field '{where}': "
                               f"{type(msg).__name__} has no field '{name}'")
        field_type = fields[name]
        if field_type == 'builtin_interfaces/Time' and value == 'now' and now is not None:
            setattr(msg, name, now)
        elif '/' in field_type and _element_type(field_type) is None:
            fill(getattr(msg, name), value, now, where)
        else:
            setattr(msg, name, _coerce(field_type, value, where, now))


def _element_type(field_type: str) -> str | None:
    """The element type of a sequence or array field type, None for a scalar."""
    match = _SEQUENCE.fullmatch(field_type) or _ARRAY.fullmatch(field_type)
    return match.group(1) if match else None


_SEQUENCE = re.compile(r'sequence<([^,>]+)(?:, ?\d+)?>')
_ARRAY = re.compile(r'(.+)\[(\d+)\]')
_INTEGER = re.compile(r'(u?)int(8|16|32|64)')


def _coerce(field_type: str, value: Any, where: str, now: Any) -> Any:
    """A YAML value checked against a field type and converted to what rclpy stores."""
    def bad(why: str) -> MessageError:
        return MessageError(f"Failed to populate field '{where}' with {value!r}: {why}")

    element = _element_type(field_type)
    if element is not None:
        if not isinstance(value, list):
            raise bad(f'expected a list for {field_type}')
        array = _ARRAY.fullmatch(field_type)
        if array and len(value) != int(array.group(2)):
            raise bad(f'expected {array.group(2)} elements')
        if '/' in element:
            cls = import_type(element)
            items = []
            for i, item in enumerate(value):
                items.append(cls())
                fill(items[-1], item, now, f'{where}[{i}]')
            return items
        return [_coerce(element, v, f'{where}[{i}]', now) for i, v in enumerate(value)]
    if field_type in {'double', 'float'}:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise bad(f'expected a number for {field_type}')
        return float(value)
    if field_type == 'boolean':
        if not isinstance(value, bool):
            raise bad('expected true or false')
        return value
    if field_type.startswith(('string', 'wstring')):
        if not isinstance(value, str):
            raise bad('expected a string')
        return value
    match = _INTEGER.fullmatch(field_type)
    if match or field_type in {'octet', 'char', 'byte'}:
        unsigned, bits = (match.group(1) == 'u', int(match.group(2))) if match else (True, 8)
        low, high = (0, 2**bits - 1) if unsigned else (-(2**(bits - 1)), 2**(bits - 1) - 1)
        if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
            raise bad(f'expected an integer in [{low}, {high}] for {field_type}')
        return value
    raise bad(f'unsupported field type {field_type}')


def parse_values(text: str) -> Any:
    """Parse the YAML values argument of ``ros2 topic pub``; MessageError when not YAML."""
    try:
        return yaml.safe_load(text) if text else {}
    except yaml.YAMLError as exc:
        raise MessageError(f'the values are not valid YAML: {exc}') from exc
