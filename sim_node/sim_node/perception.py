"""What the robot's sensors can see: field of view and range."""

from __future__ import annotations

import math

from sim_node.config import SensorConfig
from sim_node.drive import wrap_angle


def bearing(x: float, y: float, theta: float, tx: float, ty: float) -> tuple[float, float]:
    """Distance (m) and egocentric angle (rad, 0 ahead, positive left) from a pose to a point."""
    dx, dy = tx - x, ty - y
    return math.hypot(dx, dy), wrap_angle(math.atan2(dy, dx) - theta)


def in_view(x: float, y: float, theta: float, tx: float, ty: float,
            sensor: SensorConfig) -> bool:
    """True when the point (tx, ty) lies inside the field of view and range of a robot's pose."""
    dist, angle = bearing(x, y, theta, tx, ty)
    return dist <= sensor.range and abs(angle) <= sensor.fov / 2
