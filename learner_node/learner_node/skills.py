"""The seven skills of the paper, each defined in one place.

A skill has: the features it looks at (a relevant subset, tile-coded at its own resolution), its
discrete actions (translational x rotational velocity x kick, as fractions of the robot's
limits), when it applies, when it succeeds and when it fails, its pre-training scenario, and its
hand-coded counterpart (what the hand-coded player does). Inside a skill the reward is +100 on
success, -100 on failure and -1 per action.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

from learner_node.tilecoding import Dimension
from sim_node.config import BallConfig, RobotConfig
from sim_node.handcoded import SKILLS as HANDCODED
from sim_node.handcoded import aim_angle
from worldmodel_node.features import Features
from worldmodel_node.field import FieldConfig
from worldmodel_node.geometry import wrap_angle

SUCCESS_REWARD = 100.0
FAILURE_REWARD = -100.0
STEP_REWARD = -1.0
PI = math.pi


@dataclass
class Progress:
    """What a skill's conditions need to know about its execution so far."""

    cycles: int = 0
    """Actions taken."""
    kicked: bool = False
    """A kick was commanded while the ball was between the fingers."""
    kicked_at: int = -1
    """The cycle (``cycles``) of the first kick commanded with the ball between the fingers and
    the kicker charged, which must release it (-1: none yet)."""
    since_release: int = 0
    """Cycles since the ball left the fingers (0 while it is held)."""
    free_cycles: int = 0
    """Consecutive cycles without a stall."""
    goals_for: int = 0
    goals_against: int = 0
    """The score when the skill started."""
    start: tuple[float, float] = (0.0, 0.0)
    """Where the robot was when the skill started, field frame (m)."""


Condition = Callable[[Features, Progress], bool]


@dataclass(frozen=True)
class Skill:
    """One skill's definition."""

    name: str
    dims: tuple[Dimension, ...]
    v_levels: tuple[float, ...]
    omega_levels: tuple[float, ...]
    kick: bool
    applicable: Callable[[Features], bool]
    success: Condition
    failure: Condition
    scenario: str
    max_cycles: int
    tilings: int = 8
    table_size: int = 2**14
    groups: tuple[tuple[str, ...], ...] | None = None
    """Feature groups tiled each on its own, sharing the table (``TileGroups``), or None:
    one joint tiling of all ``dims``."""
    pretrain_factor: int = 1
    """Pre-training executions in multiples of the common budget. shootGoal needs 16x: handed
    the ball under way it succeeds 31 % of the time after 4000 executions, 36 % after 8000 and
    58-90 % after 16000 (seeds 0-2; the shot pre-trained at rest needed 4x for 83 %).
    approachBall has 3x: in the goalkeeper game with both levels learning it returns +74.4
    over the last 100 of 500 episodes against +65.9 with 1x (10 seeds, paired p < 0.001)."""
    steer_gains: bool = False
    """The omega levels are gains on the ball's bearing instead of turn rates: the robot turns
    at level x bearing (rad/s per radian of bearing), within its limit. An approach steering
    so keeps aiming at the ball whatever its bearing, where a fixed turn rate overshoots."""
    kick_ends_choice: bool = False
    """After a kick from the fingers nothing the robot does changes the outcome: the skill
    stops choosing and the kick's step is learned from the outcome once it is decided (one
    extended step), instead of through cycles whose features say nothing of the ball."""
    actions: tuple[tuple[float, float, bool], ...] = field(init=False)
    """Every (v fraction, omega fraction, kick) the skill can choose, in a fixed order."""

    def __post_init__(self) -> None:
        kicks = (False, True) if self.kick else (False,)
        object.__setattr__(self, 'actions', tuple(
            (v, w, k) for v in self.v_levels for w in self.omega_levels for k in kicks))

    def turn_fraction(self, level: float, f: Features, max_omega: float) -> float:
        """An omega level as a fraction of the robot's top turn rate, in situation ``f``."""
        if not self.steer_gains:
            return level
        return max(-1.0, min(1.0, level * f.ball_angle / max_omega))

    def state(self, f: Features) -> list[float]:
        """The skill's feature vector of a situation (plain floats: the tile coder's input)."""
        return [_value(f, d.name) for d in self.dims]

    @property
    def handcoded(self) -> Callable:
        """The hand-coded counterpart: (features, robot config) -> (v, omega, kick)."""
        return HANDCODED[self.name]


