"""The robot's UDP wire protocol: world-model datagrams in, command datagrams out.

Binary, little-endian, fixed layout (PROTOCOL.md documents every byte for firmware):

    header   24 bytes  magic "SOCR", version, kind, reserved, sequence, payload length,
                       sender's send time (ns since the epoch)
    payload  292 bytes (world model) or 32 bytes (command)
    crc      4 bytes   CRC-32 (zlib/IEEE 802.3) of header and payload

``decode`` checks a datagram completely (size, magic, version, kind, length, CRC, enum values,
and a world model's every field within its bound by the world-model node's own validation,
``worldmodel_node.processing.validate``) and raises ``ProtocolError`` with a reason from
``REASONS`` otherwise; the sequence check (``SequenceFilter``) is per sender and kept by the
link.
"""

from __future__ import annotations

import math
import struct
import zlib
from dataclasses import dataclass

from worldmodel_node.bounds import MAX_OPPONENTS
from worldmodel_node.model import EpisodeEnd, Opponent, OpponentRole, WorldModel
from worldmodel_node.processing import ProcessingConfig, validate

MAGIC = b'SOCR'
VERSION = 1
KIND_WORLD_MODEL = 1
KIND_COMMAND = 2
VALIDATION = ProcessingConfig()
"""What a decoded world model is validated by: the world-model node's defaults, so the bridge
refuses what the node would (the field and its 0.3 m margin; every other bound is a constant
of ``worldmodel_node.bounds``, MAX_OPPONENTS, the datagram's opponent slots, among them)."""
MAX_GAP = 30
"""Most datagrams that may go missing between two accepted ones (3 s at 10 Hz; a silence of
the link's ``restart_after`` forgets the sequence anyway). A number further ahead or behind
is off the sequence."""
RESYNC = 3
"""Off-sequence datagrams that must follow on from each other, none of the sequence accepted
between them, before their numbers are taken as the sequence (a sender restarted without a
pause): the third is accepted, 0.2 s after the first at 10 Hz."""

HEADER = struct.Struct('<4sBBHIIQ')
"""magic, version, kind, reserved (0), sequence, payload length, send time (ns)."""
_MASK = 0xFFFFFFFF
"""Sequence numbers are u32: arithmetic on them is modulo 2^32."""
CRC = struct.Struct('<I')
_MODEL_HEAD = struct.Struct('<dQIBBBBHH')
"""stamp (s), cycle, episode, last episode end, flags, opponent count, reserved, goals for,
goals against."""
_MODEL_BODY = struct.Struct('<9d')
"""x, y, theta, v, omega, ball x, ball y, ball vx, ball vy."""
_OPPONENT = struct.Struct('<BB6x5d')
"""id, role, padding, x, y, theta, vx, vy."""
_COMMAND = struct.Struct('<QddBB6x')
"""cycle answered, v (m/s), omega (rad/s), kick (0/1), flags (bit 0: safety stop), padding."""
MODEL_PAYLOAD = _MODEL_HEAD.size + _MODEL_BODY.size + MAX_OPPONENTS * _OPPONENT.size
COMMAND_PAYLOAD = _COMMAND.size
PAYLOADS = {KIND_WORLD_MODEL: MODEL_PAYLOAD, KIND_COMMAND: COMMAND_PAYLOAD}

FLAG_STALLED, FLAG_BALL_IN_FINGERS, FLAG_KICK_READY, FLAG_BALL_VISIBLE = 1, 2, 4, 8
FLAG_SAFETY_STOP = 1

REASONS = ('size', 'magic', 'version', 'kind', 'length', 'crc', 'non_finite', 'out_of_field',
           'bad_value', 'sequence', 'sequence_jump', 'sender')
"""Why a datagram is dropped: the decoder's reasons (non_finite, out_of_field and bad_value
also the world-model validation's), then the link's (order, a number off the sequence,
address)."""


class ProtocolError(ValueError):
    """A datagram that is not a valid one; ``reason`` is one of REASONS."""

    def __init__(self, reason: str, detail: str) -> None:
        super().__init__(f'{reason}: {detail}')
        self.reason = reason


@dataclass(frozen=True)
class RobotCommand:
    """What the bridge tells the robot: velocities (m/s, rad/s), kick, the cycle answered."""

    cycle: int
    v: float
    omega: float
    kick: bool
    safety_stop: bool = False


