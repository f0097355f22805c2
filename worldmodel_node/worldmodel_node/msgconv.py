"""Conversion between the plain dataclasses and ``soccer_interfaces`` messages.

The one place where ``WorldModel`` and ``WorldStateData`` meet ROS: the simulator node, the
robot bridge, the world-model node and the learner node all convert through here.
"""

from __future__ import annotations

import math

from builtin_interfaces.msg import Time

from soccer_interfaces.msg import Opponent as OpponentMsg
from soccer_interfaces.msg import WorldModel as WorldModelMsg
from soccer_interfaces.msg import WorldState as WorldStateMsg
from worldmodel_node.features import Features
from worldmodel_node.model import EpisodeEnd, Opponent, OpponentRole, WorldModel
from worldmodel_node.processing import WorldStateData

FIELD_FRAME = 'field'
_SCALARS = ('x', 'y', 'theta', 'v', 'omega', 'stalled', 'ball_in_fingers', 'kick_ready',
            'ball_visible', 'ball_x', 'ball_y', 'ball_vx', 'ball_vy', 'goals_for',
            'goals_against')
_OPPONENT_FIELDS = ('x', 'y', 'theta', 'vx', 'vy')
_FEATURES = tuple(Features.__dataclass_fields__)


def to_uint(value: int, bits: int) -> int:
    """``value`` clamped into an unsigned field of ``bits`` bits, so a message can carry it."""
    return min(max(int(value), 0), (1 << bits) - 1)


def seconds_to_time(seconds: float) -> Time:
    """A ``builtin_interfaces/Time`` for a non-negative time in seconds."""
    sec = math.floor(seconds)
    nanosec = round((seconds - sec) * 1e9)
    if nanosec >= 1_000_000_000:
        sec, nanosec = sec + 1, nanosec - 1_000_000_000
    return Time(sec=int(sec), nanosec=int(nanosec))


def time_to_seconds(stamp: Time) -> float:
    """Seconds of a ``builtin_interfaces/Time``."""
    return stamp.sec + stamp.nanosec * 1e-9


def world_model_to_msg(model: WorldModel, frame_id: str = FIELD_FRAME) -> WorldModelMsg:
    """The ``WorldModel`` message carrying exactly what the dataclass holds."""
    msg = WorldModelMsg()
    msg.header.stamp = seconds_to_time(model.stamp)
    msg.header.frame_id = frame_id
    msg.source = model.source
    msg.cycle = model.cycle
    msg.episode = model.episode
    msg.last_episode_end = int(model.last_episode_end)
    for name in _SCALARS:
        setattr(msg, name, getattr(model, name))
    msg.opponents = [_opponent_to_msg(o) for o in model.opponents]
    return msg


def world_model_from_msg(msg: WorldModelMsg) -> WorldModel:
    """The dataclass view of a ``WorldModel`` message.

    Raises ValueError for an end reason or opponent role the message definition does not know;
    checking values for NaN and range is the world-model node's validation, not done here.
    """
    model = WorldModel(
        stamp=time_to_seconds(msg.header.stamp), source=msg.source, cycle=msg.cycle,
        episode=msg.episode, last_episode_end=EpisodeEnd(msg.last_episode_end))
    for name in _SCALARS:
        setattr(model, name, getattr(msg, name))
    model.opponents = [_opponent_from_msg(o) for o in msg.opponents]
    return model


def _opponent_to_msg(opponent: Opponent) -> OpponentMsg:
    msg = OpponentMsg(id=opponent.id, role=int(opponent.role))
    for name in _OPPONENT_FIELDS:
        setattr(msg, name, getattr(opponent, name))
    return msg


def _opponent_from_msg(msg: OpponentMsg) -> Opponent:
    return Opponent(id=msg.id, role=OpponentRole(msg.role),
                    **{name: getattr(msg, name) for name in _OPPONENT_FIELDS})


def world_state_to_msg(state: WorldStateData, frame_id: str = FIELD_FRAME) -> WorldStateMsg:
    """The ``WorldState`` message of a processed world model (features field by field)."""
    msg = WorldStateMsg(source=state.source, cycle=state.cycle, episode=state.episode,
                        valid=state.valid, stale=state.stale, events=state.events)
    msg.header.stamp = seconds_to_time(state.stamp)
    msg.header.frame_id = frame_id
    for name in _FEATURES:
        setattr(msg, name, getattr(state.features, name))
    return msg


def world_state_from_msg(msg: WorldStateMsg) -> WorldStateData:
    """The dataclass view of a ``WorldState`` message (what the learner node works on)."""
    features = Features(**{name: getattr(msg, name) for name in _FEATURES})
    return WorldStateData(stamp=time_to_seconds(msg.header.stamp), source=msg.source,
                          cycle=msg.cycle, episode=msg.episode, valid=msg.valid,
                          stale=msg.stale, events=msg.events, features=features)