NO_OBSTACLE_DISTANCE = 6.0
"""``obstacle_dist`` of an opponent not seen, metres: beyond every tile, as one far away."""


def _obstacle_bearing(f: Features) -> float:
    """The nearest opponent's bearing from the ball's, radians in (-pi, pi].

    pi when none is seen: straight behind, out of the way.
    """
    if not f.opp_visible:
        return PI
    return wrap_angle(f.opp_angle - f.ball_angle)


REACH_DISTANCE = RobotConfig().front + BallConfig().radius + 0.5 * RobotConfig().finger_length
"""Distance (m) of a ball ahead at which the world counts it between the fingers (0.39, the
bound of ``World._in_fingers``; held it is 0.335 m away)."""
REACH_TIME_LIMIT = 2.0
"""``reach_time`` of a robot standing or backing (s): beyond every tile, as one far off."""


def _finger_gap(f: Features) -> float:
    """How far the ball lies beyond the reach of the fingers, m (0 once they reach it)."""
    return max(0.0, f.ball_dist - REACH_DISTANCE)


def _reach_time(f: Features) -> float:
    """Seconds until the fingers reach the ball at the robot's speed, at most the limit.

    The relevant quantity for braking: a robot at 1 m/s needs 0.2 s to slow to a hand-over
    speed, which the ball's distance alone (0.5 m tiles) places in the wrong tile.
    """
    if f.v <= 0.0:
        return REACH_TIME_LIMIT
    return min(REACH_TIME_LIMIT, _finger_gap(f) / f.v)


WALL_AHEAD_LIMIT = 2.0
"""``wall_ahead`` of a robot heading nowhere near a wall (m): beyond every tile."""
_FIELD = FieldConfig()


def _wall_along(x: float, y: float, heading: float) -> float:
    """Metres from (x, y) along ``heading`` to the field's walls, at most ``WALL_AHEAD_LIMIT``."""
    c, s = math.cos(heading), math.sin(heading)
    hl, hw = _FIELD.half_length, _FIELD.half_width
    ahead = WALL_AHEAD_LIMIT
    if c > 1e-9:
        ahead = min(ahead, (hl - x) / c)
    elif c < -1e-9:
        ahead = min(ahead, (-hl - x) / c)
    if s > 1e-9:
        ahead = min(ahead, (hw - y) / s)
    elif s < -1e-9:
        ahead = min(ahead, (-hw - y) / s)
    return max(0.0, ahead)


def _wall_ahead(f: Features) -> float:
    """Metres from the robot's centre along its heading to the field's walls, at most the limit.

    What a turn with the ball meets: held against a side wall, the ball blocks the turn that the
    open field allows (goal mouths are counted as wall; there the shot, not the turn, applies).
    """
    return _wall_along(f.x, f.y, f.theta)


def _wall_behind(f: Features) -> float:
    """Metres from the robot's centre straight back to the field's walls, at most the limit."""
    return _wall_along(f.x, f.y, f.theta + PI)


OBSTACLE_NEAR = 1.2
"""Farthest an opponent counts as an obstacle beside the robot, m (``obstacle_angle``)."""


def _obstacle_angle(f: Features) -> float:
    """The nearest opponent's bearing from the robot's heading when within ``OBSTACLE_NEAR``.

    pi otherwise (none seen, or farther): straight behind, and in ``obstacle_dist``'s end tile,
    so that every stall away from an opponent looks alike, wherever the far keeper stands.
    """
    if not f.opp_visible or f.opp_dist >= OBSTACLE_NEAR:
        return PI
    return f.opp_angle


WAY_RANGE = 2.0
"""Farthest an opponent counts as in the way to the ball for freeFromStall, m: freed 0.4 m
straight back from the keeper it is still in the way, at about 1 m; a keeper nearer than this
is cheaper to go round than to back away from."""


def _obstacle_from_ball(f: Features) -> float:
    """An opponent's bearing from the ball's when within ``WAY_RANGE``, radians in (-pi, pi].

    pi (out of the way, the end tile) when none is that near, or the ball is not seen or is
    held.
    """
    if (not f.opp_visible or f.opp_dist >= WAY_RANGE or f.ball_in_fingers
            or not _ball_seen(f)):
        return PI
    return _obstacle_bearing(f)


