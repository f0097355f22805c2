"""Differential-drive control: commands clamped to the speed and acceleration limits.

The simulated robots are velocity controlled like their motor controllers: each cycle the
wheel velocities move towards the command by at most what the acceleration limits allow.
"""

from __future__ import annotations

from sim_node.config import RobotConfig


def clamp_command(v: float, omega: float, robot: RobotConfig,
                  speed_factor: float = 1.0) -> tuple[float, float]:
    """The command limited to the robot's speeds (scaled by ``speed_factor``); finite inputs."""
    v_max, omega_max = robot.max_v * speed_factor, robot.max_omega * speed_factor
    return max(-v_max, min(v_max, v)), max(-omega_max, min(omega_max, omega))


def ramp(current: float, target: float, max_step: float) -> float:
    """``current`` moved towards ``target`` by at most ``max_step``."""
    return current + max(-max_step, min(max_step, target - current))


def drive_velocities(v: float, omega: float, v_cmd: float, omega_cmd: float, dt: float,
                     robot: RobotConfig, speed_factor: float = 1.0) -> tuple[float, float]:
    """Velocities (m/s, rad/s) after driving ``dt`` seconds from (v, omega) towards a command."""
    v_target, omega_target = clamp_command(v_cmd, omega_cmd, robot, speed_factor)
    return (ramp(v, v_target, robot.max_accel * dt),
            ramp(omega, omega_target, robot.max_alpha * dt))
