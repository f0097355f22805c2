"""The simulated world's physics, perception and seeding: properties, not that code runs."""

from __future__ import annotations

import itertools
import math
from collections import Counter
from dataclasses import replace

import numpy as np
import pymunk
import pytest
from conftest import carried

from sim_node import bodies
from sim_node.config import (
    CYCLE_DT,
    NORMAL_KICKER,
    STRONG_KICKER,
    RobotConfig,
    SensorConfig,
    WorldConfig,
)
from sim_node.drive import clamp_command, drive_velocities
from sim_node.handcoded import HandCodedPlayer
from sim_node.perception import in_view
from sim_node.scenarios import (
    BALL_BEHIND_SHARE,
    BEHIND_DISTANCE,
    LOOSE_BEARING,
    LOOSE_DISTANCE,
    LOOSE_DRIVE,
    LOOSE_ROLL,
    NEAR_KEEPER,
    PINNED_SHARE,
    SCENARIOS,
    TURN_DOMAIN,
    TURN_FROM_BEHIND,
    approach_loose_ball,
    reset,
)
from sim_node.world import World
from worldmodel_node.geometry import egocentric, wrap_angle
from worldmodel_node.model import EpisodeEnd


def empty_world(seed: int = 0, **config: object) -> World:
    """A world with the ball far away and the learner at the centre spot, facing +x."""
    world = World(WorldConfig(**config), seed=seed)
    world.place_robot(world.learner, 0.0, 0.0, 0.0)
    world.place_ball(-3.5, 2.0)
    world.start_episode()
    return world


# --- drive ---------------------------------------------------------------------------------

def test_commanded_arc_for_two_seconds() -> None:
    """(v, omega) = (0.5 m/s, 0.5 rad/s) for 2 s: the arc of the ramped velocities, to 1 mm."""
    world = empty_world()
    for _ in range(20):
        world.step(0.5, 0.5)
    x = y = theta = v = omega = 0.0
    for _ in range(20):  # the reference: the drive model's velocities, integrated finely
        v, omega = drive_velocities(v, omega, 0.5, 0.5, CYCLE_DT, world.config.robot)
        for _ in range(1000):
            x += v * math.cos(theta) * CYCLE_DT / 1000
            y += v * math.sin(theta) * CYCLE_DT / 1000
            theta += omega * CYCLE_DT / 1000
    end = world.learner.pose
    assert end[:2] == pytest.approx((x, y), abs=1e-3)
    assert end[2] == pytest.approx(1.0, abs=1e-9)
    # And near the ideal circle of radius 1 m: the acceleration limits cost a few centimetres.
    assert math.hypot(end[0] - math.sin(1.0), end[1] - (1.0 - math.cos(1.0))) < 0.06


def test_speed_and_acceleration_limits() -> None:
    robot = RobotConfig()
    assert drive_velocities(0.0, 0.0, 5.0, 50.0, CYCLE_DT, robot) == pytest.approx(
        (robot.max_accel * CYCLE_DT, robot.max_alpha * CYCLE_DT))
    assert clamp_command(-9.0, 9.0, robot) == (-robot.max_v, robot.max_omega)
    assert clamp_command(0.9, 0.0, robot, speed_factor=1 / 3) == (pytest.approx(1 / 3), 0.0)
    world = empty_world()
    for _ in range(20):
        model = world.step(5.0, 0.0)
    assert world.learner.measured_v == pytest.approx(robot.max_v, rel=1e-6)
    assert model.v == pytest.approx(robot.max_v, abs=0.2)  # with measurement noise


def test_pushing_a_wall_is_a_stall_and_backing_off_is_not() -> None:
    world = World(seed=1)
    reset(world, 'freeFromStall')
    stalls = [world.step(0.8, 0.0).stalled for _ in range(10)]
    assert all(stalls[-4:])  # pressed at an angle, it first turns along the wall
    x, y, _ = world.learner.pose
    assert world.config.field.inside(x, y)
    for _ in range(5):
        model = world.step(-0.5, 0.0)
    assert not model.stalled


# --- kicker --------------------------------------------------------------------------------