WAY_CLEARANCE = RobotConfig().width
"""An opponent's centre this close to the line from the robot to the ball blocks the way, m:
the half widths of the two robots."""
HELD_DISTANCE = RobotConfig().front + BallConfig().radius
"""Distance (m) of a ball held between the fingers from the robot's centre (0.33)."""
PIN_REACH = RobotConfig().radius + BallConfig().radius
"""An opponent's centre this close to the ball's touches it, m (0.53: its body's and fingers'
circle and the ball's radius)."""
PIN_CLEARANCE = 0.5 * RobotConfig().width + BallConfig().radius
"""An opponent's centre this close to the line the ball is pushed or kicked along stands in the
ball's path, m (0.36: its half width and the ball's radius)."""


def _opponent_on_ball_line(f: Features) -> tuple[float, float] | None:
    """An opponent within ``WAY_RANGE`` in the frame of the line to a ball not held.

    (along, across) in metres, along the line from the robot to the ball and off it; None when
    ``_obstacle_from_ball`` finds none (none that near, the ball not seen or held).
    """
    bearing = _obstacle_from_ball(f)
    if bearing == PI:
        return None
    return f.opp_dist * math.cos(bearing), f.opp_dist * math.sin(bearing)


def _way_to_ball_blocked(f: Features) -> bool:
    """An opponent between the robot and a ball it does not hold, in the way to it.

    Within ``WAY_RANGE``, nearer along the line to the ball than the ball and within
    ``WAY_CLEARANCE`` of it: the approach from here stalls against it again.
    """
    opponent = _opponent_on_ball_line(f)
    if opponent is None:
        return False
    along, across = opponent
    return 0.0 < along < f.ball_dist and abs(across) < WAY_CLEARANCE


def _ball_against_opponent(f: Features) -> bool:
    """A ball not held lies against an opponent straight beyond it, seen from the robot.

    Approached along this line, the ball is pushed into the opponent and pinned there
    (``pinned``).
    """
    opponent = _opponent_on_ball_line(f)
    if opponent is None:
        return False
    along, across = opponent
    return f.ball_dist <= along < f.ball_dist + PIN_REACH and abs(across) < PIN_CLEARANCE


def way_blocked(f: Features) -> bool:
    """The way on to a ball not held is blocked: an opponent in the way, or the ball against one.

    Either way the approach from here stalls, against the opponent or with the ball pinned.
    """
    return _way_to_ball_blocked(f) or _ball_against_opponent(f)


def pinned(f: Features) -> bool:
    """The ball held against an opponent straight ahead: no kick passes it and no turn frees it.

    In fig1's game (seeds 0-1, last 100 episodes) 4 of the 5 timeouts were spent so in front of
    the goal, the keeper 0.6-0.8 m ahead: shots blocked again and again (15-20 an episode) and
    turns of 100 cycles that did not move the ball (a pinned ball in the simulator stays put
    whatever the robot commands, measured from rest at every turn rate and speed).
    """
    if not (f.ball_in_fingers and f.opp_visible):
        return False
    along, across = f.opp_dist * math.cos(f.opp_angle), f.opp_dist * math.sin(f.opp_angle)
    return (along > HELD_DISTANCE and abs(across) < PIN_CLEARANCE
            and math.hypot(along - HELD_DISTANCE, across) < PIN_REACH)


def _obstacle_dist(f: Features) -> float:
    """The nearest opponent's distance, m; ``NO_OBSTACLE_DISTANCE`` when none is seen."""
    return f.opp_dist if f.opp_visible else NO_OBSTACLE_DISTANCE


_DERIVED: dict[str, Callable[[Features], float]] = {
    'wall_ahead': _wall_ahead, 'wall_behind': _wall_behind, 'obstacle_angle': _obstacle_angle,
    'reach_time': _reach_time, 'finger_gap': _finger_gap, 'aim_angle': aim_angle,
    'obstacle_bearing': _obstacle_bearing, 'obstacle_dist': _obstacle_dist,
    'obstacle_from_ball': _obstacle_from_ball}
"""Skill features computed from the learner's features; any other name is a field of them."""


def _value(f: Features, name: str) -> float:
    derived = _DERIVED.get(name)
    return float(getattr(f, name)) if derived is None else derived(f)


