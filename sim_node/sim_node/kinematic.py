"""The pre-physics world: a walled field, the learner's drive, a ball at rest, and perception.

It moves the robot exactly as the drive model says, stops it at the walls (and reports the
stall), and sees the ball only inside the field of view. It has no contacts: the ball is never
pushed, kicked or scored. The pymunk world of the simulator issue replaces it behind the same
interface (``reset``, ``step``, ``observe``).
"""

from __future__ import annotations

import math

import numpy as np

from sim_node.config import (
    BALL_RADIUS,
    CYCLE_DT,
    FieldConfig,
    RobotConfig,
    SensorConfig,
)
from sim_node.drive import DriveState, step_drive
from sim_node.perception import in_view
from worldmodel_node.model import EpisodeEnd, WorldModel


class KinematicWorld:
    """A seeded kinematic world producing one ``WorldModel`` per 10 Hz cycle."""

    def __init__(self, seed: int, source: str = 'sim/learner',
                 field: FieldConfig | None = None, robot: RobotConfig | None = None,
                 sensor: SensorConfig | None = None) -> None:
        self.field = field or FieldConfig()
        self.robot = robot or RobotConfig()
        self.sensor = sensor or SensorConfig()
        self.source = source
        self._rng = np.random.default_rng(seed)
        self._drive = DriveState()
        self._ball = (0.0, 0.0)
        self._stalled = False
        self._cycle = 0
        self._episode = 0
        self._time = 0.0
        self._last_end = EpisodeEnd.NONE
        self.reset(EpisodeEnd.NONE)

    @property
    def episode(self) -> int:
        """The current episode's counter (1 for the first)."""
        return self._episode

    def reseed(self, seed: int) -> None:
        """Restart the placement generator from a seed (takes effect at the next reset)."""
        self._rng = np.random.default_rng(seed)

    @property
    def time(self) -> float:
        """Simulated time since the world was made, seconds."""
        return self._time

    def reset(self, reason: EpisodeEnd = EpisodeEnd.RESET) -> None:
        """Start a new episode: robot anywhere in its own half, ball anywhere on the field."""
        f, r = self.field, self.robot.radius
        self._drive = DriveState(
            x=float(self._rng.uniform(-f.half_length + r, -r)),
            y=float(self._rng.uniform(-f.half_width + r, f.half_width - r)),
            theta=float(self._rng.uniform(-math.pi, math.pi)))
        self._ball = (float(self._rng.uniform(-f.half_length + BALL_RADIUS,
                                              f.half_length - BALL_RADIUS)),
                      float(self._rng.uniform(-f.half_width + BALL_RADIUS,
                                              f.half_width - BALL_RADIUS)))
        self._stalled = False
        self._episode += 1
        self._last_end = reason

    def step(self, v: float, omega: float) -> WorldModel:
        """Advance one cycle under a finite command (m/s, rad/s) and return the new world model."""
        moved = step_drive(self._drive, v, omega, CYCLE_DT, self.robot)
        x_lim = self.field.half_length - self.robot.radius
        y_lim = self.field.half_width - self.robot.radius
        x, y = min(max(moved.x, -x_lim), x_lim), min(max(moved.y, -y_lim), y_lim)
        blocked = (x, y) != (moved.x, moved.y)
        if blocked:
            moved.x, moved.y, moved.v = x, y, 0.0
        self._stalled = blocked and abs(v) > self.robot.stall_speed
        self._drive = moved
        self._cycle += 1
        self._time += CYCLE_DT
        return self.observe()

    def observe(self) -> WorldModel:
        """The world model of the current cycle, as the robot's sensors report it."""
        d = self._drive
        visible = in_view(d.x, d.y, d.theta, *self._ball, self.sensor)
        return WorldModel(
            stamp=self._time, source=self.source, cycle=self._cycle, episode=self._episode,
            last_episode_end=self._last_end, x=d.x, y=d.y, theta=d.theta, v=d.v,
            omega=d.omega, stalled=self._stalled, ball_visible=visible,
            ball_x=self._ball[0] if visible else 0.0, ball_y=self._ball[1] if visible else 0.0)
