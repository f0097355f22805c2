"""Plane geometry of the field frame used everywhere: angle wrapping and egocentric polar form."""

from __future__ import annotations

import math


def wrap_angle(angle: float) -> float:
    """The same angle in (-pi, pi], radians."""
    wrapped = math.remainder(angle, math.tau)
    return math.pi if wrapped == -math.pi else wrapped


def egocentric(x: float, y: float, theta: float, px: float, py: float) -> tuple[float, float]:
    """Distance (m) and angle of the point (px, py) seen from the pose (x, y, theta).

    The angle is in (-pi, pi] radians, 0 straight ahead, positive to the left.
    """
    dx, dy = px - x, py - y
    cos_t, sin_t = math.cos(theta), math.sin(theta)
    angle = math.atan2(dy * cos_t - dx * sin_t, dx * cos_t + dy * sin_t)
    return math.hypot(dx, dy), (math.pi if angle == -math.pi else angle)