@dataclass(frozen=True)
class Datagram:
    """A decoded datagram: its kind, sequence number, sender's send time and content."""

    kind: int
    sequence: int
    sent_ns: int
    content: WorldModel | RobotCommand


def _frame(kind: int, sequence: int, sent_ns: int, payload: bytes) -> bytes:
    head = HEADER.pack(MAGIC, VERSION, kind, 0, sequence & _MASK, len(payload), sent_ns)
    body = head + payload
    return body + CRC.pack(zlib.crc32(body))


def encode_world_model(model: WorldModel, sequence: int, sent_ns: int = 0) -> bytes:
    """A world-model datagram (at most MAX_OPPONENTS opponents; more are an error)."""
    if len(model.opponents) > MAX_OPPONENTS:
        raise ValueError(f'{len(model.opponents)} opponents; the datagram has '
                         f'{MAX_OPPONENTS} slots')
    flags = ((FLAG_STALLED if model.stalled else 0)
             | (FLAG_BALL_IN_FINGERS if model.ball_in_fingers else 0)
             | (FLAG_KICK_READY if model.kick_ready else 0)
             | (FLAG_BALL_VISIBLE if model.ball_visible else 0))
    parts = [
        _MODEL_HEAD.pack(model.stamp, model.cycle, model.episode, int(model.last_episode_end),
                         flags, len(model.opponents), 0, model.goals_for, model.goals_against),
        _MODEL_BODY.pack(model.x, model.y, model.theta, model.v, model.omega, model.ball_x,
                         model.ball_y, model.ball_vx, model.ball_vy)]
    for o in model.opponents:
        parts.append(_OPPONENT.pack(o.id, int(o.role), o.x, o.y, o.theta, o.vx, o.vy))
    parts.append(bytes(_OPPONENT.size * (MAX_OPPONENTS - len(model.opponents))))
    return _frame(KIND_WORLD_MODEL, sequence, sent_ns, b''.join(parts))


def encode_command(command: RobotCommand, sequence: int, sent_ns: int = 0) -> bytes:
    """A command datagram."""
    payload = _COMMAND.pack(command.cycle, command.v, command.omega, int(command.kick),
                            FLAG_SAFETY_STOP if command.safety_stop else 0)
    return _frame(KIND_COMMAND, sequence, sent_ns, payload)


def _finite(values: tuple[float, ...], what: str) -> None:
    if not all(math.isfinite(v) for v in values):
        raise ProtocolError('non_finite', f'{what} has a NaN or infinite value')


def _decode_model(payload: bytes) -> WorldModel:
    (stamp, cycle, episode, end, flags, count, reserved, goals_for,
     goals_against) = _MODEL_HEAD.unpack_from(payload)
    body = _MODEL_BODY.unpack_from(payload, _MODEL_HEAD.size)
    if end not in EpisodeEnd._value2member_map_:
        raise ProtocolError('bad_value', f'last episode end {end} is not an END_* value')
    if flags & ~0x0F or reserved:
        raise ProtocolError('bad_value', f'unknown flag bits {flags:#04x}/{reserved}')
    if count > MAX_OPPONENTS:
        raise ProtocolError('bad_value', f'{count} opponents; at most {MAX_OPPONENTS}')
    opponents = []
    offset = _MODEL_HEAD.size + _MODEL_BODY.size
    for i in range(count):
        oid, role, *values = _OPPONENT.unpack_from(payload, offset + i * _OPPONENT.size)
        if role not in OpponentRole._value2member_map_:
            raise ProtocolError('bad_value', f'opponent {i}: role {role} is not a ROLE_* value')
        opponents.append(Opponent(oid, OpponentRole(role), *values))
    x, y, theta, v, omega, ball_x, ball_y, ball_vx, ball_vy = body
    model = WorldModel(
        stamp=stamp, cycle=cycle, episode=episode, last_episode_end=EpisodeEnd(end),
        x=x, y=y, theta=theta, v=v, omega=omega,
        stalled=bool(flags & FLAG_STALLED), ball_in_fingers=bool(flags & FLAG_BALL_IN_FINGERS),
        kick_ready=bool(flags & FLAG_KICK_READY), ball_visible=bool(flags & FLAG_BALL_VISIBLE),
        ball_x=ball_x, ball_y=ball_y, ball_vx=ball_vx, ball_vy=ball_vy, opponents=opponents,
        goals_for=goals_for, goals_against=goals_against)
    problem = validate(model, VALIDATION)
    if problem is not None:
        raise ProtocolError(problem.reason, problem.detail)
    return model


