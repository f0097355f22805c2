"""The world model as a plain dataclass, mirroring ``soccer_interfaces/msg/WorldModel``.

Everything that produces a world model (the simulator's perception, the robot bridge) fills one
of these; the nodes convert it to the message in one place (``msgconv``). Field frame: origin at
the centre spot, +x towards the opponent goal, +y to the left; metres, radians in (-pi, pi],
metres (radians) per second. No ROS import here, so the headless trainer stays fast.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import IntEnum


class EpisodeEnd(IntEnum):
    """Why an episode ended; the values are WorldModel.END_* of the message."""

    NONE = 0
    GOAL_FOR = 1
    GOAL_AGAINST = 2
    TIMEOUT = 3
    RESET = 4


class OpponentRole(IntEnum):
    """What an opponent does; the values are Opponent.ROLE_* of the message."""

    UNKNOWN = 0
    GOALKEEPER = 1
    FIELD_PLAYER = 2


@dataclass
class Opponent:
    """One opponent robot as seen: position (m), heading (rad), velocity (m/s)."""

    id: int = 0
    role: OpponentRole = OpponentRole.UNKNOWN
    x: float = 0.0
    y: float = 0.0
    theta: float = 0.0
    vx: float = 0.0
    vy: float = 0.0


@dataclass
class WorldModel:
    """What one robot's world model knows at one cycle (see WorldModel.msg for every field)."""

    stamp: float = 0.0
    """Time the model refers to, seconds (sim time or robot time)."""
    source: str = ''
    """Producer id: ``sim/<name>`` or ``robot/<name>``."""
    cycle: int = 0
    """The source's cycle counter, +1 per 10 Hz cycle."""
    episode: int = 0
    """The source's episode counter; a new value starts a new episode."""
    last_episode_end: EpisodeEnd = EpisodeEnd.NONE
    """Why episode ``episode - 1`` ended."""
    x: float = 0.0
    y: float = 0.0
    theta: float = 0.0
    v: float = 0.0
    """Translational velocity along the heading, m/s."""
    omega: float = 0.0
    """Rotational velocity, rad/s, counter-clockwise positive."""
    stalled: bool = False
    ball_in_fingers: bool = False
    kick_ready: bool = False
    ball_visible: bool = False
    ball_x: float = 0.0
    ball_y: float = 0.0
    ball_vx: float = 0.0
    ball_vy: float = 0.0
    opponents: list[Opponent] = field(default_factory=list)
    """The opponents seen this cycle only."""
    goals_for: int = 0
    goals_against: int = 0
