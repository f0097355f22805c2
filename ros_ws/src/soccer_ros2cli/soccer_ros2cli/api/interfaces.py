"""Installed interfaces (msg, srv, action) by name, and the lines of their definition files.

The names come from the ament index's ``rosidl_interfaces`` resources and the files from
``<prefix>/share/<pkg>/<kind>/``, with rosidl_runtime_py's rules and error messages; a line of a
definition is read with rosidl_adapter's parser, as ``ros2 interface show`` reads it, so that
comments, trailing comments and nested types are told apart exactly as there.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from rosidl_adapter import parser as rosidl

from soccer_ros2cli.api import ament
from soccer_ros2cli.api.errors import CliError

SUFFIXES = {'msg': ('.idl', '.msg'), 'srv': ('.idl', '.srv'), 'action': ('.idl', '.action')}
"""The file endings that make an index entry an interface of each kind (rosidl_runtime_py)."""


def interface_names(kind: str | None = None, packages: list[str] | None = None,
                    ) -> dict[str, list[str]]:
    """Package -> its sorted interface names ('msg/Type'), of one kind or of all.

    Packages with none are left out, names with '_' are hidden (rosidl_runtime_py's
    ``get_*_interfaces``); CliError names an unknown package.
    """
    names = sorted(ament.resources('rosidl_interfaces')) if packages is None else packages
    found: dict[str, list[str]] = {}
    for package in names:
        if ament.package_prefix(package) is None:
            raise CliError(f"Unknown package '{package}'")
        content = ament.resource('rosidl_interfaces', package)
        if content is None:
            continue
        interfaces = {entry.rsplit('.', 1)[0] for entry in content.splitlines()
                      if '_' not in entry and _is_kind(entry, kind)}
        if interfaces:
            found[package] = sorted(interfaces)
    return found


def _is_kind(entry: str, kind: str | None) -> bool:
    """Whether an index entry ('msg/Type.idl') is an interface of ``kind`` (any when None)."""
    kinds = SUFFIXES if kind is None else [kind]
    return any(entry.startswith(f'{k}/') and entry.endswith(SUFFIXES[k]) for k in kinds)


def interface_path(name: str) -> Path:
    """The definition file of 'pkg/kind/Type' (its .msg/.srv/.action, else its .idl).

    CliError with rosidl_runtime_py's ``get_interface_path`` messages when the name is
    malformed, the package unknown or the file missing.
    """
    parts = name.split('/')
    if len(parts) < 2:
        raise CliError(f"Invalid name '{name}'. Expected at least two parts separated by '/'")
    if not all(parts):
        raise CliError(f"Invalid name '{name}'. Must not contain empty parts")
    if '..' in parts:
        raise CliError(f"Invalid name '{name}'. Must not contain '..'")
    prefix = ament.package_prefix(parts[0])
    if prefix is None:
        raise CliError(f"Unknown package '{parts[0]}'")
    path = prefix / 'share' / name
    if '.' not in parts[-1]:
        with_kind = path.with_name(f'{path.name}.{parts[-2]}')
        if with_kind.exists():
            return with_kind
        path = path.with_name(f'{path.name}.idl')
    if not path.exists():
        raise CliError(f"Could not find the interface '{path}'")
    return path


@dataclass(frozen=True)
class DefinitionLine:
    """One line of an interface definition, read alone as ros2interface reads it."""

    text: str
    """The line without its trailing white space."""
    comment: bool
    """A comment line of its own (starting with '#' and saying something)."""
    trailing_comment: str | None
    """The comment after a field or constant, as the parser keeps it."""
    nested_type: str | None
    """The 'pkg/msg/Type' of a field of a message type, whose definition ``show`` expands."""

    @classmethod
    def parse(cls, package: str, interface: str, text: str) -> DefinitionLine:
        """Classify ``text``, a line of ``package``'s ``interface``; CliError when invalid."""
        if text == rosidl.SERVICE_REQUEST_RESPONSE_SEPARATOR:
            return cls(text, False, None, None)
        try:
            spec = rosidl.parse_message_string(package, interface, text)
        except (rosidl.InvalidSpecification, rosidl.InvalidValue) as exc:
            raise CliError(f"Invalid line '{text}' in {package}/{interface}: {exc}") from exc
        element = (spec.fields or spec.constants or [None])[0]
        trailing = element.annotations.get('comment') if element is not None else None
        nested = None
        if spec.fields and '/' in str(spec.fields[0].type):
            nested = str(spec.fields[0].type).split('[', 1)[0].replace('/', '/msg/')
        return cls(text, bool(spec.annotations['comment']), trailing[0] if trailing else None,
                   nested)

    def without_comment(self) -> str:
        """The line with its trailing comment cut off where ros2interface cuts it."""
        if self.trailing_comment is None:
            return self.text
        return self.text[:self.text.find(self.trailing_comment) - 1].strip()