def _decode_command(payload: bytes) -> RobotCommand:
    cycle, v, omega, kick, flags = _COMMAND.unpack_from(payload)
    _finite((v, omega), 'command')
    if kick > 1 or flags & ~FLAG_SAFETY_STOP:
        raise ProtocolError('bad_value', f'kick {kick} / flags {flags:#04x} out of range')
    return RobotCommand(cycle, v, omega, bool(kick), bool(flags & FLAG_SAFETY_STOP))


def decode(data: bytes, expected_kind: int | None = None) -> Datagram:
    """Check and decode one datagram; ProtocolError (with its reason) when it is not valid."""
    if len(data) < HEADER.size + CRC.size:
        raise ProtocolError('size', f'{len(data)} bytes; a datagram has at least '
                            f'{HEADER.size + CRC.size}')
    magic, version, kind, reserved, sequence, length, sent_ns = HEADER.unpack_from(data)
    if magic != MAGIC:
        raise ProtocolError('magic', f'magic {magic!r}, expected {MAGIC!r}')
    if version != VERSION:
        raise ProtocolError('version', f'protocol version {version}, expected {VERSION}')
    if kind not in PAYLOADS or (expected_kind is not None and kind != expected_kind) or reserved:
        raise ProtocolError('kind', f'kind {kind} (reserved {reserved}) is not expected here')
    if length != PAYLOADS[kind] or len(data) != HEADER.size + length + CRC.size:
        raise ProtocolError('length', f'payload length {length} in a {len(data)}-byte '
                            f'datagram; kind {kind} has {PAYLOADS[kind]}')
    (crc,) = CRC.unpack_from(data, HEADER.size + length)
    if crc != zlib.crc32(data[:HEADER.size + length]):
        raise ProtocolError('crc', 'CRC-32 does not match')
    payload = data[HEADER.size:HEADER.size + length]
    content = (_decode_model(payload) if kind == KIND_WORLD_MODEL
               else _decode_command(payload))
    return Datagram(kind, sequence, sent_ns, content)


class SequenceFilter:
    """Accepts only rising sequence numbers (modulo 2^32, so a wrap is fine); counts gaps.

    A number 1 to MAX_GAP ahead of the last accepted one is accepted, the numbers skipped
    counted as lost; the same number or one up to MAX_GAP behind is a duplicate or a late
    datagram ('sequence'). Any other number is off the sequence ('sequence_jump'): neither
    accepted nor counted as lost, so a forged number costs no genuine datagram and no loss.
    RESYNC off-sequence numbers in a row, each 1 to MAX_GAP after the one before, are a new
    sequence (a sender restarted at once): the last of them is accepted.
    """

    def __init__(self) -> None:
        self.last: int | None = None
        self.lost = 0
        """Datagrams missing between accepted ones (sent but never seen)."""
        self._candidate: int | None = None
        """The last number off the sequence since the last accepted one."""
        self._streak = 0
        """Off-sequence numbers in a row that followed on from each other up to the candidate."""

    def check(self, sequence: int) -> str | None:
        """Why ``sequence`` is refused (a REASONS entry), or None: accepted and remembered."""
        if self.last is not None:
            ahead = (sequence - self.last) & _MASK
            if ahead == 0 or ahead > _MASK - MAX_GAP:
                return 'sequence'
            if ahead > MAX_GAP:
                return self._off_sequence(sequence)
            self.lost += ahead - 1
        self._take(sequence)
        return None

    def reset(self) -> None:
        """Forget the last number (the robot restarted)."""
        self.last = None
        self._candidate, self._streak = None, 0

    def _off_sequence(self, sequence: int) -> str | None:
        follows = (self._candidate is not None
                   and 0 < (sequence - self._candidate) & _MASK <= MAX_GAP)
        self._streak = self._streak + 1 if follows else 1
        self._candidate = sequence
        if self._streak < RESYNC:
            return 'sequence_jump'
        self._take(sequence)  # the sequence now: the jump to it is no loss
        return None

    def _take(self, sequence: int) -> None:
        self.last = sequence
        self._candidate, self._streak = None, 0