def _scored(f: Features, p: Progress) -> bool:
    return f.goals_for > p.goals_for


def _conceded(f: Features, p: Progress) -> bool:
    return f.goals_against > p.goals_against


def _ball_seen(f: Features) -> bool:
    return f.ball_visible or f.ball_remembered


FREED = 0.4
"""freeFromStall succeeds once the robot moved this far from where it stalled, unstalled, m."""
FREE_CYCLES = 5
"""Cycles in a row without a stall that freeFromStall needs besides ``FREED``."""
CLEARED_DISTANCE = 3.0
"""shootAway succeeds when the kicked ball is this far from the own goal's centre, metres."""
DANGER_DISTANCE = 3.0
"""shootAway applies with the ball held this close to the own goal's centre, metres."""
CLEAR_ARC = PI / 2
"""shootAway applies with the own goal at least this far off the heading, radians: there any
kick takes the ball farther from it. Facing the own goal, a kick is no clearance; turning round
with the ball is turnBall's (README, "shootAway clears with the own goal behind")."""
SHOOT_DISTANCE = 4.0
"""shootGoal applies with the ball held this close to the goal's centre, metres (beyond it a
normal kick dies before the goal line)."""
SHOOTING_RANGE = 3.0
"""dribbleBall's goal: the ball held this close to the goal's centre (and aimed), metres."""
AIMED = math.radians(10.0)
"""turnBall's goal, and dribbleBall's: the aim angle within this, radians."""
STOPPED = 0.3
"""A released ball slower than this (m/s) has come to rest: its shot or clearance is decided."""
HANDOVER_SPEED = 0.6
"""approachBall's and dribbleBall's goals: the ball between the fingers with the robot no
faster than this, m/s. A ball hit at full speed touches the fingers and bounces off, or is
lost at the next skill's first braking: no possession (the hand-coded approach arrives at up
to 0.5 m/s, the hand-coded dribble runs at 0.6 m/s)."""
SETTLE = 3
"""Cycles after a release before a ball's speed is believed (the kick's first cycles)."""


def _ball_own_goal_distance(f: Features) -> float:
    """Distance between the ball and the own goal's centre, from the egocentric features."""
    delta = f.ball_angle - f.own_goal_angle
    return math.sqrt(max(0.0, f.ball_dist**2 + f.own_goal_dist**2
                         - 2 * f.ball_dist * f.own_goal_dist * math.cos(delta)))


def _ball_stopped(f: Features, p: Progress) -> bool:
    """Released a while ago and (as far as it is seen) no longer rolling."""
    return p.since_release > SETTLE and math.hypot(f.ball_vx, f.ball_vy) < STOPPED


def _kick_blocked(f: Features, p: Progress) -> bool:
    """A charged kick left the ball between the fingers: pinned against what stood ahead.

    ``SETTLE`` cycles after it the ball is still (or again) held, so the kick is decided. Before,
    such a shot ran on to its 150-cycle limit pressing the ball into the goalkeeper: in fig1's
    game (seed 1) its executions of 60 cycles or more kicked up to 79 times each, the ball held in
    93 % of their cycles, the keeper within 0.8 m in 73 %.
    """
    return p.kicked_at >= 0 and f.ball_in_fingers and p.cycles - p.kicked_at > SETTLE


def _cleared(f: Features, p: Progress) -> bool:
    """Kicked, the ball out of danger: far from the own goal and not rolling back towards it.

    The own goal is at -x in the field frame, so a ball rolling towards it has ball_vx < 0.
    """
    if not p.kicked or f.ball_in_fingers or p.since_release <= SETTLE or _conceded(f, p):
        return False
    if not _ball_seen(f):
        return True
    return (_ball_own_goal_distance(f) > CLEARED_DISTANCE
            and (f.ball_vx >= 0.0 or _ball_stopped(f, p)))


def _clearance_failed_released(f: Features, p: Progress) -> bool:
    """Conceded, let go without a kick, or the kicked ball came to rest still in danger."""
    return (_conceded(f, p) or (not f.ball_in_fingers and not p.kicked)
            or (p.kicked and _ball_seen(f) and _ball_stopped(f, p)
                and _ball_own_goal_distance(f) <= CLEARED_DISTANCE))


