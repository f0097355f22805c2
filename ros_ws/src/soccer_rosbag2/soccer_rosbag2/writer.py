"""Writing a rosbag2 MCAP bag: a directory with ``<name>_0.mcap`` and ``metadata.yaml``.

Two kinds of compression, as rosbag2 has them: the MCAP storage's chunk compression (the
``zstd_fast`` storage preset; invisible in metadata.yaml) and rosbag2's per-message compression
(``--compression-mode message``: each message's bytes zstd-compressed, which metadata.yaml
announces so that readers decompress them).

The MCAP file has the ``ros2`` profile, one ``ros2msg`` schema per type, ``cdr`` channels with
``offered_qos_profiles`` and ``topic_type_hash`` metadata, messages stamped with log time
(received) and publish time (sent), and closes with the ``rosbag2`` metadata record. Messages
are kept in chunks; each finished chunk is on disk, so a recording that dies loses at most the
open chunk.
"""

from __future__ import annotations

from pathlib import Path

import zstandard
from mcap.writer import CompressionType, Writer
from rclpy.qos import QoSProfile

from soccer_rosbag2.definitions import message_definition, type_hash
from soccer_rosbag2.metadata import BagInfo, TopicInfo, qos_dict, qos_text

CHUNK_COMPRESSIONS = {'none': CompressionType.NONE, 'zstd': CompressionType.ZSTD}
CHUNK_SIZE = 256 * 1024
"""Bytes at most per chunk; the recorder also closes the open chunk every second (``flush``),
so a killed recording loses at most the last second."""
LIBRARY = 'soccer_bringup rosbag2 writer'


class BagWriter:
    """One bag being written; ``close()`` finishes the MCAP file and writes metadata.yaml."""

    def __init__(self, directory: str | Path, chunk_compression: str = 'none',
                 compress_messages: bool = False, chunk_size: int = CHUNK_SIZE) -> None:
        if chunk_compression not in CHUNK_COMPRESSIONS:
            raise ValueError(f'chunk compression {chunk_compression!r}: one of '
                             f'{", ".join(CHUNK_COMPRESSIONS)}')
        self.directory = Path(directory)
        if self.directory.exists():
            raise FileExistsError(f'bag directory {self.directory} already exists')
        self.directory.mkdir(parents=True)
        self.path = self.directory / f'{self.directory.name}_0.mcap'
        self._stream = open(self.path, 'wb')  # noqa: SIM115 - closed in close()
        self._mcap = Writer(self._stream, chunk_size=chunk_size,
                            compression=CHUNK_COMPRESSIONS[chunk_compression])
        self._compressor = zstandard.ZstdCompressor() if compress_messages else None
        self._mcap.start(profile='ros2', library=LIBRARY)
        self._schemas: dict[str, int] = {}
        self._topics: dict[int, TopicInfo] = {}
        self._sequence = 0
        self.info = BagInfo(files=[self.path.name], topics=[],
                            compression_format='zstd' if compress_messages else '',
                            compression_mode='message' if compress_messages else '')

    def add_topic(self, name: str, type_name: str, offered: list[QoSProfile]) -> int:
        """Register a topic; the channel id to write its messages with."""
        schema = self._schemas.get(type_name)
        if schema is None:
            schema = self._mcap.register_schema(
                name=type_name, encoding='ros2msg',
                data=message_definition(type_name).encode())
            self._schemas[type_name] = schema
        digest = type_hash(type_name)
        channel = self._mcap.register_channel(
            topic=name, message_encoding='cdr', schema_id=schema,
            metadata={'offered_qos_profiles': qos_text(offered), 'topic_type_hash': digest})
        topic = TopicInfo(name, type_name, digest, [qos_dict(q) for q in offered])
        self._topics[channel] = topic
        self.info.topics.append(topic)
        return channel

    def write(self, channel: int, data: bytes, log_time: int, publish_time: int) -> None:
        """One serialized (CDR) message; times in nanoseconds since the epoch."""
        if self._compressor is not None:
            data = self._compressor.compress(data)
        self._mcap.add_message(channel_id=channel, log_time=log_time, data=data,
                               publish_time=publish_time, sequence=self._sequence)
        self._sequence += 1
        self._topics[channel].message_count += 1
        info = self.info
        info.start_ns = log_time if not info.message_count else min(info.start_ns, log_time)
        info.end_ns = max(info.end_ns, log_time)
        info.message_count += 1

    def flush(self) -> None:
        """Close the open chunk and push everything to the operating system.

        A recording killed after this is readable up to here.
        """
        self._mcap.flush()

    def close(self) -> Path:
        """Finish the MCAP file (summary, ``rosbag2`` record) and write metadata.yaml."""
        text = self.info.as_yaml().split('\n', 1)[1]  # without the top-level key
        serialized = '\n'.join(line[2:] for line in text.splitlines())
        self._mcap.add_metadata('rosbag2', {'serialized_metadata': serialized})
        self._mcap.finish()
        self._stream.close()
        return self.info.write(self.directory)
