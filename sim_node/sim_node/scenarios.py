"""Scenarios: how an episode starts.

Each places the learner, the ball and any opponents from the world's seeded generator, and sets
the episode's time limit.

One static training scenario per skill (the paper pre-trains skills alone in simple
situations), the game against a static goalkeeper, and the game against the hand-coded player.
An episode ends with a goal for, a goal against, or the timeout (the world reports which).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

from sim_node.handcoded import HandCodedPlayer
from sim_node.perception import in_view
from sim_node.world import World
from worldmodel_node.model import EpisodeEnd, OpponentRole, WorldModel

_MAX_TRIES = 1000


@dataclass(frozen=True)
class Scenario:
    """A named way to start an episode."""

    name: str
    description: str
    timeout: float
    """Simulated seconds until the episode ends by timeout."""
    place: Callable[[World], None]
    """Puts everything on the field, drawing only from ``world.rng``."""


def _uniform(world: World, low: float, high: float) -> float:
    return float(world.rng.uniform(low, high))


def _free_pose(world: World, x_range: tuple[float, float],
               keep_clear: list[tuple[float, float, float]],
               theta: float | None = None) -> tuple[float, float, float]:
    """A robot pose inside ``x_range`` whose footprint keeps clear of (x, y, radius) circles."""
    f, r = world.config.field, world.config.robot.radius
    for _ in range(_MAX_TRIES):
        x = _uniform(world, max(x_range[0], -f.half_length + r),
                     min(x_range[1], f.half_length - r))
        y = _uniform(world, -f.half_width + r, f.half_width - r)
        if all(math.hypot(x - cx, y - cy) > r + cr for cx, cy, cr in keep_clear):
            return x, y, _uniform(world, -math.pi, math.pi) if theta is None else theta
    raise RuntimeError(f'no free pose in x {x_range} after {_MAX_TRIES} tries')


def _ball_margin(world: World) -> float:
    """How far a placed ball's centre keeps from the walls, metres (the ball 5 cm clear)."""
    return world.config.ball.radius + 0.05


def _ball_fits(world: World, bx: float, by: float) -> bool:
    """A ball centred at (bx, by) keeps ``_ball_margin`` from the walls."""
    f, margin = world.config.field, _ball_margin(world)
    return abs(bx) <= f.half_length - margin and abs(by) <= f.half_width - margin


def _ball_spot(world: World, x_range: tuple[float, float]) -> tuple[float, float]:
    f, margin = world.config.field, _ball_margin(world)
    return (_uniform(world, max(x_range[0], -f.half_length + margin),
                     min(x_range[1], f.half_length - margin)),
            _uniform(world, -f.half_width + margin, f.half_width - margin))


def _goal_angle(world: World, x: float, y: float) -> float:
    return math.atan2(-y, world.config.field.half_length - x)


ARRIVAL_SPEED = (0.0, 0.8)
"""Speeds (m/s) at which a robot that just got the ball may still be driving: scenarios of
skills that take over from approachBall start anywhere in this range (measured in the game:
approachBall hands over at up to about 0.8 m/s)."""


def _ball_with_learner(world: World, x_range: tuple[float, float],
                       heading: Callable[[float, float], float],
                       speed: tuple[float, float] = (0.0, 0.0)) -> None:
    """Learner somewhere in ``x_range`` with the ball between its fingers.

    It drives straight ahead at a speed drawn from ``speed`` (m/s), the ball rolling along.
    """
    x, y, _ = _free_pose(world, x_range, [], theta=0.0)
    _carry(world, x, y, heading(x, y), speed)


def _carry(world: World, x: float, y: float, theta: float,
           speed: tuple[float, float]) -> None:
    """The learner at a pose, the ball between its fingers, both driving ahead.

    The speed is drawn from ``speed`` (m/s). At rest nothing is drawn and the ball is placed
    without a velocity, so at-rest scenarios keep their random streams and starts.
    """
    if speed[1] <= 0:
        world.place_robot(world.learner, x, y, theta)
        world.place_ball(*world.ball_in_front(world.learner))
        return
    v = _uniform(world, *speed)
    world.place_robot(world.learner, x, y, theta, v)
    world.place_ball(*world.ball_in_front(world.learner), v * math.cos(theta),
                     v * math.sin(theta))


