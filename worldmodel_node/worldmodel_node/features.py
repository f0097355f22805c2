"""The learner's features of a world model, computed in one place.

Egocentric: distances in metres from the robot's centre, angles in radians in (-pi, pi] relative
to its heading (0 straight ahead, positive to the left). The headless trainer, the hand-coded
players and the world-model node all call ``compute_features``; the fields are those of
``soccer_interfaces/WorldState``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from worldmodel_node.bounds import MAX_HEADING, MAX_OMEGA, MAX_SPEED
from worldmodel_node.field import FieldConfig
from worldmodel_node.model import WorldModel

FEATURE_DISTANCE_LIMIT = 100.0
"""No position or distance feature lies farther out than this, metres (any field is smaller)."""
_ANGLES = ('theta', 'ball_angle', 'opp_angle', 'goal_angle', 'goal_left_angle',
           'goal_right_angle', 'own_goal_angle')
_DISTANCES = ('ball_dist', 'opp_dist', 'goal_dist', 'own_goal_dist')
_SPEEDS = ('v', 'ball_vx', 'ball_vy')
_FLOATS = (*_ANGLES, *_DISTANCES, *_SPEEDS, 'omega', 'x', 'y')


@dataclass
class Features:
    """What the learners see of one cycle (see WorldState.msg for every field)."""

    x: float = 0.0
    y: float = 0.0
    theta: float = 0.0
    v: float = 0.0
    omega: float = 0.0
    stalled: bool = False
    ball_in_fingers: bool = False
    kick_ready: bool = False
    ball_visible: bool = False
    ball_remembered: bool = False
    ball_dist: float = 0.0
    ball_angle: float = 0.0
    ball_vx: float = 0.0
    ball_vy: float = 0.0
    opp_visible: bool = False
    opp_dist: float = 0.0
    opp_angle: float = 0.0
    goal_dist: float = 0.0
    goal_angle: float = 0.0
    goal_left_angle: float = 0.0
    goal_right_angle: float = 0.0
    own_goal_dist: float = 0.0
    own_goal_angle: float = 0.0
    goals_for: int = 0
    goals_against: int = 0


def unsound_feature(f: Features) -> str | None:
    """What is wrong with features a learner is about to act on, or None when all are sound.

    Every float must be finite and within its kind's bound (angles, speeds and the turn rate
    as in a world model, ``bounds``; distances and positions within FEATURE_DISTANCE_LIMIT),
    and the goal counters non-negative: a world state marked valid can still carry values no
    world model produces (a foreign publisher, a damaged bag), and a learner must not learn
    from them.
    """
    total = (f.x + f.y + f.theta + f.v + f.omega + f.ball_dist + f.ball_angle + f.ball_vx
             + f.ball_vy + f.opp_dist + f.opp_angle + f.goal_dist + f.goal_angle
             + f.goal_left_angle + f.goal_right_angle + f.own_goal_dist + f.own_goal_angle)
    if not math.isfinite(total):  # one sum for the common case; big finite terms overflow it
        bad = next((n for n in _FLOATS if not math.isfinite(getattr(f, n))), None)
        if bad is not None:
            return f'{bad} is {getattr(f, bad)}'
    if (max(abs(f.theta), abs(f.ball_angle), abs(f.opp_angle), abs(f.goal_angle),
            abs(f.goal_left_angle), abs(f.goal_right_angle), abs(f.own_goal_angle)) > MAX_HEADING
            or min(f.ball_dist, f.opp_dist, f.goal_dist, f.own_goal_dist) < 0.0
            or max(f.ball_dist, f.opp_dist, f.goal_dist, f.own_goal_dist, abs(f.x), abs(f.y))
            > FEATURE_DISTANCE_LIMIT
            or max(abs(f.v), abs(f.ball_vx), abs(f.ball_vy)) > MAX_SPEED
            or abs(f.omega) > MAX_OMEGA):
        return _out_of_bounds(f)
    if f.goals_for < 0 or f.goals_against < 0:
        return f'goals {f.goals_for}:{f.goals_against} are negative'
    return None


def _out_of_bounds(f: Features) -> str:
    """Which feature lies outside its bound (unsound_feature found that one does)."""
    for names, low, high in ((_ANGLES, -MAX_HEADING, MAX_HEADING),
                             (_DISTANCES, 0.0, FEATURE_DISTANCE_LIMIT),
                             (('x', 'y'), -FEATURE_DISTANCE_LIMIT, FEATURE_DISTANCE_LIMIT),
                             (_SPEEDS, -MAX_SPEED, MAX_SPEED),
                             (('omega',), -MAX_OMEGA, MAX_OMEGA)):
        for name in names:
            if not low <= getattr(f, name) <= high:
                return f'{name} is {getattr(f, name):g}, outside [{low:g}, {high:g}]'
    return 'a feature is out of bounds'  # not reached: the caller found one


def compute_features(model: WorldModel, field: FieldConfig,
                     ball: tuple[float, float, float, float] | None = None,
                     ball_remembered: bool = False) -> Features:
    """Egocentric features of a world model on a field.

    The ball is ``ball`` (x, y, vx, vy: a tracker's estimate) when given, else the model's
    own; its features are filled when it is visible or ``ball_remembered`` says the tracker
    holds it in memory, zero otherwise. The opponent features are those of the nearest
    opponent seen.
    """
    x, y, theta = model.x, model.y, model.theta
    cos_t, sin_t = math.cos(theta), math.sin(theta)

    def polar(px: float, py: float) -> tuple[float, float]:
        """``geometry.egocentric`` with the heading's cosine and sine computed once."""
        dx, dy = px - x, py - y
        angle = math.atan2(dy * cos_t - dx * sin_t, dx * cos_t + dy * sin_t)
        return math.hypot(dx, dy), (math.pi if angle == -math.pi else angle)

    f = Features(x=x, y=y, theta=theta, v=model.v, omega=model.omega, stalled=model.stalled,
                 ball_in_fingers=model.ball_in_fingers, kick_ready=model.kick_ready,
                 goals_for=model.goals_for, goals_against=model.goals_against)
    if model.ball_visible or ball_remembered:
        bx, by, bvx, bvy = ball or (model.ball_x, model.ball_y, model.ball_vx, model.ball_vy)
        f.ball_visible = model.ball_visible
        f.ball_remembered = ball_remembered and not model.ball_visible
        f.ball_dist, f.ball_angle = polar(bx, by)
        f.ball_vx, f.ball_vy = bvx, bvy
    if model.opponents:
        nearest = min(model.opponents, key=lambda o: (o.x - x) ** 2 + (o.y - y) ** 2)
        f.opp_visible = True
        f.opp_dist, f.opp_angle = polar(nearest.x, nearest.y)
    gx = field.half_length
    f.goal_dist, f.goal_angle = polar(gx, 0.0)
    f.goal_left_angle = polar(gx, field.half_goal)[1]
    f.goal_right_angle = polar(gx, -field.half_goal)[1]
    f.own_goal_dist, f.own_goal_angle = polar(-gx, 0.0)
    return f
