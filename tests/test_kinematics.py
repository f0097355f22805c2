"""The drive model and the kinematic world: arcs, limits, walls, field of view, seeding."""

from __future__ import annotations

import math
from dataclasses import replace

import pytest

from sim_node.config import CYCLE_DT, RobotConfig, SensorConfig
from sim_node.drive import DriveState, clamp_command, step_drive, wrap_angle
from sim_node.kinematic import KinematicWorld
from sim_node.perception import bearing, in_view

INSTANT = replace(RobotConfig(), max_accel=1e9, max_alpha=1e9)


def drive(state: DriveState, v: float, omega: float, seconds: float,
          robot: RobotConfig) -> DriveState:
    for _ in range(round(seconds / CYCLE_DT)):
        state = step_drive(state, v, omega, CYCLE_DT, robot)
    return state


def test_constant_command_follows_the_exact_arc() -> None:
    end = drive(DriveState(), 0.5, 0.5, 2.0, INSTANT)
    # Radius v / omega = 1 m, swept angle 1 rad.
    assert end.x == pytest.approx(math.sin(1.0), abs=1e-9)
    assert end.y == pytest.approx(1.0 - math.cos(1.0), abs=1e-9)
    assert end.theta == pytest.approx(1.0, abs=1e-9)


def test_acceleration_limits_lag_the_arc_but_keep_its_shape() -> None:
    robot = RobotConfig()
    end = drive(DriveState(), 0.5, 0.5, 2.0, robot)
    ideal = drive(DriveState(), 0.5, 0.5, 2.0, INSTANT)
    lag = math.hypot(end.x - ideal.x, end.y - ideal.y)
    assert 0.0 < lag < 0.1
    # Near the circle of radius 1 m around (0, 1): while v ramps up and omega is already
    # there, the path curves tighter for a moment.
    assert math.hypot(end.x, end.y - 1.0) == pytest.approx(1.0, abs=0.05)
    assert end.v == pytest.approx(0.5)


def test_speed_and_acceleration_limits_hold() -> None:
    robot = RobotConfig()
    state = step_drive(DriveState(), 5.0, 50.0, CYCLE_DT, robot)
    assert state.v == pytest.approx(robot.max_accel * CYCLE_DT)
    state = drive(state, 5.0, 50.0, 2.0, robot)
    assert (state.v, state.omega) == (robot.max_v, robot.max_omega)
    assert clamp_command(-9.0, -9.0, robot) == (-robot.max_v, -robot.max_omega)


def test_straight_line() -> None:
    end = drive(DriveState(theta=math.pi / 2), 1.0, 0.0, 1.0, INSTANT)
    assert (end.x, end.y) == pytest.approx((0.0, 1.0), abs=1e-9)


@pytest.mark.parametrize(('angle', 'wrapped'), [
    (0.0, 0.0), (math.pi, math.pi), (-math.pi, math.pi), (3 * math.pi, math.pi),
    (math.tau + 0.5, 0.5), (-math.tau - 0.5, -0.5)])
def test_wrap_angle_lands_in_minus_pi_exclusive_to_pi(angle: float, wrapped: float) -> None:
    assert wrap_angle(angle) == pytest.approx(wrapped)


def test_field_of_view() -> None:
    sensor = SensorConfig()
    assert in_view(0.0, 0.0, 0.0, 2.0, 0.0, sensor)          # ahead, in range
    assert not in_view(0.0, 0.0, 0.0, -2.0, 0.0, sensor)     # behind
    assert not in_view(0.0, 0.0, 0.0, 6.0, 0.0, sensor)      # ahead, beyond range
    assert not in_view(0.0, 0.0, math.pi, 2.0, 0.0, sensor)  # turned away
    edge = sensor.fov / 2
    assert in_view(0.0, 0.0, 0.0, math.cos(edge - 0.01), math.sin(edge - 0.01), sensor)
    assert not in_view(0.0, 0.0, 0.0, math.cos(edge + 0.01), math.sin(edge + 0.01), sensor)
    assert bearing(1.0, 1.0, math.pi / 2, 1.0, 3.0) == pytest.approx((2.0, 0.0))


def test_wall_stops_the_robot_and_reports_a_stall() -> None:
    world = KinematicWorld(seed=0)
    for _ in range(200):
        model = world.step(1.0, 0.0)
    assert model.stalled
    assert model.v == 0.0
    limit_x = world.field.half_length - world.robot.radius
    limit_y = world.field.half_width - world.robot.radius
    assert abs(model.x) <= limit_x + 1e-12 and abs(model.y) <= limit_y + 1e-12
    assert not world.step(0.0, 0.0).stalled


def test_ball_is_reported_only_when_in_view() -> None:
    world = KinematicWorld(seed=3)
    seen = []
    for _ in range(60):  # turning on the spot sweeps the whole circle
        model = world.step(0.0, math.pi)
        ball = world._ball
        expected = in_view(model.x, model.y, model.theta, *ball, world.sensor)
        assert model.ball_visible == expected
        if model.ball_visible:
            assert (model.ball_x, model.ball_y) == ball
        seen.append(model.ball_visible)
    assert len(set(seen)) in (1, 2)


def test_same_seed_same_world_models_different_seed_differs() -> None:
    def run(seed: int) -> list:
        world = KinematicWorld(seed=seed)
        models = [world.step(0.7, 0.3 * math.sin(i / 10)) for i in range(300)]
        world.reset()
        return [*models, world.observe()]
    assert run(5) == run(5)
    assert run(5) != run(6)


def test_reset_starts_a_new_episode_with_a_reason() -> None:
    world = KinematicWorld(seed=1)
    assert world.observe().episode == 1
    world.reset()
    model = world.observe()
    assert model.episode == 2
    assert model.last_episode_end == 4
