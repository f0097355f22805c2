"""Differential-drive kinematics with speed and acceleration limits.

A command (v, omega) is clamped to the speed limits, approached at the acceleration limits, and
the pose is moved along the exact arc of the velocities reached.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from sim_node.config import RobotConfig


@dataclass
class DriveState:
    """Pose (m, m, rad) and velocities (m/s along the heading, rad/s) of a robot."""

    x: float = 0.0
    y: float = 0.0
    theta: float = 0.0
    v: float = 0.0
    omega: float = 0.0


def wrap_angle(angle: float) -> float:
    """The same angle in (-pi, pi], radians."""
    wrapped = math.remainder(angle, math.tau)
    return math.pi if wrapped == -math.pi else wrapped


def _approach(current: float, target: float, max_step: float) -> float:
    """Move ``current`` towards ``target`` by at most ``max_step``."""
    return current + max(-max_step, min(max_step, target - current))


def clamp_command(v: float, omega: float, robot: RobotConfig) -> tuple[float, float]:
    """The command limited to the robot's speeds (finite inputs only)."""
    return (max(-robot.max_v, min(robot.max_v, v)),
            max(-robot.max_omega, min(robot.max_omega, omega)))


def step_drive(state: DriveState, v_cmd: float, omega_cmd: float, dt: float,
               robot: RobotConfig) -> DriveState:
    """The state ``dt`` seconds later under a command, as a new DriveState.

    The velocities first move towards the clamped command at the acceleration limits; the robot
    then follows the arc of those velocities exactly.
    """
    v_target, omega_target = clamp_command(v_cmd, omega_cmd, robot)
    v = _approach(state.v, v_target, robot.max_accel * dt)
    omega = _approach(state.omega, omega_target, robot.max_alpha * dt)
    theta = state.theta + omega * dt
    if abs(omega) < 1e-9:
        x = state.x + v * dt * math.cos(state.theta)
        y = state.y + v * dt * math.sin(state.theta)
    else:
        radius = v / omega
        x = state.x + radius * (math.sin(theta) - math.sin(state.theta))
        y = state.y - radius * (math.cos(theta) - math.cos(state.theta))
    return DriveState(x=x, y=y, theta=wrap_angle(theta), v=v, omega=omega)
