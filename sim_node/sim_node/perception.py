"""What a robot's sensors report, with noise and only within field of view and range.

The ball through the camera, robots through the laser scanner, its own pose from localisation.
"""

from __future__ import annotations

from sim_node.config import SensorConfig
from sim_node.noise import Noise
from worldmodel_node.geometry import egocentric, wrap_angle
from worldmodel_node.model import Opponent, OpponentRole


def in_view(x: float, y: float, theta: float, tx: float, ty: float, fov: float,
            max_range: float) -> bool:
    """True when the point (tx, ty) lies in the field of view (full angle, rad) and range (m)."""
    dist, angle = egocentric(x, y, theta, tx, ty)
    return dist <= max_range and abs(angle) <= fov / 2


class Perception:
    """Turns true positions into what one robot's world model holds."""

    def __init__(self, sensor: SensorConfig, noise: Noise) -> None:
        self.sensor = sensor
        self._noise = noise

    def own_pose(self, x: float, y: float, theta: float) -> tuple[float, float, float]:
        """Localised pose (m, m, rad), noisy; the heading is wrapped to (-pi, pi]."""
        s, n = self.sensor, self._noise
        heading = wrap_angle(theta + n.normal(s.heading_sigma))
        return x + n.normal(s.pose_sigma), y + n.normal(s.pose_sigma), heading

    def velocity(self, value: float) -> float:
        """A measured velocity, noisy."""
        return value + self._noise.normal(self.sensor.velocity_sigma)

    def ball(self, x: float, y: float, theta: float, bx: float, by: float, bvx: float,
             bvy: float) -> tuple[float, float, float, float] | None:
        """The ball as seen from a true pose: noisy position and velocity, None when unseen."""
        s, n = self.sensor, self._noise
        dist, angle = egocentric(x, y, theta, bx, by)
        if dist > s.ball_range or abs(angle) > s.ball_fov / 2:
            return None
        sigma = s.ball_sigma + s.ball_sigma_per_metre * dist
        return (bx + n.normal(sigma), by + n.normal(sigma),
                bvx + n.normal(s.velocity_sigma), bvy + n.normal(s.velocity_sigma))

    def robot(self, x: float, y: float, theta: float, track_id: int, role: OpponentRole,
              rx: float, ry: float, rtheta: float, rvx: float, rvy: float) -> Opponent | None:
        """Another robot as the laser scanner reports it, None when out of view."""
        s, n = self.sensor, self._noise
        if not in_view(x, y, theta, rx, ry, s.robot_fov, s.robot_range):
            return None
        return Opponent(id=track_id, role=role, x=rx + n.normal(s.robot_sigma),
                        y=ry + n.normal(s.robot_sigma),
                        theta=wrap_angle(rtheta + n.normal(s.heading_sigma * 3)),
                        vx=rvx + n.normal(s.velocity_sigma), vy=rvy + n.normal(s.velocity_sigma))