def kick_samples(kicker: object, n: int = 200) -> tuple[np.ndarray, np.ndarray]:
    """Ball speed (m/s) and direction (rad) right after n kicks from the same placement."""
    world = World(WorldConfig(kicker=kicker), seed=7)
    speeds, directions = [], []
    for _ in range(n):
        world.place_robot(world.learner, -1.0, 0.0, 0.0)
        world.place_ball(*world.ball_in_front(world.learner))
        world.start_episode()
        assert world.observe().ball_in_fingers and world.observe().kick_ready
        world.step(0.0, 0.0, kick=True)
        vx, vy = world.ball.velocity
        speeds.append(math.hypot(vx, vy))
        directions.append(math.atan2(vy, vx))
    return np.array(speeds), np.array(directions)


def test_strong_kicker_is_faster_and_less_precise() -> None:
    normal_speed, normal_dir = kick_samples(NORMAL_KICKER)
    strong_speed, strong_dir = kick_samples(STRONG_KICKER)
    assert normal_speed.min() > 1.5
    assert strong_speed.mean() > 1.5 * normal_speed.mean()
    assert strong_dir.std() > 2.5 * normal_dir.std()
    assert abs(normal_dir.mean()) < 0.01


def test_kick_needs_the_ball_in_reach_and_a_charged_kicker() -> None:
    world = empty_world()
    world.step(0.0, 0.0, kick=True)  # fires with nothing in reach: the ball stays still
    assert tuple(world.ball.velocity) == (0.0, 0.0)
    world.place_ball(*world.ball_in_front(world.learner))
    model = world.step(0.0, 0.0, kick=True)  # still recharging
    assert not model.kick_ready
    assert math.hypot(*world.ball.velocity) < 0.5
    for _ in range(round(NORMAL_KICKER.recharge / CYCLE_DT)):
        world.step(0.0, 0.0)
    assert world.observe().kick_ready
    world.step(0.0, 0.0, kick=True)
    assert math.hypot(*world.ball.velocity) > 1.5


def test_a_kicked_ball_slows_down_and_stops() -> None:
    world = empty_world()
    world.place_ball(0.0, -1.0, 2.0, 0.0)
    speeds = []
    for _ in range(100):
        world.step(0.0, 0.0)
        speeds.append(math.hypot(*world.ball.velocity))
    assert all(b <= a + 1e-12 for a, b in itertools.pairwise(speeds))
    assert speeds[-1] == 0.0


# --- fingers -------------------------------------------------------------------------------

def dribbling_world() -> World:
    world = World(seed=2)
    world.place_robot(world.learner, -3.0, 0.0, 0.0)
    world.place_ball(*world.ball_in_front(world.learner))
    world.start_episode()
    return world


def test_dribbled_ball_stays_in_the_fingers_on_a_straight_run() -> None:
    world = dribbling_world()
    held = [world.step(0.6, 0.0).ball_in_fingers for _ in range(40)]
    assert all(held)
    assert world.learner.pose[0] > -0.9  # it went somewhere: more than 2 m


def test_dribbled_ball_is_lost_on_a_sharp_turn() -> None:
    world = dribbling_world()
    for _ in range(10):
        world.step(0.6, 0.0)
    held = [world.step(0.6, math.pi).ball_in_fingers for _ in range(10)]
    assert not held[-1]
    gentle = dribbling_world()
    for _ in range(10):
        gentle.step(0.6, 0.0)
    assert all(gentle.step(0.6, 0.3).ball_in_fingers for _ in range(10))


# --- goals and walls -------------------------------------------------------------------------

def roll(world: World, x: float, y: float, vx: float, vy: float, cycles: int = 100) -> None:
    world.place_ball(x, y, vx, vy)
    for _ in range(cycles):
        world.step(0.0, 0.0)


def test_goal_counted_exactly_once_between_the_posts() -> None:
    world = empty_world()
    roll(world, 3.0, 0.3, 3.0, 0.0)
    assert (world.goals_for, world.goals_against, world.done) == (1, 0, EpisodeEnd.GOAL_FOR)
    assert world.ball.position.x > world.config.field.half_length  # the net held it
    world = empty_world()
    roll(world, -3.0, -0.5, -3.0, 0.0)
    assert (world.goals_for, world.goals_against, world.done) == (0, 1, EpisodeEnd.GOAL_AGAINST)