def _clearance_failed(f: Features, p: Progress) -> bool:
    """``_clearance_failed_released``, or a kick blocked (``_kick_blocked``)."""
    return _clearance_failed_released(f, p) or _kick_blocked(f, p)


def _shot_missed_released(f: Features, p: Progress) -> bool:
    """The shot missed once the ball left the fingers.

    Conceded, the ball lost without a kick, or the kicked ball stopped or out of sight (and
    memory) before reaching the goal: no fixed window that a slower kicker could not meet.
    """
    if _conceded(f, p) or (not f.ball_in_fingers and not p.kicked):
        return True
    return p.kicked and not f.ball_in_fingers and (_ball_stopped(f, p) or not _ball_seen(f))


def _shot_missed(f: Features, p: Progress) -> bool:
    """The shot is decided without a goal: ``_shot_missed_released``, or a kick blocked."""
    return _shot_missed_released(f, p) or _kick_blocked(f, p)


def _freed(f: Features, p: Progress) -> bool:
    """Loose: ``FREE_CYCLES`` without a stall and ``FREED`` from where the robot stalled."""
    return (p.free_cycles >= FREE_CYCLES
            and math.hypot(f.x - p.start[0], f.y - p.start[1]) > FREED)


def _free_to_go_on(f: Features, p: Progress) -> bool:
    """The natural goal of freeFromStall: loose, and the way to the ball no longer blocked.

    Freed straight back from the goalkeeper with the ball behind it, the approach that follows
    stalls against the keeper again: in fig1's game (seeds 0-1, last 100 episodes) 64 of 75
    executions so freed were followed by another stall within 4 s.
    """
    return _freed(f, p) and not way_blocked(f)


def _stalled_or_pinned(f: Features) -> bool:
    """The domain of freeFromStall: a stall, or the ball pinned (where nothing else applies)."""
    return f.stalled or pinned(f)


@dataclass(frozen=True)
class Unpinned:
    """A skill's domain of the ball held, except with it pinned against an opponent.

    There no kick passes and no turn or push moves the ball (``pinned``): only getting free
    and coming at the ball again (freeFromStall) can.
    """

    applies: Callable[[Features], bool]
    """The domain, pinned or not."""

    def __call__(self, f: Features) -> bool:
        """Whether the skill applies in situation ``f``."""
        return self.applies(f) and not pinned(f)


def _approach_applies(f: Features) -> bool:
    """A ball seen and not held, the robot not stalled.

    A stall is approachBall's failure: chosen while stalled it failed on its first cycle. Under
    the learned selector, played greedily after 500 goalkeeper episodes (seed 0), 483 of its 860
    executions ended so, 391 of them after one cycle: loops of one-cycle choices pushing into
    the obstacle, and as many failures learned that taught the skill nothing.
    """
    return _ball_seen(f) and not f.ball_in_fingers and not f.stalled


def _lost_or_stalled(f: Features, p: Progress) -> bool:
    """The ball out of sight and memory, or a stall."""
    return (not _ball_seen(f) and not f.ball_in_fingers) or f.stalled


def _approach_failed(f: Features, p: Progress) -> bool:
    """The approach failed: the ball lost, a stall, or the ball reached too fast to hand over.

    A ball reached above ``HANDOVER_SPEED`` is not possession: the approach that drove on with
    it until slow enough (``APPROACH_DRIVES_ON``) carried it towards whatever was ahead, its own
    goal too (29 of 50 own goals traced, README). Its speed tiles are 0.5 m/s wide, so holding
    the ball at 0.65 m/s shares 6 of 8 tiles with holding it at 0.55, a success. Ended here, the
    choice is made again with the ball in the fingers, and the approach learns to arrive slower.
    """
    return _lost_or_stalled(f, p) or (f.ball_in_fingers and f.v > HANDOVER_SPEED)


def _in_danger(f: Features) -> bool:
    """The ball held near the own goal, at any heading."""
    return f.ball_in_fingers and f.own_goal_dist < DANGER_DISTANCE


def _in_clearing_domain(f: Features) -> bool:
    """The ball held in danger near the own goal, with the own goal behind."""
    return _in_danger(f) and abs(f.own_goal_angle) >= CLEAR_ARC


