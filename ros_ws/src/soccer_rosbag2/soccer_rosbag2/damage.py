"""Damaged MCAP files: finding the damage cheaply, and reading what is left of them.

A file is intact when it ends with its footer and the MCAP magic, the footer's summary section
matches its CRC, and every chunk the summary indexes is where the index says and decompresses
to its CRC. ``check_file`` proves that by reading the summary and each chunk once (decompression
and CRC in C, no work per message), so an intact file is never scanned message by message.

Anything else is damage, and ``salvage`` reads the file's records in file order past it: a chunk
that fails its CRC or does not decompress is skipped whole (its bytes cannot be trusted), counted
by the message index records that follow it; where no record can be framed, the scan goes on at
the next chunk the summary indexes, or ends when there is no usable summary; a file cut off in
a chunk gives the complete records of the part that is there. What was read and what went wrong
is kept in the file's ``Damage``; the scan also keeps every schema, channel (with messages or
not) and metadata record it read, which is what ``reindex`` needs to write the file anew.

This is hand-written, not done with rosbags or the mcap library: both read a file by its summary
or from its start to its footer, and stop at the first record that is cut off or does not match
its CRC, where this goes on past the damage.
"""

from __future__ import annotations

import io
import struct
import zlib
from collections import Counter
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import BinaryIO

import zstandard
from mcap.data_stream import ReadDataStream
from mcap.exceptions import McapError
from mcap.opcode import Opcode
from mcap.reader import make_reader
from mcap.records import Channel, Chunk, ChunkIndex, Message, MessageIndex, Metadata, Schema
from mcap.summary import Summary

try:  # optional, as for the mcap library: only lz4 chunks need it
    import lz4.frame as lz4_frame
except ImportError:
    lz4_frame = None

MCAP_MAGIC = b'\x89MCAP0\r\n'
"""The first (and last) eight bytes of every MCAP file."""
RECORD_HEADER = struct.Struct('<BQ')
"""Every record's opcode and content length."""
FOOTER_CONTENT = struct.Struct('<QQI')
"""The footer's summary start, summary offset start and summary CRC."""
FOOTER_END = RECORD_HEADER.size + FOOTER_CONTENT.size + len(MCAP_MAGIC)
"""Bytes from the start of the footer record to the end of an intact file."""
SUMMARY_CRC_END = 4 + len(MCAP_MAGIC)
"""Bytes at the end of the file that the summary CRC does not cover: itself and the magic."""
KNOWN_OPCODES = frozenset(Opcode) | frozenset(range(0x80, 0x100))
"""The spec's opcodes and those it leaves to applications; anything else is not a record."""
TAKEN = frozenset((Opcode.SCHEMA, Opcode.CHANNEL, Opcode.MESSAGE, Opcode.METADATA))
"""The records a scan reads (besides chunks and, after a skipped chunk, message indexes)."""
READ_ERRORS = (McapError, EOFError, ValueError, OSError, struct.error, RuntimeError,
               zstandard.ZstdError)
"""What the mcap library, zstd and lz4 raise on bytes that are not what they should be."""

FoundMessage = tuple[Schema | None, Channel, Message]
"""A message with its channel and schema, as the mcap library's readers give them."""


@dataclass
class Damage:
    """What is wrong with one MCAP file, and how many of its messages were read."""

    file: Path
    problems: dict[object, str] = field(default_factory=dict)
    """What went wrong, keyed by where (a later, fuller account replaces an earlier one)."""
    promised: int | None = None
    """Messages its summary (or the bag's metadata.yaml) says it holds; None when unknown."""
    recovered: int = 0
    """Messages read from it in the last pass over it."""

    def note(self, problem: str, key: object = None) -> None:
        """Keep one problem, once."""
        self.problems[problem if key is None else key] = problem

    def describe(self) -> str:
        """'<file>: <problems>; recovered 212 of 404 messages (192 lost)'."""
        if self.promised is None:
            counts = (f'recovered {self.recovered} messages (how many were lost is unknown: '
                      'neither a summary nor metadata.yaml says)')
        else:
            counts = (f'recovered {self.recovered} of {self.promised} messages '
                      f'({max(0, self.promised - self.recovered)} lost)')
        return f'{self.file}: {"; ".join(self.problems.values())}; {counts}'