@pytest.mark.parametrize('y', [1.0 + 0.12, -1.2, 2.0])
def test_no_goal_beside_a_post(y: float) -> None:
    world = empty_world()
    roll(world, 3.0, y, 3.0, 0.0)
    assert world.goals_for == 0 and world.done is None
    assert world.ball.position.x < world.config.field.half_length  # it bounced back


@pytest.mark.parametrize('side', [1.0, -1.0])
def test_nothing_of_a_post_sticks_into_the_field(side: float) -> None:
    """Beside each post the field is free up to the goal line, and the goal mouth is open."""
    world = empty_world()
    f = world.config.field
    for x, y in itertools.product((f.half_length - 0.02, f.half_length - 0.2),
                                  (f.half_goal + 0.02, f.half_goal + 0.2, -f.half_goal - 0.02)):
        assert not world.space.point_query((side * x, y), 0.0, pymunk.ShapeFilter()), (x, y)
    assert not world.space.point_query((side * (f.half_length + 0.2), 0.0), 0.2,
                                       pymunk.ShapeFilter())


def test_ball_never_leaves_the_field() -> None:
    world = empty_world(seed=5)
    rng = np.random.default_rng(5)
    f, r = world.config.field, world.config.ball.radius
    for _ in range(200):
        speed, direction = rng.uniform(0.5, 8.0), rng.uniform(-math.pi, math.pi)
        world.place_ball(rng.uniform(-4.0, 4.0), rng.uniform(-2.0, 2.0),
                         speed * math.cos(direction), speed * math.sin(direction))
        world.done = None
        for _ in range(20):
            world.step(float(rng.uniform(-1, 1)), float(rng.uniform(-3, 3)))
            # Robots pressing the ball into a wall may squeeze it a little into it; never more
            # than half the ball, never through.
            assert f.inside(*world.ball.position, margin=-r / 2)



def test_a_ball_sped_up_within_a_cycle_does_not_pass_through_a_wall(monkeypatch) -> None:
    """A ball the solver shoots off within a cycle bounces off the wall instead of crossing it.

    fig2's strong-kicker seed 4, cycle 105883: pinned between a turning robot's finger and the
    side wall, the ball got 23 m/s in one physics step and, the steps being planned at the
    cycle's start, crossed the 0.5 m wall in the next. Here that speed is given by hand after
    the first step of a cycle.
    """
    world = empty_world(seed=6)
    f, r = world.config.field, world.config.ball.radius
    world.place_robot(world.learner, 0.0, -1.5, 0.0)
    world.place_ball(-3.4, f.half_width - r - 0.01)
    step, calls = bodies.step, []

    def squeezed(space: pymunk.Space, dt: float) -> None:
        step(space, dt)
        calls.append(dt)
        if len(calls) == 1:
            world.ball.velocity = (1.8, 23.0)  # metres per second, into the wall

    monkeypatch.setattr(bodies, 'step', squeezed)
    world.step(0.0, 0.0)
    monkeypatch.undo()
    x, y = world.ball.position
    assert f.inside(x, y, margin=-r / 2) and world.ball.velocity.y < 0.0  # bounced back
    assert len(calls) > 30 and sum(calls) == pytest.approx(CYCLE_DT)  # the rest cut finer
    for _ in range(20):
        world.step(0.0, 0.0)
        assert f.inside(*world.ball.position, margin=-r / 2)


def test_a_ball_stopped_by_a_robot_never_comes_off_faster_than_it_came() -> None:
    """A fast ball hitting a standing robot's side rebounds slower, wherever the cycle falls.

    pymunk warm-starts a contact with the last step's impulse times the ratio of the step
    lengths: an impact in a cycle's last fine step, then a cycle of longer steps, shot the ball
    off at 22 m/s (fig2's strong-kicker seed 4, shootGoal's pre-training execution 1658).
    """
    r, half_width = WorldConfig().ball.radius, WorldConfig().robot.width / 2
    fastest = []
    for gap in np.linspace(0.05, 0.85, 33):  # the impact at every point of a cycle's steps
        world = empty_world(seed=6)
        world.place_robot(world.learner, 0.0, 0.0, 0.0)
        world.place_ball(0.0, half_width + r + gap, 0.0, -7.65)
        speeds = []
        for _ in range(4):
            world.step(0.0, 0.0)
            speeds.append(math.hypot(*world.ball.velocity))
        assert world.ball.position.y > 0.0  # bounced off, not through
        fastest.append(max(speeds))
    assert max(fastest) < 7.65, fastest