def _place_goalkeeper(world: World) -> tuple[float, float, float]:
    o = world.config.opponents
    x, y = _uniform(world, *o.goalkeeper_x), _uniform(world, *o.goalkeeper_y)
    keeper = world.add_opponent(OpponentRole.GOALKEEPER)
    world.place_robot(keeper, x, y, math.pi)
    return x, y, world.config.robot.radius


ROLLING_BALL = 1.0
"""Fastest ball (m/s) approachBall's scenario starts with: in the game it takes over loose balls
that still roll (after a kick, a bounce, a lost dribble)."""


def _learner_seeing(world: World, bx: float, by: float,
                    keep_clear: list[tuple[float, float, float]]) -> bool:
    """Place the learner anywhere clear of ``keep_clear`` with (bx, by) well in view, driving.

    At a hand-over speed (``ARRIVAL_SPEED``); False, nothing placed, when the pose drawn does
    not see the spot.
    """
    s = world.config.sensor
    x, y, theta = _free_pose(world, (-4.5, 4.5), keep_clear)
    if not in_view(x, y, theta, bx, by, s.ball_fov * 0.9, s.ball_range):
        return False
    world.place_robot(world.learner, x, y, theta, _uniform(world, *ARRIVAL_SPEED))
    return True


def approach_ball(world: World) -> None:
    """A ball in view, from just clear of the fingers to the camera's range.

    As the game hands it over: the ball may still roll (up to ``ROLLING_BALL``) and the
    learner may still be driving (``ARRIVAL_SPEED``).
    """
    for _ in range(_MAX_TRIES):
        bx, by = _ball_spot(world, (-4.5, 4.5))
        if _learner_seeing(world, bx, by, [(bx, by, 0.1)]):
            speed, direction = _uniform(world, 0.0, ROLLING_BALL), _uniform(world, -math.pi,
                                                                              math.pi)
            world.place_ball(bx, by, speed * math.cos(direction), speed * math.sin(direction))
            return
    raise RuntimeError('approachBall: no placement with the ball in view')


LOOSE_SHARE = 0.5
"""Share of ``approach_ball_or_loose``'s executions that start with a loose ball at the fingers."""
LOOSE_DISTANCE = (0.40, 0.55)
"""Centre-to-centre distance (m) of a ball that just left the fingers: held it is 0.335 m away,
in the fingers up to 0.39. In the goalkeeper game (hand-coded choice, seed 0) 2 of 3 of
approachBall's executions start so: the 5-95 % of what they see are 0.34-0.47 m."""
LOOSE_BEARING = math.radians(15.0)
"""Largest bearing of a loose ball (the game's 5-95 %: -14 to +10 degrees)."""
LOOSE_ROLL = (0.1, 0.4)
"""Speeds (m/s) of a loose ball rolling on ahead (the game's 5-95 %: 0.2-0.4 m/s, away from the
robot: a turn or a clearance that lost it)."""
LOOSE_DRIVE = (0.0, 0.3)
"""Speeds (m/s) of a robot that just lost the ball (the game's 5-95 %: 0-0.26)."""


def approach_loose_ball(world: World) -> None:
    """A ball that just left the fingers, rolling on ahead of a robot that is slowing down.

    Where approachBall mostly starts in the game (after a turn or a clearance lost the ball),
    and where an approach that only learned from afar crept where the hand-coded one takes one
    cycle.
    """
    for _ in range(_MAX_TRIES):
        x, y, theta = _free_pose(world, (-4.5, 4.5), [])
        dist = _uniform(world, *LOOSE_DISTANCE)
        bearing = theta + _uniform(world, -LOOSE_BEARING, LOOSE_BEARING)
        bx, by = x + dist * math.cos(bearing), y + dist * math.sin(bearing)
        if not _ball_fits(world, bx, by):
            continue
        world.place_robot(world.learner, x, y, theta, _uniform(world, *LOOSE_DRIVE))
        speed = _uniform(world, *LOOSE_ROLL)
        heading = theta + _uniform(world, -LOOSE_BEARING, LOOSE_BEARING)
        world.place_ball(bx, by, speed * math.cos(heading), speed * math.sin(heading))
        return
    raise RuntimeError('approachBallLoose: no placement with the ball inside the field')