@dataclass
class FileCheck:
    """What a cheap look at one file found."""

    summary: Summary | None
    """Its summary section, when that is intact (its chunks may still be damaged)."""
    damage: Damage
    cut: bool = False
    """True when the file ends early (no footer): its last record may be incomplete."""

    @property
    def intact(self) -> bool:
        """Intact, with a summary to read it by."""
        return self.summary is not None and not self.damage.problems


class ChunkError(ValueError):
    """A chunk whose bytes cannot be trusted, with where and why."""


def check_file(file: Path, stream: BinaryIO) -> FileCheck:
    """Check an MCAP file's end, summary and chunks without reading message by message."""
    damage = Damage(file)
    size = stream.seek(0, io.SEEK_END)
    cut = _is_cut(stream, size)
    if cut:
        damage.note(f'the file ends early, at byte {size}, without its footer', 'end')
    summary = None if cut else _summary(stream, size, damage)
    if summary is not None:
        damage.promised = summary.statistics.message_count if summary.statistics else None
        for index in summary.chunk_indexes:
            try:
                _chunk_data(_indexed_chunk(stream, index), index.chunk_start_offset)
            except ChunkError as exc:
                damage.note(str(exc), ('chunk', index.chunk_start_offset))
    return FileCheck(summary, damage, cut)


def _is_cut(stream: BinaryIO, size: int) -> bool:
    """Whether the file ends early: too short for a footer, or not ending with the magic."""
    stream.seek(max(0, size - len(MCAP_MAGIC)))
    return size < len(MCAP_MAGIC) + FOOTER_END or stream.read() != MCAP_MAGIC


def _summary(stream: BinaryIO, size: int, damage: Damage) -> Summary | None:
    """The summary section of a file that ends with the magic, when it is intact."""
    stream.seek(size - FOOTER_END)
    footer = stream.read(RECORD_HEADER.size + FOOTER_CONTENT.size)
    if RECORD_HEADER.unpack_from(footer) != (Opcode.FOOTER, FOOTER_CONTENT.size):
        damage.note('its footer is damaged', 'end')
        return None
    start, _, crc = FOOTER_CONTENT.unpack_from(footer, RECORD_HEADER.size)
    if start == 0:
        return None  # written without a summary: valid, read sequentially
    if not len(MCAP_MAGIC) <= start <= size - FOOTER_END:
        damage.note(f'its footer points at byte {start}, outside the file', 'summary')
        return None
    stream.seek(start)
    if crc and zlib.crc32(stream.read(size - SUMMARY_CRC_END - start)) != crc:
        damage.note('its summary section fails its CRC check', 'summary')
        return None
    try:
        stream.seek(0)
        return make_reader(stream).get_summary()
    except READ_ERRORS as exc:
        damage.note(f'its summary section cannot be read ({exc})', 'summary')
        return None


def _indexed_chunk(stream: BinaryIO, index: ChunkIndex) -> Chunk:
    """The chunk a chunk index points at."""
    offset = index.chunk_start_offset
    stream.seek(offset)
    raw = stream.read(index.chunk_length)
    if (len(raw) != index.chunk_length or len(raw) < RECORD_HEADER.size
            or RECORD_HEADER.unpack_from(raw) != (Opcode.CHUNK, len(raw) - RECORD_HEADER.size)):
        raise ChunkError(f'the record at byte {offset} is not the chunk its summary indexes '
                         'there')
    return _parse_chunk(raw[RECORD_HEADER.size:], offset)


def _parse_chunk(content: bytes, offset: int) -> Chunk:
    """A chunk record's content; its data may be shorter than announced when the file is cut."""
    try:
        return Chunk.read(ReadDataStream(io.BytesIO(content)))
    except READ_ERRORS:
        raise ChunkError(f'the chunk at byte {offset} cannot be read') from None