# --- perception ------------------------------------------------------------------------------


def test_nearest_inside_projects_onto_the_field_or_a_goal_box() -> None:
    f = WorldConfig().field
    assert f.nearest_inside(1.0, 2.0) == (1.0, 2.0)
    assert f.nearest_inside(1.0, 2.9) == (1.0, 2.5)                   # behind a side wall
    assert f.nearest_inside(5.3, 0.4) == (5.0, 0.4)                   # behind the goal's back
    assert f.nearest_inside(4.8, 1.6) == pytest.approx((4.5, 1.6))    # behind an end wall
    assert f.nearest_inside(4.7, 1.05) == pytest.approx((4.7, 1.0))   # in the goal's side
    assert f.nearest_inside(-6.0, -4.0) == (-4.5, -2.5)               # beyond a corner


def test_a_ball_at_a_wall_is_seen_on_the_field_however_noisy() -> None:
    """The world model keeps a noisy ball estimate within the walls, as a robot's does.

    A ball against the side wall 4 m away: the noise (0.1 m there) spreads the estimates.
    """
    world = empty_world(seed=7)
    f, r = world.config.field, world.config.ball.radius
    world.place_robot(world.learner, -2.0, f.half_width - 4.0, math.pi / 2)
    world.place_ball(-2.0, f.half_width - r)
    seen = []
    for _ in range(300):
        model = world.step(0.0, 0.0)
        assert model.ball_visible and f.inside(model.ball_x, model.ball_y)
        seen.append((model.ball_x, model.ball_y))
    xs, ys = np.array(seen).T
    assert xs.std() > 0.05 and np.mean(ys == f.half_width) > 0.05  # noisy; some clipped

def test_ball_behind_is_not_seen_ball_ahead_in_range_is() -> None:
    world = empty_world()
    world.place_ball(-2.0, 0.0)
    assert not world.step(0.0, 0.0).ball_visible
    world.place_ball(2.0, 0.3)
    model = world.step(0.0, 0.0)
    assert model.ball_visible
    assert (model.ball_x, model.ball_y) == pytest.approx((2.0, 0.3), abs=0.25)
    world.place_ball(4.4, 0.0)  # ahead, but beyond... no: 4.4 m is in range
    assert world.step(0.0, 0.0).ball_visible
    world.place_robot(world.learner, -4.0, 0.0, 0.0)
    world.place_ball(3.0, 0.0)  # 7 m ahead: beyond the camera's range
    assert not world.step(0.0, 0.0).ball_visible


def test_field_of_view_geometry() -> None:
    s = SensorConfig()
    edge = s.ball_fov / 2
    assert in_view(0, 0, 0, math.cos(edge - 0.01), math.sin(edge - 0.01), s.ball_fov, 5.0)
    assert not in_view(0, 0, 0, math.cos(edge + 0.01), math.sin(edge + 0.01), s.ball_fov, 5.0)
    assert egocentric(1.0, 1.0, math.pi / 2, 1.0, 3.0) == pytest.approx((2.0, 0.0))


@pytest.mark.parametrize(('angle', 'wrapped'), [
    (0.0, 0.0), (math.pi, math.pi), (-math.pi, math.pi), (3 * math.pi, math.pi),
    (math.tau + 0.5, 0.5), (-math.tau - 0.5, -0.5)])
def test_wrap_angle(angle: float, wrapped: float) -> None:
    assert wrap_angle(angle) == pytest.approx(wrapped)


def test_opponents_are_seen_only_in_the_scanner_view() -> None:
    world = World(seed=4)
    reset(world, 'goalkeeper')
    keeper = world.opponents[0]
    kx, ky, _ = keeper.pose
    world.place_robot(world.learner, kx - 3.0, ky, 0.0)
    model = world.step(0.0, 0.0)
    assert len(model.opponents) == 1
    assert (model.opponents[0].x, model.opponents[0].y) == pytest.approx((kx, ky), abs=0.3)
    world.place_robot(world.learner, kx - 3.0, ky, math.pi)
    assert world.step(0.0, 0.0).opponents == []