def _in_shot_domain(f: Features) -> bool:
    """The ball held in range of the goal."""
    return f.ball_in_fingers and f.goal_dist < SHOOT_DISTANCE


def _in_dribble_domain(f: Features) -> bool:
    return f.ball_in_fingers and f.goal_dist >= SHOOTING_RANGE


def _in_shooting_range(f: Features, p: Progress) -> bool:
    """Held in shooting range, slow enough to hand over: the old dribbleBall goal, unaimed."""
    return f.ball_in_fingers and f.goal_dist < SHOOTING_RANGE and f.v <= HANDOVER_SPEED


def _shot_position(f: Features, p: Progress) -> bool:
    """The natural goal of dribbleBall: a shot position, in range with the ball aimed.

    Unaimed, the learned dribble handed over 20 degrees off on average (the hand-coded one 4),
    and the shots from there failed twice as often.
    """
    return _in_shooting_range(f, p) and abs(aim_angle(f)) < AIMED


def _in_turn_domain(f: Features) -> bool:
    return f.ball_in_fingers and abs(aim_angle(f)) >= AIMED


_V = Dimension('v', -1.0, 1.0, 4)
_SHOT_AIM = (Dimension('aim_angle', -0.6, 0.6, 24), Dimension('goal_dist', 1.0, SHOOT_DISTANCE, 3))
"""shootGoal's aim (0.05 rad tiles over +-0.6 rad) and distance to the goal."""
_HELD_SPEED = Dimension('v', 0.0, 0.8, 4)
"""The speed of a robot handed the ball, in 0.2 m/s tiles over the hand-over speeds: half of
shootGoal's game executions start at 0.4 m/s or more, where braking loses the ball, so the shot
tells them apart and may drive on with the ball (0.6 of the top speed) while it aims."""
_OMEGA = Dimension('omega', -PI, PI, 6)
"""Turn rate (rad/s), coarse: finer tiles over what turnBall commands (+-1 rad/s) kept it
from learning within 1000 executions (0 % success against 97 %)."""
_TURN_AIM = Dimension('aim_angle', -PI, PI, 16, wrap=True)
"""turnBall's aim, over the full circle in 22.5 degree tiles (it starts up to 180 degrees off)."""
_DRIBBLE_OMEGA = Dimension('omega', -1.0, 1.0, 6)
"""Turn rate (rad/s) over what dribbleBall commands (at most about 0.3 rad/s)."""
_AHEAD = Dimension('ball_angle', -PI / 2, PI / 2, 12)
"""The ball's bearing, fine ahead (15 degree tiles); beyond 90 degrees it falls in the end
tiles, where the answer is the same: turn hard."""
APPROACH_DIMS_NO_REACH = (Dimension('ball_dist', 0.0, 6.0, 12), _AHEAD, _V)
"""approachBall's features before it saw its reach time: the ball's distance in 0.5 m tiles over
the camera's range, its bearing, the robot's speed."""
APPROACH_DIMS = (*APPROACH_DIMS_NO_REACH, Dimension('reach_time', 0.0, 1.6, 8))
"""approachBall's features: ``APPROACH_DIMS_NO_REACH`` and ``reach_time``, the seconds until
its fingers reach the ball at its speed, in 0.2 s tiles: when to brake. Braking from 1 m/s to a
hand-over takes 0.16 m, inside one of the distance's 0.5 m tiles, so the approach blind to it
compromised on a speed (0.57 m/s on average in its scenario, the hand-coded 0.86)."""
APPROACH_STEER_GAINS = (0.0, 1.5, 3.0, 6.0)
"""approachBall's turns: gains on the ball's bearing, rad/s per radian (the hand-coded approach
steers with 3). With seven fixed turn rates (``APPROACH_FIXED_TURNS``) it zigzagged from afar,
alternating +-0.63 rad/s at bearings of about +-5 degrees, and took 1.66x the hand-coded
cycles on the same starts."""

FREE_DIMS_NO_BALL = (_V, Dimension('obstacle_angle', -PI, PI, 8, wrap=True),
                     Dimension('obstacle_dist', 0.0, OBSTACLE_NEAR, 4),
                     Dimension('wall_ahead', 0.0, 1.2, 4), Dimension('wall_behind', 0.0, 1.2, 4))