def _chunk_data(chunk: Chunk, offset: int) -> bytes:
    """A complete chunk's records, decompressed and checked against its size and CRC."""
    try:
        if chunk.compression == 'zstd':
            data = zstandard.ZstdDecompressor().decompress(
                chunk.data, max_output_size=chunk.uncompressed_size)
        elif chunk.compression == 'lz4' and lz4_frame is not None:
            data = lz4_frame.decompress(chunk.data)
        elif chunk.compression == '':
            data = chunk.data
        else:
            raise ChunkError(f'the chunk at byte {offset} has a compression this reader '
                             f'cannot undo ({chunk.compression!r})')
    except READ_ERRORS as exc:
        if isinstance(exc, ChunkError):
            raise
        raise ChunkError(f'the chunk at byte {offset} does not decompress ({exc})') from None
    if len(data) != chunk.uncompressed_size or (
            chunk.uncompressed_crc and zlib.crc32(data) != chunk.uncompressed_crc):
        raise ChunkError(f'the chunk at byte {offset} fails its CRC check')
    return data


def _partial_data(chunk: Chunk) -> bytes:
    """As much of a cut-off chunk's records as its compression lets be decompressed."""
    try:
        if chunk.compression == 'zstd':
            return zstandard.ZstdDecompressor().decompressobj().decompress(chunk.data)
        if chunk.compression == 'lz4' and lz4_frame is not None:
            return lz4_frame.LZ4FrameDecompressor().decompress(chunk.data)
    except READ_ERRORS:
        return b''
    return chunk.data if chunk.compression == '' else b''


def _records(data: bytes) -> Iterator[tuple[int, bytes]]:
    """(opcode, content) of each complete record in a chunk's records; stops at a cut one."""
    pos = 0
    while pos + RECORD_HEADER.size <= len(data):
        opcode, length = RECORD_HEADER.unpack_from(data, pos)
        end = pos + RECORD_HEADER.size + length
        if end > len(data):
            return
        yield opcode, data[pos + RECORD_HEADER.size:end]
        pos = end


def _parse(opcode: int, content: bytes) -> Schema | Channel | Message | MessageIndex | Metadata:
    """A schema, channel, message, message index or metadata record."""
    stream = ReadDataStream(io.BytesIO(content))
    if opcode == Opcode.MESSAGE:
        return Message.read(stream, len(content))
    return {Opcode.SCHEMA: Schema, Opcode.CHANNEL: Channel, Opcode.METADATA: Metadata,
            Opcode.MESSAGE_INDEX: MessageIndex}[opcode].read(stream)


def salvage(stream: BinaryIO, found: FileCheck) -> Iterator[FoundMessage]:
    """Every message that can be read from a damaged (or summary-less) file, in file order.

    Its ``Damage`` is updated as the scan goes: the messages read, and what was lost where.
    """
    yield from Scan(stream, found).messages()


