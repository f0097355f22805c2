"""metadata.yaml of a rosbag2 bag (``rosbag2_bagfile_information``).

Written as version 9, as Jazzy writes it; read back from version 1 on. Version 9 stores each
topic's offered QoS profiles as a list of mappings with policy names ('reliable', 'volatile',
...); older versions as one YAML string with the rmw enum numbers. Read profiles are always
given in the version 9 form. The same text is the MCAP channel's ``offered_qos_profiles``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import yaml
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from soccer_rosbag2.atomic import write_atomically

VERSION = 9
ROS_DISTRO = 'jazzy'
_INFINITE = {'sec': 9223372036, 'nsec': 854775807}
"""rmw's infinite duration, as rosbag2 writes it."""


def _duration(value: object) -> dict[str, int]:
    ns = getattr(value, 'nanoseconds', 0)
    if ns <= 0 or ns >= 9223372036854775807:
        return dict(_INFINITE)
    return {'sec': ns // 1_000_000_000, 'nsec': ns % 1_000_000_000}


def _name(policy: object) -> str:
    name = getattr(policy, 'name', str(policy)).lower()
    return {'rmw_default': 'system_default'}.get(name, name)


def qos_dict(qos: QoSProfile) -> dict:
    """One QoS profile as rosbag2 v9 writes it."""
    return {
        'history': _name(qos.history), 'depth': int(qos.depth),
        'reliability': _name(qos.reliability), 'durability': _name(qos.durability),
        'deadline': _duration(qos.deadline), 'lifespan': _duration(qos.lifespan),
        'liveliness': _name(qos.liveliness),
        'liveliness_lease_duration': _duration(qos.liveliness_lease_duration),
        'avoid_ros_namespace_conventions': bool(qos.avoid_ros_namespace_conventions),
    }


def qos_text(profiles: list[QoSProfile]) -> str:
    """Offered QoS profiles as the YAML text of an MCAP channel's metadata."""
    return yaml.safe_dump([qos_dict(q) for q in profiles], sort_keys=False).rstrip('\n')


# rmw's enum numbers, as metadata before version 9 writes them.
_POLICY_NAMES = {
    'history': ('system_default', 'keep_last', 'keep_all', 'unknown'),
    'reliability': ('system_default', 'reliable', 'best_effort', 'unknown', 'best_available'),
    'durability': ('system_default', 'transient_local', 'volatile', 'unknown', 'best_available'),
    'liveliness': ('system_default', 'automatic', 'manual_by_node', 'manual_by_topic', 'unknown',
                   'best_available'),
}


class MetadataError(ValueError):
    """A metadata.yaml (or MCAP ``rosbag2`` record) that cannot be understood."""


_KINDS = {int: 'an integer', dict: 'a mapping', list: 'a list', str: 'a string'}
"""How errors name the YAML kinds a metadata.yaml's entries must have."""


def parse_qos(value: object, where: str) -> list[dict]:
    """Offered QoS profiles of any metadata version, as version 9 mappings."""
    if value in (None, ''):
        return []
    if isinstance(value, str):
        try:
            value = yaml.safe_load(value)
        except yaml.YAMLError as exc:
            raise MetadataError(f'{where}: offered_qos_profiles is not YAML: {exc}') from None
    if not isinstance(value, list) or not all(isinstance(p, dict) for p in value):
        raise MetadataError(f'{where}: offered_qos_profiles is not a list of profiles')
    profiles = []
    for profile in value:
        converted = dict(profile)
        for policy, names in _POLICY_NAMES.items():
            number = converted.get(policy)
            if isinstance(number, int) and not isinstance(number, bool):
                converted[policy] = names[number] if 0 <= number < len(names) else 'unknown'
        profiles.append(converted)
    return profiles


def qos_profile(profiles: list[dict], depth: int) -> QoSProfile:
    """A QoS for republishing a topic like its recorded publishers offered it."""
    first = profiles[0] if profiles else {}
    reliable = first.get('reliability', 'reliable') != 'best_effort'
    transient = first.get('durability', 'volatile') == 'transient_local'
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=depth,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=(DurabilityPolicy.TRANSIENT_LOCAL if transient
                    else DurabilityPolicy.VOLATILE))


@dataclass
class TopicInfo:
    """One recorded topic."""

    name: str
    type: str
    """'pkg/msg/Type'."""
    type_hash: str = ''
    offered_qos: list[dict] = field(default_factory=list)
    message_count: int = 0
    serialization_format: str = 'cdr'