"""What stopped the robot, not where on the field it is: its speed, a near opponent's bearing in
45 degree tiles and its distance in 0.3 m tiles (none within 1.2 m: the end tiles), and the
walls ahead and behind in 0.3 m tiles. Two thirds of freeFromStall's game stalls are at the
goalkeeper, and in a game against a field player they are anywhere."""
FREE_DIMS = (*FREE_DIMS_NO_BALL, Dimension('obstacle_from_ball', -PI / 2, PI / 2, 8))
"""freeFromStall's features: ``FREE_DIMS_NO_BALL`` and an opponent's bearing from the ball's
within ``WAY_RANGE``, in 22.5 degree tiles (beyond 90 degrees, or none that near: the end
tiles): whether it is still in the way, and which way round it the ball lies."""
SKILLS: dict[str, Skill] = {s.name: s for s in (
    Skill('approachBall', APPROACH_DIMS,
          v_levels=(0.0, 0.3, 0.6, 1.0), omega_levels=APPROACH_STEER_GAINS, kick=False,
          applicable=_approach_applies,
          success=lambda f, p: f.ball_in_fingers and f.v <= HANDOVER_SPEED,
          failure=_approach_failed,
          scenario='approachBall', max_cycles=150, table_size=2**15, pretrain_factor=3,
          steer_gains=True),
    Skill('searchBall', (Dimension('x', -4.5, 4.5, 6), Dimension('y', -2.5, 2.5, 4),
                         Dimension('theta', -PI, PI, 8, wrap=True)),
          v_levels=(0.0, 0.5, 1.0), omega_levels=(-1.0, -0.5, 0.0, 0.5, 1.0), kick=False,
          applicable=lambda f: not _ball_seen(f),
          success=lambda f, p: _ball_seen(f),
          failure=lambda f, p: False,
          scenario='searchBall', max_cycles=150),
    Skill('turnBall', (_TURN_AIM, _OMEGA, _V),
          v_levels=(0.1, 0.2, 0.3), omega_levels=(-0.25, -0.15, -0.05, 0.0, 0.05, 0.15, 0.25),
          kick=False,
          applicable=Unpinned(_in_turn_domain),
          success=lambda f, p: f.ball_in_fingers and abs(aim_angle(f)) < AIMED,
          failure=lambda f, p: not f.ball_in_fingers,
          scenario='turnBall', max_cycles=100),
    Skill('dribbleBall', (Dimension('goal_dist', 0.0, 9.0, 9),
                          Dimension('aim_angle', -PI, PI, 12, wrap=True), _DRIBBLE_OMEGA),
          v_levels=(0.3, 0.6, 0.8), omega_levels=(-0.3, -0.1, 0.0, 0.1, 0.3), kick=False,
          applicable=Unpinned(_in_dribble_domain),
          success=_shot_position,
          failure=lambda f, p: not f.ball_in_fingers,
          scenario='dribbleBall', max_cycles=150),
    Skill('shootGoal', (*_SHOT_AIM, _HELD_SPEED),
          v_levels=(0.0, 0.6), omega_levels=(-0.2, -0.07, 0.0, 0.07, 0.2), kick=True,
          applicable=Unpinned(_in_shot_domain),
          success=_scored,
          failure=_shot_missed,
          scenario='shootGoalUnderWay', max_cycles=150, pretrain_factor=16,
          kick_ends_choice=True),
    Skill('shootAway', (Dimension('own_goal_angle', -PI, PI, 12, wrap=True),
                        Dimension('own_goal_dist', 0.0, DANGER_DISTANCE, 6)),
          v_levels=(0.0, 0.1), omega_levels=(-0.22, -0.1, 0.0, 0.1, 0.22), kick=True,
          applicable=Unpinned(_in_clearing_domain),
          success=_cleared,
          failure=_clearance_failed,
          scenario='shootAway', max_cycles=120, kick_ends_choice=True),
    Skill('freeFromStall', FREE_DIMS,
          v_levels=(-0.5, 0.0, 0.5), omega_levels=(-0.5, 0.0, 0.5), kick=False,
          applicable=_stalled_or_pinned,
          success=_free_to_go_on,
          failure=lambda f, p: False,
          scenario='freeFromStallPinned', max_cycles=60, table_size=2**15),
)}
"""The skills by the paper's names, in the selector's fixed order."""
SKILL_NAMES = tuple(SKILLS)
