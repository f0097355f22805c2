"""The hand-coded player, in the spirit of the CS Freiburg player.

It approaches the ball, turns with it, dribbles towards the goal, and shoots when close and
aligned.

It sees the game only through the learner's features (``worldmodel_node.features``) of its own
world model, so it can drive the learner's robot (the experiments' baseline) as well as an
opponent (whose world model is in the frame of the goal it attacks). Each skill is a function
of the features; they are the hand-coded counterparts of the learned skills.
"""

from __future__ import annotations

import math
from collections.abc import Callable

from sim_node.config import RobotConfig
from worldmodel_node.features import Features, compute_features
from worldmodel_node.field import FieldConfig
from worldmodel_node.geometry import egocentric, wrap_angle
from worldmodel_node.model import WorldModel

Action = tuple[float, float, bool]
"""(v m/s, omega rad/s, kick)."""

SHOOT_DISTANCE = 3.0
"""The player shoots from at most this far from the goal's centre, metres."""
AIM_TOLERANCE = math.radians(4.0)
"""Heading error within which the player counts as aimed, radians."""
POST_MARGIN = 0.3
"""Aim at least this far inside a post, as a fraction of the post-to-centre angle."""
HOLD_TURN = 0.22
"""Fastest turn that keeps the ball between the fingers, as a fraction of the robot's top turn
rate (measured: turning on the spot at 0.2 m/s keeps it up to 0.8 rad/s, loses it at 1.1)."""


def _clip(value: float, limit: float) -> float:
    return max(-limit, min(limit, value))


def aim_angle(f: Features) -> float:
    """Egocentric angle to aim a shot at, radians.

    Inside the posts, on the side the goalkeeper leaves open when one stands between the robot
    and the goal.
    """
    left = f.goal_angle + (1.0 - POST_MARGIN) * (f.goal_left_angle - f.goal_angle)
    right = f.goal_angle + (1.0 - POST_MARGIN) * (f.goal_right_angle - f.goal_angle)
    if f.opp_visible and f.opp_dist < f.goal_dist and right < f.opp_angle < left:
        return left if left - f.opp_angle > f.opp_angle - right else right
    return f.goal_angle


def search_ball(f: Features, robot: RobotConfig) -> Action:
    """Head for the centre spot, from where most of the field is in view; turn there."""
    dist, angle = egocentric(f.x, f.y, f.theta, 0.0, 0.0)
    if dist < 1.0:
        return 0.0, 0.6 * robot.max_omega, False
    v = 0.6 * robot.max_v * max(0.0, math.cos(angle))
    return v, _clip(2.0 * angle, 0.6 * robot.max_omega), False


def approach_ball(f: Features, robot: RobotConfig) -> Action:
    """Drive to the ball so that it enters the cavity between the fingers."""
    v = robot.max_v * max(0.0, math.cos(f.ball_angle)) ** 2 * min(1.0, 0.3 + f.ball_dist / 1.5)
    return v, _clip(3.0 * f.ball_angle, robot.max_omega), False


def turn_ball(f: Features, robot: RobotConfig) -> Action:
    """Turn on the spot with the ball towards the goal, slowly enough to keep it."""
    return 0.2 * robot.max_v, _clip(2.0 * aim_angle(f), HOLD_TURN * robot.max_omega), False


def dribble_ball(f: Features, robot: RobotConfig) -> Action:
    """Push the ball towards the goal, steering gently."""
    return 0.6 * robot.max_v, _clip(1.5 * aim_angle(f), 0.15 * robot.max_omega), False


def shoot_goal(f: Features, robot: RobotConfig) -> Action:
    """Aim between the posts, away from the goalkeeper, and kick once aimed."""
    error = aim_angle(f)
    return 0.0, _clip(2.5 * error, HOLD_TURN * robot.max_omega), abs(error) < AIM_TOLERANCE


def shoot_away(f: Features, robot: RobotConfig) -> Action:
    """Turn away from the own goal and kick the ball clear."""
    away = wrap_angle(f.own_goal_angle + math.pi)
    return (0.1 * robot.max_v, _clip(2.0 * away, HOLD_TURN * robot.max_omega),
            abs(away) < math.radians(30.0))


def free_from_stall(f: Features, robot: RobotConfig) -> Action:
    """Back off and turn, to get loose from a wall or robot."""
    return -0.5 * robot.max_v, 0.5 * robot.max_omega, False


SKILLS: dict[str, Callable[[Features, RobotConfig], Action]] = {
    'shootGoal': shoot_goal,
    'shootAway': shoot_away,
    'dribbleBall': dribble_ball,
    'searchBall': search_ball,
    'turnBall': turn_ball,
    'approachBall': approach_ball,
    'freeFromStall': free_from_stall,
}
"""The hand-coded skills by the paper's names."""


def select_skill(f: Features, applies: Callable[[str, Features], bool] | None = None) -> str:
    """The hand-coded player's choice of skill in a situation.

    ``applies(name, f)`` says whether a skill may be chosen there (None, the hand-coded
    player's own choice: every skill). A rule whose skill may not is passed over and the next
    rule decides; dribbleBall, the last, is chosen when no other is, or where it may not either,
    the first skill that may (freeFromStall with the ball pinned against an opponent, where a
    learned freeFromStall applies unstalled).
    """

    def ok(name: str) -> bool:
        return applies is None or applies(name, f)

    if f.stalled and ok('freeFromStall'):
        return 'freeFromStall'
    if not (f.ball_visible or f.ball_remembered) and ok('searchBall'):
        return 'searchBall'
    if not f.ball_in_fingers and ok('approachBall'):
        return 'approachBall'
    if f.own_goal_dist < 2.0 and ok('shootAway'):
        return 'shootAway'
    if (f.goal_dist < SHOOT_DISTANCE and f.goal_right_angle < 0.0 < f.goal_left_angle
            and ok('shootGoal')):
        return 'shootGoal'
    if abs(aim_angle(f)) > math.radians(20.0) and ok('turnBall'):
        return 'turnBall'
    if ok('dribbleBall'):
        return 'dribbleBall'
    return next((name for name in SKILLS if ok(name)), 'dribbleBall')


class HandCodedPlayer:
    """Drives a robot from its world models: features, then the hand-coded skill choice."""

    def __init__(self, field: FieldConfig, robot: RobotConfig) -> None:
        self.field = field
        self.robot = robot
        self.skill = ''
        """The skill chosen in the last cycle."""

    def __call__(self, model: WorldModel) -> Action:
        """The command for one cycle."""
        f = compute_features(model, self.field)
        self.skill = select_skill(f)
        return SKILLS[self.skill](f, self.robot)