def test_noise_has_the_configured_spread() -> None:
    world = empty_world(seed=9)
    xs = np.array([world.step(0.0, 0.0).x for _ in range(2000)])
    assert xs.std() == pytest.approx(world.config.sensor.pose_sigma, rel=0.1)


# --- seeding and scenarios -------------------------------------------------------------------

def run_game(seed: int, cycles: int = 1000) -> list:
    world = World(seed=seed)
    player = HandCodedPlayer(world.config.field, world.config.robot)
    model = reset(world, 'handcoded')
    models = [model]
    for _ in range(cycles):
        model = reset(world, 'handcoded', world.done) if world.done else world.step(*player(model))
        models.append(model)
    return models


def test_same_seed_same_world_models_different_seed_differs() -> None:
    assert run_game(11) == run_game(11)
    assert run_game(11, 50) != run_game(12, 50)


@pytest.mark.parametrize('name', list(SCENARIOS))
def test_scenarios_place_a_valid_start(name: str) -> None:
    for seed in range(25):
        world = World(seed=seed)
        model = reset(world, name)
        f, r = world.config.field, world.config.robot.radius
        for robot in (world.learner, *world.opponents):
            x, y, _ = robot.pose
            assert f.inside(x, y, margin=-r + 0.2)
        assert f.inside(*world.ball.position)
        assert world.done is None and model.episode == 1
        assert world.episode_timeout == SCENARIOS[name].timeout
        if name in {'approachBall', 'approachBallNearKeeper', 'approachBallLoose'}:
            assert model.ball_visible or world.step(0.0, 0.0).ball_visible
        if name in {'turnBall', 'turnBallInDomain', 'dribbleBall', 'dribbleBallNear',
                    'shootGoal', 'shootGoalUnderWay', 'shootAway', 'shootAwayFacingAnywhere'}:
            assert model.ball_in_fingers
        if name in {'freeFromStall', 'freeFromStallAtKeeper', 'freeFromStallBlocked',
                    'freeFromStallPinned'}:
            assert model.stalled
        if name == 'shootAway':  # the own goal behind: the learned clearance's domain
            rx, ry, heading = world.learner.pose
            away = math.atan2(ry, rx + f.half_length)
            assert abs(wrap_angle(heading - away)) <= math.pi / 2


def test_the_turn_starts_from_behind_and_its_variant_anywhere_in_its_domain() -> None:
    """The turn's scenario starts past 90 degrees off the goal, its variant's from 10."""
    behind, domain = World(seed=3), World(seed=3)
    off_goal: dict[str, list[float]] = {'turnBall': [], 'turnBallInDomain': []}
    for _ in range(300):
        for name, world in (('turnBall', behind), ('turnBallInDomain', domain)):
            reset(world, name)
            x, y, heading = world.learner.pose
            goal = math.atan2(-y, world.config.field.half_length - x)
            off_goal[name].append(abs(wrap_angle(heading - goal)))
        assert behind.learner.pose[:2] == domain.learner.pose[:2]
    assert min(off_goal['turnBall']) >= TURN_FROM_BEHIND[0] - 1e-9
    assert TURN_DOMAIN[0] - 1e-9 <= min(off_goal['turnBallInDomain']) < math.radians(15)
    assert 0.35 < np.mean(np.array(off_goal['turnBallInDomain']) < math.pi / 2) < 0.6


def test_a_robot_carrying_the_ball_loses_it_braking_and_keeps_it_driving_on() -> None:
    """Why shootGoal can drive on: the ball rolls on out of the fingers of a robot that brakes."""
    world = World(seed=0)
    assert all(carried(world, 0.2, [0.0] * 6))
    for v0 in (0.4, 0.6):
        assert not any(carried(world, v0, [0.0] * 6)[3:]), v0
        assert all(carried(world, v0, [v0] * 6)), v0