@dataclass
class FileInfo:
    """One storage file of a bag, as metadata.yaml's ``files`` lists it."""

    path: str
    start_ns: int
    duration_ns: int
    message_count: int


@dataclass
class BagInfo:
    """Everything metadata.yaml says about a bag."""

    files: list[str]
    topics: list[TopicInfo]
    start_ns: int = 0
    end_ns: int = 0
    message_count: int = 0
    compression_format: str = ''
    compression_mode: str = ''
    storage_identifier: str = 'mcap'
    ros_distro: str = ROS_DISTRO
    version: int = VERSION
    file_details: list[FileInfo] = field(default_factory=list)
    """Each file's own times and count (``files``); empty until known."""
    custom_data: dict[str, str] = field(default_factory=dict)
    """Free key-value pairs (``ros2 bag record --custom-data``)."""

    @property
    def duration_ns(self) -> int:
        """End minus start, never negative."""
        return max(0, self.end_ns - self.start_ns)

    def as_dict(self) -> dict:
        """The mapping under metadata.yaml's top-level key (also the MCAP ``rosbag2`` record)."""
        duration = self.duration_ns
        return {
            'version': VERSION,
            'storage_identifier': self.storage_identifier,
            'duration': {'nanoseconds': duration},
            'starting_time': {'nanoseconds_since_epoch': self.start_ns},
            'message_count': self.message_count,
            'topics_with_message_count': [
                {'topic_metadata': {'name': t.name, 'type': t.type,
                                    'serialization_format': t.serialization_format,
                                    'offered_qos_profiles': t.offered_qos,
                                    'type_description_hash': t.type_hash},
                 'message_count': t.message_count}
                for t in self.topics],
            'compression_format': self.compression_format,
            'compression_mode': self.compression_mode,
            'relative_file_paths': list(self.files),
            'files': [{'path': f.path,
                       'starting_time': {'nanoseconds_since_epoch': f.start_ns},
                       'duration': {'nanoseconds': f.duration_ns},
                       'message_count': f.message_count} for f in self.file_details],
            'custom_data': dict(self.custom_data) or None,
            'ros_distro': self.ros_distro,
        }

    def as_yaml(self) -> str:
        """The metadata.yaml text."""
        return yaml.safe_dump({'rosbag2_bagfile_information': self.as_dict()}, sort_keys=False)

    def write(self, directory: Path) -> Path:
        """Write metadata.yaml into the bag directory atomically (a temporary file, renamed).

        A reader, or a kill half-way, never sees a half-written metadata.yaml.
        """
        text = self.as_yaml().encode()
        return write_atomically(Path(directory) / 'metadata.yaml', lambda out: out.write(text))


def _section(data: object, key: str, kind: type, where: str) -> object:
    value = data.get(key) if isinstance(data, dict) else None
    if not isinstance(value, kind) or (kind is int and isinstance(value, bool)):
        raise MetadataError(f'{where}: {key} is missing or not {_KINDS[kind]}')
    return value


def _count(data: dict, key: str, default: int, where: str) -> int:
    """A message count: a non-negative integer, ``default`` when absent."""
    value = data.get(key, default)
    if not isinstance(value, int) or isinstance(value, bool) or value < 0:
        raise MetadataError(f'{where}: {key} {value!r} is not a message count')
    return value


def _files(data: dict, where: str) -> list[str]:
    """The bag's file names: ``relative_file_paths``, or the paths of ``files``."""
    files = data.get('relative_file_paths')
    if files is None:
        entries = data.get('files')
        files = ([e.get('path') if isinstance(e, dict) else None for e in entries]
                 if isinstance(entries, list) else None)
    if not isinstance(files, list) or not files or not all(isinstance(f, str) for f in files):
        raise MetadataError(f'{where}: relative_file_paths names no files')
    return files


def _nanoseconds(entry: dict, key: str, inner: str, where: str) -> int:
    """``entry[key][inner]``: a non-negative integer of nanoseconds."""
    section = entry.get(key, {})
    value = section.get(inner, 0) if isinstance(section, dict) else section
    if not isinstance(value, int) or isinstance(value, bool) or value < 0:
        raise MetadataError(f'{where}: {key} {value!r} is not a time in nanoseconds')
    return value


