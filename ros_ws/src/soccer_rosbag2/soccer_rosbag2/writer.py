"""Writing a rosbag2 MCAP bag: a directory with ``<name>_0.mcap`` and ``metadata.yaml``.

Two kinds of compression, as rosbag2 has them: the MCAP storage's chunk compression (the
``zstd_fast`` storage preset; invisible in metadata.yaml) and rosbag2's per-message compression
(``--compression-mode message --compression-format zstd``: each message's bytes
zstd-compressed, which metadata.yaml announces as mode ``MESSAGE``, the way Jazzy's
``rosbag2_compression`` writes it, so that readers decompress them).

The MCAP file has the ``ros2`` profile, one ``ros2msg`` schema per type, ``cdr`` channels with
``offered_qos_profiles`` and ``topic_type_hash`` metadata, messages stamped with log time
(received) and publish time (sent), and a ``rosbag2`` metadata record at the start and at the
end, as Jazzy's MCAP storage writes one when the bag opens and when it closes: a recording that
dies still says which distribution wrote it. A topic is registered (schema and channel) when it
is subscribed, so a topic that never got a message is still in the bag, with a count of 0.
Messages are kept in chunks; each finished chunk is on disk, so a recording that dies loses at
most the open chunk.
"""

from __future__ import annotations

from pathlib import Path
from typing import BinaryIO

import yaml
import zstandard
from mcap.writer import CompressionType, Writer
from rclpy.qos import QoSProfile

from soccer_rosbag2.definitions import message_definition, type_hash
from soccer_rosbag2.metadata import BagInfo, FileInfo, TopicInfo, qos_dict, qos_text

CHUNK_COMPRESSIONS = {'none': CompressionType.NONE, 'zstd': CompressionType.ZSTD,
                      'lz4': CompressionType.LZ4}
"""MCAP chunk compressions by name (a chunk record names none as '')."""
CHUNK_SIZE = 256 * 1024
"""Bytes at most per chunk; the recorder also closes the open chunk every second (``flush``),
so a killed recording loses at most the last second."""
LIBRARY = 'soccer_bringup rosbag2 writer'
PROFILE = 'ros2'
"""The MCAP profile of rosbag2 files (readers such as rosbags insist on it)."""
METADATA_RECORD = 'rosbag2'
"""Name of the MCAP metadata record holding the bag's metadata, and its one key."""
METADATA_KEY = 'serialized_metadata'
QOS_KEY = 'offered_qos_profiles'
TYPE_HASH_KEY = 'topic_type_hash'
"""Keys of an MCAP channel's metadata: its publishers' QoS profiles (YAML), its type hash."""
MESSAGE_COMPRESSION = ('MESSAGE', 'zstd')
"""metadata.yaml's compression mode and format of per-message compressed bags (Jazzy's spelling:
``rosbag2_compression::compression_mode_to_string``)."""


def compression_type(name: str) -> CompressionType:
    """The MCAP chunk compression called ``name``; ValueError when there is none of that name."""
    if name not in CHUNK_COMPRESSIONS:
        raise ValueError(f'chunk compression {name!r}: one of {", ".join(CHUNK_COMPRESSIONS)}')
    return CHUNK_COMPRESSIONS[name]


def start_mcap(stream: BinaryIO, compression: CompressionType,
               chunk_size: int = CHUNK_SIZE) -> Writer:
    """An MCAP writer on ``stream``, started with rosbag2's profile: chunked, indexed, CRCs."""
    mcap = Writer(stream, chunk_size=chunk_size, compression=compression)
    mcap.start(profile=PROFILE, library=LIBRARY)
    return mcap


def add_metadata_record(mcap: Writer, info: BagInfo) -> None:
    """The ``rosbag2`` metadata record: the bag's metadata as metadata.yaml has it, unwrapped."""
    mcap.add_metadata(METADATA_RECORD,
                      {METADATA_KEY: yaml.safe_dump(info.as_dict(), sort_keys=False)})


class BagWriter:
    """One bag being written; ``close()`` finishes the MCAP file and writes metadata.yaml."""

    def __init__(self, directory: str | Path, chunk_compression: str = 'none',
                 compress_messages: bool = False, chunk_size: int = CHUNK_SIZE,
                 custom_data: dict[str, str] | None = None) -> None:
        compression = compression_type(chunk_compression)
        self.directory = Path(directory)
        if self.directory.exists():
            raise FileExistsError(f'bag directory {self.directory} already exists')
        self.directory.mkdir(parents=True)
        self.path = self.directory / f'{self.directory.name}_0.mcap'
        self._stream = open(self.path, 'wb')  # noqa: SIM115 - closed in close()
        self._mcap = start_mcap(self._stream, compression, chunk_size)
        self._compressor = zstandard.ZstdCompressor() if compress_messages else None
        mode, kind = MESSAGE_COMPRESSION if compress_messages else ('', '')
        self._schemas: dict[str, int] = {}
        self._topics: dict[int, TopicInfo] = {}
        self._sequence = 0
        self.info = BagInfo(files=[self.path.name], topics=[], compression_format=kind,
                            compression_mode=mode, custom_data=dict(custom_data or {}))
        add_metadata_record(self._mcap, self.info)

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
            metadata={QOS_KEY: qos_text(offered), TYPE_HASH_KEY: digest})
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
        info = self.info
        info.file_details = [FileInfo(self.path.name, info.start_ns, info.duration_ns,
                                      info.message_count)]
        add_metadata_record(self._mcap, info)
        self._mcap.finish()
        self._stream.close()
        return info.write(self.directory)