def approach_ball_or_loose(world: World) -> None:
    """``approach_ball``, or in ``LOOSE_SHARE`` of the executions ``approach_loose_ball``."""
    if world.rng.random() < LOOSE_SHARE:
        approach_loose_ball(world)
    else:
        approach_ball(world)


NEAR_KEEPER = 0.9
"""Farthest a ball is placed from the goalkeeper's centre in ``approach_ball_near_keeper``, m:
in the goalkeeper game 127 of the blind approach's 144 stalls (seed 0) were this close."""
NEAR_KEEPER_SHARE = 0.5
"""Share of ``approach_ball_near_keeper``'s executions with the keeper near the ball."""


def approach_ball_near_keeper(world: World) -> None:
    """``approach_ball``, or in half the executions a still ball near a static goalkeeper.

    There the ball lies just clear of the keeper to ``NEAR_KEEPER`` from its centre, the
    learner anywhere with it in view: the situations where the game's approach stalls.
    """
    if world.rng.random() >= NEAR_KEEPER_SHARE:
        approach_ball(world)
        return
    keeper = kx, ky, kr = _place_goalkeeper(world)
    for _ in range(_MAX_TRIES):
        dist = _uniform(world, kr + _ball_margin(world), NEAR_KEEPER)
        direction = _uniform(world, -math.pi, math.pi)
        bx, by = kx + dist * math.cos(direction), ky + dist * math.sin(direction)
        if not _ball_fits(world, bx, by):
            continue
        if _learner_seeing(world, bx, by, [keeper, (bx, by, 0.1)]):
            world.place_ball(bx, by)
            return
    raise RuntimeError('approachBallNearKeeper: no placement with the ball in view')


def search_ball(world: World) -> None:
    """A still ball out of the camera's view."""
    s = world.config.sensor
    for _ in range(_MAX_TRIES):
        bx, by = _ball_spot(world, (-4.5, 4.5))
        x, y, theta = _free_pose(world, (-4.5, 4.5), [(bx, by, 0.5)])
        if not in_view(x, y, theta, bx, by, s.ball_fov, s.ball_range):
            world.place_robot(world.learner, x, y, theta)
            world.place_ball(bx, by)
            return
    raise RuntimeError('searchBall: no placement with the ball out of view')


TURN_FROM_BEHIND = (math.pi / 2, math.pi)
"""How far from the goal (radians, either way) turnBall's scenario starts the learner facing."""
TURN_DOMAIN = (math.radians(10.0), math.pi)
"""The same across the whole of turnBall's domain, which begins where its goal ends (10
degrees, learner_node's ``AIMED``): the game hands it the ball anywhere in it (under the
hand-coded choice, seed 6 of the skills experiment, 184 of its 353 executions began less than
90 degrees off)."""


def turn_ball(world: World) -> None:
    """Ball between the fingers, the learner facing more than 90 degrees away from the goal."""
    _turn(world, TURN_FROM_BEHIND, (0.0, 0.0))


def turn_ball_in_domain(world: World) -> None:
    """``turn_ball`` facing anywhere in turnBall's domain (``TURN_DOMAIN``), with the same poses.

    The scenario of ``TURN_IN_DOMAIN`` (learner_node's skill variants), tried and not adopted:
    pre-trained from behind only, the turn of some seeds goes the long way round from near aims,
    which this mends without a measurable gain in the game.
    """
    _turn(world, TURN_DOMAIN, (0.0, 0.0))


def turn_ball_under_way(world: World) -> None:
    """``turn_ball`` with the robot driving at a hand-over speed (``ARRIVAL_SPEED``).

    The scenario of ``TURN_DRIVES_ON`` (learner_node's skills): in the game approachBall hands
    turnBall the ball at a median 0.45 m/s, where braking to the turn's 0.3 m/s loses it.
    """
    _turn(world, TURN_FROM_BEHIND, ARRIVAL_SPEED)