def _file_details(data: dict, where: str) -> list[FileInfo]:
    """The per-file entries of ``files`` (version 5 on); none in older metadata."""
    entries = data.get('files') or []
    if not isinstance(entries, list):
        raise MetadataError(f'{where}: files is not a list')
    details = []
    for i, entry in enumerate(entries):
        place = f'{where}: files[{i}]'
        path = _section(entry, 'path', str, place)
        details.append(FileInfo(
            path, _nanoseconds(entry, 'starting_time', 'nanoseconds_since_epoch', place),
            _nanoseconds(entry, 'duration', 'nanoseconds', place),
            _count(entry, 'message_count', 0, place)))
    return details


def _custom_data(data: dict, where: str) -> dict[str, str]:
    """``custom_data`` (version 6 on): a mapping of strings, or nothing."""
    value = data.get('custom_data') or {}
    if not isinstance(value, dict):
        raise MetadataError(f'{where}: custom_data is not a mapping')
    return {str(k): str(v) for k, v in value.items()}


def _yaml_problem(exc: yaml.YAMLError, text: str) -> str:
    """What the YAML parser found wrong, and on which line."""
    mark = getattr(exc, 'problem_mark', None)
    if mark is not None:
        context = f'{exc.context}, ' if getattr(exc, 'context', None) else ''
        return f'line {mark.line + 1}, column {mark.column + 1}: {context}{exc.problem}'
    if isinstance(exc, yaml.reader.ReaderError):
        line = text.count('\n', 0, exc.position) + 1
        return f'line {line}: {exc.reason} (character {exc.character!r})'
    return str(exc)


def read_metadata(path: Path) -> BagInfo:
    """A bag's metadata.yaml as a BagInfo; a MetadataError says which file, what and where."""
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise MetadataError(f'{path}: cannot be read: {exc.strerror}') from None
    try:
        text = raw.decode('utf-8')
    except UnicodeDecodeError as exc:
        line = raw.count(b'\n', 0, exc.start) + 1
        raise MetadataError(f'{path}: not UTF-8 text, so not a metadata.yaml (byte '
                            f'0x{raw[exc.start]:02x} at offset {exc.start}, line {line})'
                            ) from None
    return parse_metadata(text, str(path))


def parse_metadata(text: str, where: str) -> BagInfo:
    """A metadata.yaml text (any version; with or without the top-level key) as a BagInfo."""
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise MetadataError(f'{where}: not YAML: {_yaml_problem(exc, text)}') from None
    if isinstance(data, dict) and 'rosbag2_bagfile_information' in data:
        data = data['rosbag2_bagfile_information']
    if not isinstance(data, dict):
        kind = 'empty' if data is None else f'a {type(data).__name__}'
        raise MetadataError(f'{where}: not a rosbag2 metadata.yaml: the document is {kind}, '
                            "not a mapping of the bag's information")
    version = _section(data, 'version', int, where)
    start = _section(_section(data, 'starting_time', dict, where),
                     'nanoseconds_since_epoch', int, where)
    duration = _section(_section(data, 'duration', dict, where), 'nanoseconds', int, where)
    topics = []
    for i, entry in enumerate(_section(data, 'topics_with_message_count', list, where)):
        meta = _section(entry, 'topic_metadata', dict, f'{where}: topic {i}')
        name = _section(meta, 'name', str, f'{where}: topic {i}')
        topics.append(TopicInfo(
            name=name, type=_section(meta, 'type', str, f'{where}: {name}'),
            type_hash=str(meta.get('type_description_hash', '') or ''),
            offered_qos=parse_qos(meta.get('offered_qos_profiles'), f'{where}: {name}'),
            message_count=_count(entry, 'message_count', 0, f'{where}: {name}'),
            serialization_format=str(meta.get('serialization_format', 'cdr'))))
    return BagInfo(
        files=_files(data, where), topics=topics, start_ns=start, end_ns=start + duration,
        message_count=_count(data, 'message_count', sum(t.message_count for t in topics), where),
        compression_format=str(data.get('compression_format', '') or ''),
        compression_mode=str(data.get('compression_mode', '') or ''),
        storage_identifier=str(data.get('storage_identifier', '')),
        ros_distro=str(data.get('ros_distro', '') or ''), version=version,
        file_details=_file_details(data, where), custom_data=_custom_data(data, where))