def test_a_shot_under_way_starts_at_the_arrival_speeds_and_the_shot_at_rest() -> None:
    world = World(seed=0)
    speeds = []
    for _ in range(40):
        reset(world, 'shootGoalUnderWay')
        speeds.append(world.learner.v)
    assert 0.0 <= min(speeds) < 0.2 and 0.6 < max(speeds) <= 0.8
    for _ in range(5):
        reset(world, 'shootGoal')
        assert world.learner.v == 0.0


def test_the_near_keeper_approach_puts_the_ball_by_the_keeper_in_about_half_the_starts() -> None:
    """Where the blind approach stalled in the game: a still ball within 0.9 m of the keeper."""
    world, near = World(seed=0), 0
    for _ in range(200):
        reset(world, 'approachBallNearKeeper')
        if world.opponents:
            (kx, ky, _), (bx, by) = world.opponents[0].pose, world.ball.position
            assert math.hypot(bx - kx, by - ky) <= NEAR_KEEPER
            assert tuple(world.ball.velocity) == (0.0, 0.0)
            near += 1
    assert 80 <= near <= 120


def test_a_run_in_presses_a_robot_against_a_wall_and_counts_no_cycle() -> None:
    world = empty_world()
    f, rc = world.config.field, world.config.robot
    world.place_robot(world.learner, f.half_length - 1.0, 0.0, 0.0)
    cycle, time = world.cycle, world.time
    assert world.press(world.learner, rc.max_v, 30)
    x, _, _ = world.learner.pose
    assert world.learner.stalled and x > f.half_length - 0.5
    assert (world.cycle, world.time) == (cycle, time)
    world.place_robot(world.learner, -3.0, 0.0, 0.0)
    assert not world.press(world.learner, rc.max_v, 5)  # 5 cycles from a wall 7 m off


def test_the_keeper_stall_presses_the_learner_into_the_keeper_in_about_half_the_starts() -> None:
    """Where freeFromStall stalls in the game, in front of the goal: driving on stays stalled."""
    world, at_keeper, held = World(seed=0), 0, 0
    r = world.config.robot.radius
    for _ in range(200):
        cycle = world.cycle
        model = reset(world, 'freeFromStallAtKeeper')
        assert model.stalled and model.cycle == cycle + 1  # the run-in counts no cycle
        if not world.opponents:
            continue
        (kx, ky, _), (x, y, _) = world.opponents[0].pose, world.learner.pose
        assert math.hypot(x - kx, y - ky) < 2 * r
        at_keeper += 1
        for _ in range(5):
            model = world.step(world.config.robot.max_v, 0.0)
        held += model.stalled
    assert 80 <= at_keeper <= 120
    assert held >= 0.9 * at_keeper  # pressed, not placed: a placed robot slid off 4 times in 5


def test_the_blocked_keeper_stall_leaves_the_ball_behind_the_keeper_in_most_of_them() -> None:
    """Where the game's stalls in front of the goal are: the keeper between robot and ball."""
    world, at_keeper, behind = World(seed=1), 0, 0
    for _ in range(200):
        model = reset(world, 'freeFromStallBlocked')
        assert model.stalled and world.done is None and tuple(world.ball.velocity) == (0.0, 0.0)
        if not world.opponents:
            continue
        at_keeper += 1
        (kx, ky, _), (x, y, _), (bx, by) = (world.opponents[0].pose, world.learner.pose,
                                            world.ball.position)
        beyond = (bx - kx) * (kx - x) + (by - ky) * (ky - y) > 0  # seen from the robot
        behind += beyond and math.hypot(bx - kx, by - ky) <= BEHIND_DISTANCE[1]
    assert 80 <= at_keeper <= 120
    assert abs(behind / at_keeper - BALL_BEHIND_SHARE) < 0.15


def test_the_pinned_keeper_stall_holds_the_ball_against_the_keeper_in_some_of_them() -> None:
    """The game's pinned shots in front of the goal: the ball held, the keeper straight ahead."""
    world, at_keeper, held = World(seed=2), 0, 0
    for _ in range(200):
        model = reset(world, 'freeFromStallPinned')
        assert model.stalled and world.done is None
        if not world.opponents:
            continue
        at_keeper += 1
        if not model.ball_in_fingers:
            continue
        held += 1
        (kx, ky, _), (x, y, theta), (bx, by) = (world.opponents[0].pose, world.learner.pose,
                                                world.ball.position)
        assert abs(wrap_angle(math.atan2(ky - y, kx - x) - theta)) < 0.5  # the keeper ahead
        assert math.hypot(kx - bx, ky - by) < 0.6  # the ball against it
    assert 80 <= at_keeper <= 120
    assert abs(held / at_keeper - PINNED_SHARE) < 0.15