def _turn(world: World, off_goal: tuple[float, float], speed: tuple[float, float]) -> None:
    def heading(x: float, y: float) -> float:
        offset = _uniform(world, *off_goal) * (1 if world.rng.random() < 0.5 else -1)
        return _goal_angle(world, x, y) + offset
    _ball_with_learner(world, (-2.0, 2.5), heading, speed)


DRIBBLE_X = (-3.0, 1.0)
"""Where dribbleBall's scenario starts (field x, m): 3.5 to 7.5 m from the goal on its axis.
Under the hand-coded choice the game hands dribbleBall over 3.2 to 7.9 m out (5th to 95th
percentile, 800 executions), a quarter of them beyond 6.5 m."""
DRIBBLE_X_NEAR = (-2.0, 1.0)
"""The scenario's start before it covered the game's far hand-overs (3.5 to 6.5 m)."""


def _dribble(world: World, x_range: tuple[float, float]) -> None:
    def heading(x: float, y: float) -> float:
        return _goal_angle(world, x, y) + _uniform(world, -math.pi / 6, math.pi / 6)
    _ball_with_learner(world, x_range, heading, ARRIVAL_SPEED)


def dribble_ball(world: World) -> None:
    """Ball between the fingers, 3.5 to 7.5 m from the goal, facing it within 30 degrees.

    The target is a shot position: shooting distance (3 m) of the goal, aimed; the robot may
    still be under way.
    """
    _dribble(world, DRIBBLE_X)


def dribble_ball_near(world: World) -> None:
    """The old scenario of dribbleBall, 3.5 to 6.5 m from the goal (the ablation's)."""
    _dribble(world, DRIBBLE_X_NEAR)


SHOT_DISTANCE = (1.5, 4.0)
"""Distances from the goal's centre (m) of shootGoal's scenario: where shooting is an option."""


def shoot_goal(world: World) -> None:
    """Ball between the fingers 1.5 to 4 m in front of the goal, a static goalkeeper in it.

    Facing the goal within 45 degrees, at rest: the scenario of the shot before it could drive
    on (the ablation's ``shoot_at_rest``), and the at-rest half of the shot's tests.
    """
    _shot(world, (0.0, 0.0))


def shoot_goal_under_way(world: World) -> None:
    """The shot's scenario: ``shoot_goal`` with the robot driving at a hand-over speed.

    ``ARRIVAL_SPEED``: in the game half of shootGoal's executions start at 0.4 m/s or more,
    where braking loses the ball (the hand-coded shot, which brakes, scores 28 % here), so the
    shot sees its speed and may drive on with the ball.
    """
    _shot(world, ARRIVAL_SPEED)


def _shot(world: World, speed: tuple[float, float]) -> None:
    keeper = _place_goalkeeper(world)
    f = world.config.field
    for _ in range(_MAX_TRIES):
        dist, bearing = _uniform(world, *SHOT_DISTANCE), _uniform(world, -0.8, 0.8)
        x, y = f.half_length - dist * math.cos(bearing), -dist * math.sin(bearing)
        room = world.config.robot.radius + 0.1
        if (abs(y) < f.half_width - room
                and math.hypot(x - keeper[0], y - keeper[1]) > 2 * keeper[2] + 0.3):
            theta = _goal_angle(world, x, y) + _uniform(world, -math.pi / 4, math.pi / 4)
            _carry(world, x, y, theta, speed)
            return
    raise RuntimeError('shootGoal: no placement clear of the goalkeeper')


CLEARANCE_X = (-4.2, -2.8)
"""Where shootAway's scenarios start (field x, m): 0.3 to 1.7 m in front of the own goal."""


def shoot_away(world: World) -> None:
    """Ball between the fingers near the own goal, the own goal behind: clear it.

    The heading is within 90 degrees of straight away from the own goal's centre, where a kick
    takes the ball farther from it (the learned clearance's domain). Turning round from facing
    the own goal is turnBall's.
    """
    def heading(x: float, y: float) -> float:
        away = math.atan2(y, x + world.config.field.half_length)
        return away + _uniform(world, -math.pi / 2, math.pi / 2)

    _ball_with_learner(world, CLEARANCE_X, heading)


