"""Every default of the simulator, in one place (metres, seconds, radians, kilograms).

Defaults are those of a RoboCup mid-size field and robot around 2002 (CS Freiburg): a walled
9 m x 5 m field with 2 m goals, Pioneer-based robots of about 0.5 m with a kicker and two
fingers, a FIFA size-5 like ball. All of it can be changed by building the dataclasses with other
values; nothing else in the simulator holds a physical constant.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from dataclasses import field as default

from worldmodel_node.field import FieldConfig

CYCLE_DT = 0.1
"""Length of one world-model cycle, seconds (the robots' world model runs at 10 Hz)."""
SUBSTEPS = 5
"""Physics steps per cycle at least (20 ms each); cycles with a fast ball take more, so that
the ball never moves more than half its radius per step."""
MAX_SUBSTEPS = 2000
"""Physics steps a cycle takes at most (a bound for a solver that blew up)."""


@dataclass(frozen=True)
class BallConfig:
    """The ball: FIFA size 5 like, rolling on carpet."""

    radius: float = 0.11
    """Metres (a size-5 ball is 0.22 m across)."""
    mass: float = 0.43
    """Kilograms."""
    rolling_deceleration: float = 0.4
    """Deceleration of a freely rolling ball by rolling friction, metres per second squared."""
    damping: float = 0.15
    """Further speed loss proportional to speed (air, carpet), per second."""
    elasticity: float = 0.7
    """Coefficient of restitution against robots."""
    wall_elasticity: float = 0.6
    """Coefficient of restitution against the walls."""
    net_elasticity: float = 0.1
    """Coefficient of restitution against the back and sides of a goal (the net)."""


@dataclass(frozen=True)
class KickerConfig:
    """The kicker: the speed it gives the ball and how precisely it aims."""

    name: str
    """'normal' or 'strong'."""
    speed: float
    """Mean ball speed right after a kick, metres per second."""
    speed_sigma: float
    """Standard deviation of that speed, metres per second."""
    direction_sigma: float
    """Standard deviation of the kick direction around the robot's heading, radians."""
    recharge: float = 1.0
    """Seconds after a kick before the kicker fires again."""


NORMAL_KICKER = KickerConfig('normal', speed=2.5, speed_sigma=0.15,
                             direction_sigma=math.radians(2.0))
STRONG_KICKER = KickerConfig('strong', speed=4.5, speed_sigma=0.4,
                             direction_sigma=math.radians(8.0))
KICKERS = {k.name: k for k in (NORMAL_KICKER, STRONG_KICKER)}


@dataclass(frozen=True)
class RobotConfig:
    """A differential-drive robot with a kicker and two fingers at its front.

    Body frame: +x forward, +y left, origin at the centre. The body is a box; the two fingers
    stick out of its front face and leave a cavity between them that holds the ball.
    """

    length: float = 0.44
    """Rear to front face, metres."""
    width: float = 0.5
    """Side to side, metres (with the fingers the footprint is about 0.5 m x 0.5 m)."""
    finger_length: float = 0.12
    """How far the fingers stick out of the front face, metres."""
    finger_width: float = 0.08
    """Thickness of each finger, metres."""
    cavity_width: float = 0.26
    """Gap between the fingers, metres (a little wider than the ball)."""
    mass: float = 25.0
    """Kilograms."""
    max_v: float = 1.0
    """Translational speed limit, metres per second."""
    max_omega: float = math.pi
    """Rotational speed limit (180 degrees per second), radians per second."""
    max_accel: float = 2.0
    """Translational acceleration limit, metres per second squared."""
    max_alpha: float = 4 * math.pi
    """Rotational acceleration limit, radians per second squared."""
    stall_command: float = 0.1
    """Commanded speed above which not moving counts as a stall, metres per second."""
    stall_speed: float = 0.05
    """Measured speed below which a robot commanded faster is stalled, metres per second."""

    @property
    def front(self) -> float:
        """Distance of the front face from the centre (body-frame x), metres."""
        return self.length / 2

    @property
    def radius(self) -> float:
        """Radius of the circle around the body and fingers, metres (for placements)."""
        return math.hypot(self.front + self.finger_length, self.width / 2)


@dataclass(frozen=True)
class SensorConfig:
    """What the robot's sensors see and how well.

    A camera for the ball, a laser scanner for robots, odometry and laser localisation for its
    own pose.
    """

    ball_fov: float = math.radians(90.0)
    """Full opening angle of the camera, radians."""
    ball_range: float = 5.0
    """Farthest distance at which the camera recognises the ball, metres."""
    robot_fov: float = math.radians(180.0)
    """Full opening angle of the laser scanner, radians."""
    robot_range: float = 6.0
    """Farthest distance at which the scanner recognises a robot, metres."""
    pose_sigma: float = 0.03
    """Localisation noise on x and y, metres."""
    heading_sigma: float = math.radians(1.5)
    """Localisation noise on the heading, radians."""
    ball_sigma: float = 0.02
    """Ball position noise at zero distance, metres."""
    ball_sigma_per_metre: float = 0.02
    """Additional ball position noise per metre of distance, metres."""
    robot_sigma: float = 0.05
    """Noise on the positions of other robots, metres."""
    velocity_sigma: float = 0.05
    """Noise on the measured velocities, metres per second."""


@dataclass(frozen=True)
class OpponentConfig:
    """The opponents a scenario can field."""

    goalkeeper_x: tuple[float, float] = (3.7, 4.2)
    """Range of the static goalkeeper's x in front of the goal it guards (+x goal), metres."""
    goalkeeper_y: tuple[float, float] = (-0.8, 0.8)
    """Range of its y, metres."""
    player_speed_factor: float = 1.0 / 3.0
    """Speed of the hand-coded opponent relative to the robot's limits (the paper: 1/3)."""


@dataclass(frozen=True)
class WorldConfig:
    """Everything the world is built from."""

    field: FieldConfig = default(default_factory=FieldConfig)
    ball: BallConfig = default(default_factory=BallConfig)
    robot: RobotConfig = default(default_factory=RobotConfig)
    kicker: KickerConfig = NORMAL_KICKER
    sensor: SensorConfig = default(default_factory=SensorConfig)
    opponents: OpponentConfig = default(default_factory=OpponentConfig)
    episode_timeout: float = 60.0
    """Simulated seconds after which an episode ends by timeout (scenarios may set their own)."""