class Scan:
    """One pass over a file's records, from the start, around its damage."""

    def __init__(self, stream: BinaryIO, found: FileCheck) -> None:
        self.stream, self.damage, self.cut = stream, found.damage, found.cut
        self.size = stream.seek(0, io.SEEK_END)
        summary = found.summary
        self.schemas = dict(summary.schemas) if summary else {}
        self.channels = dict(summary.channels) if summary else {}
        self.indexed = {i.chunk_start_offset: i.chunk_length
                        for i in summary.chunk_indexes} if summary else {}
        """Where chunks start and how long they are, by the summary (whose CRC holds): read by
        that even when a chunk's own record header is damaged, and where to go on after a record
        that cannot be read."""
        self.skipped: dict[int, tuple[str, int]] = {}
        """Offset of each skipped chunk: why, and how many messages its message index lists."""
        self.last_skipped: int | None = None
        self.orphans: Counter[int] = Counter()
        """Messages per channel id whose channel (or schema) record could not be read."""
        self.metadata: list[Metadata] = []
        """The metadata records read, in file order."""
        self.compression = ''
        """The compression of the first chunk read ('' for none)."""
        self.damage.recovered = 0

    def messages(self) -> Iterator[FoundMessage]:
        """Walk the file's records; note what was lost at the end."""
        pos: int | None = len(MCAP_MAGIC)
        while pos is not None:
            pos, found = self._step(pos)
            self.damage.recovered += len(found)
            yield from found
        self._note_losses()

    def _step(self, pos: int) -> tuple[int | None, list[FoundMessage]]:
        """The record at ``pos``: where the next one starts (None: the end), and its messages."""
        self.stream.seek(pos)
        head = self.stream.read(RECORD_HEADER.size)
        if len(head) < RECORD_HEADER.size:
            return None, []
        opcode, length = RECORD_HEADER.unpack(head)
        if pos in self.indexed:
            opcode, length = Opcode.CHUNK, self.indexed[pos] - RECORD_HEADER.size
        end = pos + RECORD_HEADER.size + length
        if opcode not in KNOWN_OPCODES or (end > self.size and not self.cut):
            return self._resync(pos), []
        if end > self.size:  # the record the file is cut off in
            return None, self._cut_chunk(pos, self.stream.read()) if opcode == Opcode.CHUNK \
                else []
        if opcode in (Opcode.DATA_END, Opcode.FOOTER):
            return None, []
        content = self.stream.read(length)
        if opcode == Opcode.CHUNK:
            return end, self._chunk(pos, content)
        self._count_skipped(opcode, content)
        return end, self._take(opcode, content, f'at byte {pos}')

    def _resync(self, pos: int) -> int | None:
        """Where to go on after an unreadable record: the next indexed chunk, if any."""
        following = min((offset for offset in self.indexed if offset > pos), default=None)
        if following is None:
            self.damage.note(f'no record can be read at byte {pos}: the {self.size - pos} bytes '
                             'from there on are lost', ('record', pos))
        else:
            self.damage.note(f'no record can be read at byte {pos}: went on at the next '
                             f'chunk, at byte {following}', ('record', pos))
        return following

    def _chunk(self, pos: int, content: bytes) -> list[FoundMessage]:
        """A complete chunk's messages, or none when its bytes cannot be trusted."""
        self.last_skipped = None
        try:
            chunk = _parse_chunk(content, pos)
            self.compression = self.compression or chunk.compression
            data = _chunk_data(chunk, pos)
        except ChunkError as exc:
            self.skipped[pos] = (str(exc), 0)
            self.last_skipped = pos
            return []
        return self._take_all(data, pos)

    def _cut_chunk(self, pos: int, content: bytes) -> list[FoundMessage]:
        """The complete records of a chunk the file ends in."""
        try:
            data = _partial_data(_parse_chunk(content, pos))
        except ChunkError:
            data = b''
        found = self._take_all(data, pos)
        self.damage.note(f'it is cut off in the chunk at byte {pos}, of which {len(found)} '
                         'messages could be read', ('cut', pos))
        return found

    def _take_all(self, data: bytes, pos: int) -> list[FoundMessage]:
        """The messages among the records of the chunk at ``pos``."""
        found = []
        for opcode, content in _records(data):
            found += self._take(opcode, content, f'in the chunk at byte {pos}')
        return found

    def _take(self, opcode: int, content: bytes, where: str) -> list[FoundMessage]:
        """Keep a schema or channel; a message as found (none when its channel is unknown)."""
        if opcode not in TAKEN:
            return []
        try:
            record = _parse(opcode, content)
        except READ_ERRORS:
            self.damage.note(f'a {Opcode(opcode).name.lower()} record {where} cannot be read')
            return []
        if isinstance(record, Schema):
            self.schemas[record.id] = record
        elif isinstance(record, Channel):
            self.channels[record.id] = record
        elif isinstance(record, Metadata):
            self.metadata.append(record)
        elif isinstance(record, Message):
            channel = self.channels.get(record.channel_id)
            schema = self.schemas.get(channel.schema_id) if channel else None
            if channel is None or (channel.schema_id and schema is None):
                self.orphans[record.channel_id] += 1
                return []
            return [(schema, channel, record)]
        return []

    def _count_skipped(self, opcode: int, content: bytes) -> None:
        """Count a skipped chunk's messages in the message index records that follow it."""
        if opcode != Opcode.MESSAGE_INDEX or self.last_skipped is None:
            return
        try:
            index = _parse(opcode, content)
        except READ_ERRORS:
            return
        reason, count = self.skipped[self.last_skipped]
        self.skipped[self.last_skipped] = (reason, count + len(index.records))

    def _note_losses(self) -> None:
        """Note the skipped chunks and the messages of unknown channels."""
        for pos, (reason, count) in self.skipped.items():
            lost = f'its {count} messages are skipped' if count else 'it is skipped'
            self.damage.note(f'{reason}: {lost}', ('chunk', pos))
        for channel, count in sorted(self.orphans.items()):
            self.damage.note(f'{count} messages of channel {channel}, whose channel or schema '
                             'record cannot be read, are skipped', ('channel', channel))