def shoot_away_facing_anywhere(world: World) -> None:
    """The old scenario of shootAway, any heading (the ablation's ``clear_facing_anywhere``)."""
    _ball_with_learner(world, CLEARANCE_X, lambda x, y: _uniform(world, -math.pi, math.pi))


def free_from_stall(world: World) -> None:
    """The learner pressed against a side wall, facing it."""
    f, rc = world.config.field, world.config.robot
    side = 1.0 if world.rng.random() < 0.5 else -1.0
    theta = side * math.pi / 2 + _uniform(world, -0.3, 0.3)
    tip, outer = rc.front + rc.finger_length, rc.cavity_width / 2 + rc.finger_width
    corners = [(rc.front, rc.width / 2), (-rc.front, rc.width / 2), (tip, outer)]
    # How far the footprint reaches towards the wall, so that it just touches it.
    reach = max(side * (cx * math.sin(theta) + sy * cy * math.cos(theta))
                for cx, cy in corners for sy in (1.0, -1.0))
    x = _uniform(world, -f.half_length + 1.0, f.half_length - 1.0)
    world.place_robot(world.learner, x, side * (f.half_width - reach - 0.005), theta)
    world.learner.stalled = True  # it has been pushing: the episode starts in the stall
    bx, by = _ball_spot(world, (-4.0, 4.0))
    world.place_ball(bx, -side * abs(by))


KEEPER_STALL_SHARE = 0.5
"""Share of ``free_from_stall_or_keeper``'s executions pressed into the goalkeeper."""
PRESS_GAP = (0.05, 0.4)
"""How far beyond the touch of the robots' bounding circles a run-in at the keeper starts, m."""
PRESS_BEARING = 1.2
"""Largest bearing of the keeper's centre from the learner's heading as a run-in starts, rad."""
PRESS_CYCLES = 20
"""Cycles of a run-in at full speed; a pose that slid past the keeper (or stalled elsewhere, at
the goal's wall behind it) is drawn again."""
BALL_BEHIND_SHARE = 0.7
"""Share of the run-ins at the keeper with the ball behind it, where the way to the ball is
blocked: in fig1's game (seeds 0-1, last 100 episodes) 49 of 75 stalls began so, the ball
stopped between the keeper and its goal line."""
BEHIND_DISTANCE = (0.47, 0.9)
"""Distance (m) of the ball behind the keeper from the keeper's centre (0.47: clear of its
corners)."""
BEHIND_SPREAD = 0.8
"""Largest angle (rad) between the run-in's line to the keeper and the keeper's to the ball."""


def _ball_behind(world: World, kx: float, ky: float,
                 towards: float) -> tuple[float, float] | None:
    """A spot behind the keeper seen from a run-in along ``towards`` (rad); None if off the field.

    It may lie on the goal line, not over it, as the game leaves balls the keeper stopped.
    """
    f, margin = world.config.field, _ball_margin(world)
    d = _uniform(world, *BEHIND_DISTANCE)
    a = towards + _uniform(world, -BEHIND_SPREAD, BEHIND_SPREAD)
    bx, by = kx + d * math.cos(a), ky + d * math.sin(a)
    on_line = abs(by) <= f.half_goal - margin and bx <= f.half_length
    return (bx, by) if _ball_fits(world, bx, by) or on_line else None


PINNED_SHARE = 0.4
"""Share of ``free_from_stall_or_pinned``'s run-ins at the keeper made with the ball between the
fingers, pinned against the keeper at the end: in fig1's game the shots and turns so pinned in
front of the goal took 4 of the 5 timeouts (seeds 0-1, last 100 episodes)."""
PINNED_BEARING = 0.15
"""Largest bearing of the keeper's centre from the learner's heading as a pinned run-in
starts, rad: the ball driven straight into the keeper, not past it."""
PINNED_SPEED = 0.6
"""Speed of a pinned run-in, as a fraction of the top speed: the hand-coded dribble's, which
keeps the ball in the fingers until it meets the keeper."""


