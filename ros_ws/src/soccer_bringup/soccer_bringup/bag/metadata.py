"""metadata.yaml of a rosbag2 bag (``rosbag2_bagfile_information``, version 9, as Jazzy writes).

Version 9 stores each topic's offered QoS profiles as a list of mappings with policy names
('reliable', 'volatile', ...); the same text is the MCAP channel's ``offered_qos_profiles``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import yaml
from rclpy.qos import QoSProfile

from worldmodel_node.atomic import atomic_path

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


@dataclass
class TopicInfo:
    """One recorded topic."""

    name: str
    type: str
    """'pkg/msg/Type'."""
    type_hash: str
    offered_qos: list[dict] = field(default_factory=list)
    message_count: int = 0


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

    def as_yaml(self) -> str:
        """The metadata.yaml text."""
        duration = max(0, self.end_ns - self.start_ns)
        info = {
            'version': VERSION,
            'storage_identifier': 'mcap',
            'duration': {'nanoseconds': duration},
            'starting_time': {'nanoseconds_since_epoch': self.start_ns},
            'message_count': self.message_count,
            'topics_with_message_count': [
                {'topic_metadata': {'name': t.name, 'type': t.type,
                                    'serialization_format': 'cdr',
                                    'offered_qos_profiles': t.offered_qos,
                                    'type_description_hash': t.type_hash},
                 'message_count': t.message_count}
                for t in self.topics],
            'compression_format': self.compression_format,
            'compression_mode': self.compression_mode,
            'relative_file_paths': list(self.files),
            'files': [{'path': f, 'starting_time': {'nanoseconds_since_epoch': self.start_ns},
                       'duration': {'nanoseconds': duration},
                       'message_count': self.message_count} for f in self.files],
            'custom_data': None,
            'ros_distro': ROS_DISTRO,
        }
        return yaml.safe_dump({'rosbag2_bagfile_information': info}, sort_keys=False)

    def write(self, directory: Path) -> Path:
        """Write metadata.yaml into the bag directory atomically."""
        target = Path(directory) / 'metadata.yaml'
        with atomic_path(target) as tmp:
            tmp.write_text(self.as_yaml())
        return target