def test_a_loose_ball_rolls_on_just_ahead_of_the_fingers_of_a_slowing_robot() -> None:
    """Where approachBall mostly starts in the game: the ball just out of the fingers."""
    world = World(seed=0)
    for _ in range(100):
        world.clear_opponents()
        approach_loose_ball(world)
        model = world.start_episode()
        (x, y, theta), (bx, by) = world.learner.pose, world.ball.position
        vx, vy = world.ball.velocity
        assert LOOSE_DISTANCE[0] <= math.hypot(bx - x, by - y) <= LOOSE_DISTANCE[1]
        assert abs(wrap_angle(math.atan2(by - y, bx - x) - theta)) <= LOOSE_BEARING
        assert LOOSE_ROLL[0] <= math.hypot(vx, vy) <= LOOSE_ROLL[1]
        assert abs(wrap_angle(math.atan2(vy, vx) - theta)) <= LOOSE_BEARING
        assert LOOSE_DRIVE[0] <= world.learner.v <= LOOSE_DRIVE[1]
        assert model.ball_visible and not model.ball_in_fingers


def test_the_loose_approach_starts_with_a_loose_ball_in_about_half_its_executions() -> None:
    world, loose = World(seed=0), 0
    for _ in range(200):
        reset(world, 'approachBallLoose')
        (x, y, theta), (bx, by) = world.learner.pose, world.ball.position
        vx, vy = world.ball.velocity
        loose += (math.hypot(bx - x, by - y) <= LOOSE_DISTANCE[1]
                  and LOOSE_ROLL[0] <= math.hypot(vx, vy) <= LOOSE_ROLL[1]
                  and abs(wrap_angle(math.atan2(vy, vx) - theta)) <= LOOSE_BEARING)
    assert 80 <= loose <= 120


def test_episode_ends_by_timeout() -> None:
    world = World(seed=0)
    reset(world, 'freeFromStall')
    cycles = 0
    while world.done is None:
        world.step(0.0, 0.0)
        cycles += 1
    assert world.done == EpisodeEnd.TIMEOUT
    assert cycles == round(SCENARIOS['freeFromStall'].timeout / CYCLE_DT)
    assert reset(world, 'freeFromStall', world.done).last_episode_end == EpisodeEnd.TIMEOUT


def test_hand_coded_player_scores_against_the_static_goalkeeper() -> None:
    world = World(seed=21)
    player = HandCodedPlayer(world.config.field, world.config.robot)
    ends = Counter()
    for _ in range(20):
        model = reset(world, 'goalkeeper')
        while world.done is None:
            model = world.step(*player(model))
        ends[world.done] += 1
    assert ends[EpisodeEnd.GOAL_FOR] > 10
    assert ends[EpisodeEnd.GOAL_AGAINST] == 0


def test_hand_coded_opponent_sees_the_game_in_its_own_frame() -> None:
    world = World(seed=3)
    reset(world, 'handcoded')
    player = world.opponents[0]
    px, py, ptheta = player.pose
    world.step(0.0, 0.0)  # the player's world model is taken at the start of the cycle
    own = player.last_model
    assert (own.x, own.y) == pytest.approx((-px, -py), abs=0.2)
    assert wrap_angle(own.theta - (ptheta + math.pi)) == pytest.approx(0.0, abs=0.1)


def test_slowed_opponent_keeps_to_its_speed_factor() -> None:
    config = WorldConfig()
    world = World(replace(config, opponents=replace(config.opponents, player_speed_factor=0.25)),
                  seed=1)
    reset(world, 'handcoded')
    player = world.opponents[0]
    top = 0.0
    for _ in range(100):
        world.step(0.0, 0.0)
        top = max(top, abs(player.measured_v))
    assert 0.1 < top <= 0.25 * config.robot.max_v + 0.05