def _stalled_at_keeper(world: World, behind_share: float, pinned_share: float = 0.0) -> None:
    """The learner driven at a static goalkeeper from the field at full speed until it stalls.

    ``World.press`` leaves it pressed against the keeper, as the game's stalls in front of the
    goal come about. In ``pinned_share`` of the executions it drove with the ball between its
    fingers (at ``PINNED_SPEED``), which ends pinned against the keeper; of the others, in
    ``behind_share`` the ball lies behind the keeper, where the robot was driving to, and
    otherwise in the field, out of the way (with shares of 0 nothing more is drawn than before
    there were any).
    """
    kx, ky, kr = _place_goalkeeper(world)
    f, rc = world.config.field, world.config.robot
    with_ball = pinned_share > 0 and world.rng.random() < pinned_share
    behind = not with_ball and behind_share > 0 and world.rng.random() < behind_share
    if not (behind or with_ball):
        world.place_ball(*_ball_spot(world, (-4.0, 1.5)))
    bearing, speed = ((PINNED_BEARING, PINNED_SPEED * rc.max_v) if with_ball
                      else (PRESS_BEARING, rc.max_v))
    for _ in range(_MAX_TRIES):
        towards = _uniform(world, -math.pi / 2, math.pi / 2)
        ball = _ball_behind(world, kx, ky, towards) if behind else None
        dist = kr + rc.radius + _uniform(world, *PRESS_GAP)
        x, y = kx - dist * math.cos(towards), ky - dist * math.sin(towards)
        if (behind and ball is None) or abs(x) > f.half_length - rc.radius \
                or abs(y) > f.half_width - rc.radius:
            continue
        if ball is not None:
            world.place_ball(*ball)
        theta = towards + _uniform(world, -bearing, bearing)
        world.place_robot(world.learner, x, y, theta)
        if with_ball:
            world.place_ball(*world.ball_in_front(world.learner))
        stalled = world.press(world.learner, speed, PRESS_CYCLES)
        lx, ly, _ = world.learner.pose
        at_keeper = math.hypot(lx - kx, ly - ky) < kr + rc.radius
        if stalled and at_keeper and (not with_ball or world.holds_ball(world.learner)):
            return
    raise RuntimeError(f'no stall at the keeper in {_MAX_TRIES} run-ins')


def _at_wall_or_keeper(world: World, behind_share: float, pinned_share: float = 0.0) -> None:
    """``free_from_stall``, or in ``KEEPER_STALL_SHARE`` of the executions at the keeper."""
    if world.rng.random() >= KEEPER_STALL_SHARE:
        free_from_stall(world)
        return
    _stalled_at_keeper(world, behind_share, pinned_share)


def free_from_stall_or_keeper(world: World) -> None:
    """``free_from_stall``, or in ``KEEPER_STALL_SHARE`` of the executions, stalled at the keeper.

    26 of the 29 starts of freeFromStall in the hand-coded game (seeds 0-2) began within 0.8 m
    of the keeper. The ball lies in the field, out of the way.
    """
    _at_wall_or_keeper(world, 0.0)


def free_from_stall_or_blocked(world: World) -> None:
    """``free_from_stall_or_keeper`` with the ball behind the keeper in most keeper stalls.

    In ``BALL_BEHIND_SHARE`` of the stalls at the keeper the keeper blocks the way to the ball,
    as in the game, where getting free is getting round it.
    """
    _at_wall_or_keeper(world, BALL_BEHIND_SHARE)


def free_from_stall_or_pinned(world: World) -> None:
    """``free_from_stall_or_blocked`` with the ball pinned against the keeper in some stalls.

    In ``PINNED_SHARE`` of the stalls at the keeper the robot drove the ball into it: getting
    free is leaving the ball and coming at it from where it is not pushed into the keeper.
    """
    _at_wall_or_keeper(world, BALL_BEHIND_SHARE, PINNED_SHARE)


def goalkeeper_game(world: World) -> None:
    """A static goalkeeper anywhere in front of its goal; learner and ball anywhere."""
    keeper = _place_goalkeeper(world)
    bx, by = _ball_spot(world, (-4.0, 3.0))
    x, y, theta = _free_pose(world, (-4.5, 3.5), [keeper, (bx, by, 0.3)])
    world.place_robot(world.learner, x, y, theta)
    world.place_ball(bx, by)


