"""Every default of the simulator, in one place (metres, seconds, radians).

Defaults are those of a RoboCup mid-size field and robot around 2002 (CS Freiburg).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

CYCLE_DT = 0.1
"""Length of one world-model cycle, seconds (the robots' world model runs at 10 Hz)."""


@dataclass(frozen=True)
class FieldConfig:
    """The walled field. Origin at the centre spot, +x towards the opponent goal."""

    length: float = 9.0
    """Goal line to goal line, metres; the walls stand on the field's boundary."""
    width: float = 5.0
    """Side wall to side wall, metres."""
    goal_width: float = 2.0
    """Distance between the posts, metres."""

    @property
    def half_length(self) -> float:
        """Distance from the centre spot to a goal line, metres."""
        return self.length / 2

    @property
    def half_width(self) -> float:
        """Distance from the centre spot to a side wall, metres."""
        return self.width / 2


@dataclass(frozen=True)
class RobotConfig:
    """The learner's differential-drive robot."""

    radius: float = 0.25
    """Half the footprint (about 0.5 m across), metres."""
    max_v: float = 1.0
    """Translational speed limit, metres per second."""
    max_omega: float = math.pi
    """Rotational speed limit (180 degrees per second), radians per second."""
    max_accel: float = 2.0
    """Translational acceleration limit, metres per second squared."""
    max_alpha: float = 4 * math.pi
    """Rotational acceleration limit, radians per second squared."""
    stall_speed: float = 0.05
    """Below this speed while commanded faster and blocked, the robot counts as stalled, m/s."""


@dataclass(frozen=True)
class SensorConfig:
    """What the robot's sensors see."""

    fov: float = math.radians(90.0)
    """Full opening angle of the camera's field of view, radians."""
    range: float = 5.0
    """Farthest distance at which the ball and robots are recognised, metres."""


BALL_RADIUS = 0.11
"""FIFA size-5 like ball, metres."""