def handcoded_game(world: World) -> None:
    """The hand-coded player (slowed by its speed factor) against the learner.

    Learner and ball in the learner's half, the player in its own.
    """
    o, f = world.config.opponents, world.config.field
    player = world.add_opponent(OpponentRole.FIELD_PLAYER,
                                controller=HandCodedPlayer(f, world.config.robot),
                                speed_factor=o.player_speed_factor)
    bx, by = _ball_spot(world, (-4.0, -0.5))
    x, y, theta = _free_pose(world, (-4.2, 0.0), [(bx, by, 0.3)])
    world.place_robot(world.learner, x, y, theta)
    world.place_ball(bx, by)
    px, py, ptheta = _free_pose(world, (1.0, 4.2), [(x, y, world.config.robot.radius)])
    world.place_robot(player, px, py, ptheta)


SCENARIOS: dict[str, Scenario] = {s.name: s for s in (
    Scenario('approachBall', 'approach a still ball in view', 20.0, approach_ball),
    Scenario('approachBallNearKeeper', 'approach a ball in view, in half the executions one '
             'near a static goalkeeper', 20.0, approach_ball_near_keeper),
    Scenario('approachBallLoose', 'approach a ball in view, in half the executions one that '
             'just left the fingers', 20.0, approach_ball_or_loose),
    Scenario('searchBall', 'find a ball out of view', 30.0, search_ball),
    Scenario('turnBall', 'turn with the ball towards the goal', 15.0, turn_ball),
    Scenario('turnBallInDomain', 'turn with the ball towards the goal, from anywhere 10 to 180 '
             'degrees off', 15.0, turn_ball_in_domain),
    Scenario('turnBallUnderWay', 'turn with the ball towards the goal, handed it under way',
             15.0, turn_ball_under_way),
    Scenario('dribbleBall', 'dribble the ball to a shot position', 25.0, dribble_ball),
    Scenario('dribbleBallNear', 'dribble the ball from at most 6.5 m (the old scenario)', 25.0,
             dribble_ball_near),
    Scenario('shootGoal', 'shoot past a static goalkeeper', 15.0, shoot_goal),
    Scenario('shootGoalUnderWay', 'shoot past a static goalkeeper, handed the ball under way',
             15.0, shoot_goal_under_way),
    Scenario('shootAway', 'clear the ball away from the own goal', 15.0, shoot_away),
    Scenario('shootAwayFacingAnywhere', 'clear the ball away from the own goal, facing '
             'anywhere (the old scenario)', 15.0, shoot_away_facing_anywhere),
    Scenario('freeFromStall', 'get free from a wall', 10.0, free_from_stall),
    Scenario('freeFromStallAtKeeper', 'get free from a wall, in half the executions from the '
             'goalkeeper it was driven into', 10.0, free_from_stall_or_keeper),
    Scenario('freeFromStallBlocked', 'get free from a wall, in half the executions from the '
             'goalkeeper it was driven into, most often with the ball behind it', 10.0,
             free_from_stall_or_blocked),
    Scenario('freeFromStallPinned', 'get free from a wall, in half the executions from the '
             'goalkeeper it was driven into, with the ball pinned against it or behind it',
             10.0, free_from_stall_or_pinned),
    Scenario('goalkeeper', 'game against a static goalkeeper', 60.0, goalkeeper_game),
    Scenario('handcoded', 'game against the hand-coded player', 60.0, handcoded_game),
)}
"""Every scenario by name."""


def reset(world: World, name: str, reason: EpisodeEnd = EpisodeEnd.RESET) -> WorldModel:
    """Start a new episode of a scenario in a world; the first world model of it."""
    if name not in SCENARIOS:
        raise ValueError(f'unknown scenario {name!r}; known: {", ".join(SCENARIOS)}')
    scenario = SCENARIOS[name]
    world.clear_opponents()
    scenario.place(world)
    world.episode_timeout = scenario.timeout
    return world.start_episode(reason)
