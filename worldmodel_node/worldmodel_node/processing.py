"""From world models to world states: validation, source following, tracking, events, features.

``WorldModelProcessor`` is the world-model node's logic without ROS: every incoming world model
is validated (every field within its bound, stamps rising, the followed source) and either
rejected with a counted reason or turned into a ``WorldState`` — the ball filtered and, when it
is out of view, remembered for a while; events (episode start, goals, timeout, source changed,
end of a stale gap) raised; a source that went stale and comes back with earlier stamps or
earlier cycles is a new run of it (a restart), announced like a change of source; the
learner's features computed by ``compute_features``. A silent input makes ``check_stale``
produce an invalid, stale state once.
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass, field

from worldmodel_node.bounds import (
    COUNTER_BITS,
    MAX_HEADING,
    MAX_OMEGA,
    MAX_OPPONENTS,
    MAX_SPEED,
    MAX_STAMP,
    TRACK_ID_BITS,
)
from worldmodel_node.features import Features, compute_features
from worldmodel_node.field import FieldConfig
from worldmodel_node.model import EpisodeEnd, OpponentRole, WorldModel

AUTO = 'auto'
"""Source policy: follow the first live source."""

# Event bits: the values of WorldState.EVENT_* of the message.
EVENT_GOAL_FOR = 1
EVENT_GOAL_AGAINST = 2
EVENT_EPISODE_START = 4
EVENT_SOURCE_CHANGED = 8
EVENT_TIMEOUT = 16
EVENT_STALE_END = 32

# Rejection reasons, as counted and reported.
NON_FINITE = 'non_finite'
OUT_OF_FIELD = 'out_of_field'
STAMP_NOT_RISING = 'stamp_not_rising'
OTHER_SOURCE = 'other_source'
BAD_VALUE = 'bad_value'
REASONS = (NON_FINITE, OUT_OF_FIELD, STAMP_NOT_RISING, OTHER_SOURCE, BAD_VALUE)

_FLOATS = ('stamp', 'x', 'y', 'theta', 'v', 'omega', 'ball_x', 'ball_y', 'ball_vx', 'ball_vy')
_OPPONENT_FLOATS = ('x', 'y', 'theta', 'vx', 'vy')
_COUNTER_LIMITS = {name: 1 << bits for name, bits in COUNTER_BITS.items()}
_ENDS = frozenset(EpisodeEnd)
_ROLES = frozenset(OpponentRole)


@dataclass(frozen=True)
class ProcessingConfig:
    """How world models are checked and tracked."""

    field: FieldConfig = field(default_factory=FieldConfig)
    field_margin: float = 0.3
    """Positions may lie this far outside the walls (localisation noise), metres."""
    stale_timeout: float = 0.3
    """Seconds without an accepted world model after which the state is stale."""
    ball_memory: float = 1.0
    """Seconds an unseen ball is remembered (then forgotten), since it was last seen."""
    ball_smoothing: float = 0.6
    """Weight of a new ball sighting against the prediction from the track (1 = no filter)."""
    ball_velocity_smoothing: float = 0.3
    """Weight of a newly measured ball velocity against the track's (1 = no filter)."""


@dataclass
class WorldStateData:
    """The dataclass mirror of ``soccer_interfaces/WorldState``."""

    stamp: float = 0.0
    source: str = ''
    cycle: int = 0
    episode: int = 0
    valid: bool = False
    stale: bool = False
    events: int = 0
    """EVENT_* bits."""
    features: Features = field(default_factory=Features)


@dataclass
class Rejected:
    """A world model that was not accepted, and why."""

    reason: str
    detail: str


def validate(model: WorldModel, config: ProcessingConfig) -> Rejected | None:
    """Why a world model cannot be used, or None when every field keeps its bound.

    The bounds are those of ``bounds``, and for positions the field widened by
    ``config.field_margin``; the robot bridge refuses datagrams by this same validation. In this
    order: a NaN or infinite float (NON_FINITE); a stamp, counter, enum, opponent count or track
    id out of range (BAD_VALUE); a position outside the field (OUT_OF_FIELD); a heading beyond
    [-pi, pi], a speed or turn rate beyond its bound (BAD_VALUE). An unseen ball's values need
    only be finite. The detail names the field.
    """
    return (_non_finite(model) or _bad_count(model) or _out_of_field(model, config)
            or _bad_motion(model))


def _non_finite(m: WorldModel) -> Rejected | None:
    """The first float that is NaN or infinite (own fields, then the opponents')."""
    total = m.stamp + m.x + m.y + m.theta + m.v + m.omega + m.ball_x + m.ball_y + m.ball_vx \
        + m.ball_vy + sum(o.x + o.y + o.theta + o.vx + o.vy for o in m.opponents)
    if math.isfinite(total):  # the common case, in one sum; big finite terms may overflow it
        return None
    bad = next((n for n in _FLOATS if not math.isfinite(getattr(m, n))), None)
    if bad is not None:
        return Rejected(NON_FINITE, f'{bad} is {getattr(m, bad)}')
    for i, o in enumerate(m.opponents):
        bad = next((n for n in _OPPONENT_FLOATS if not math.isfinite(getattr(o, n))), None)
        if bad is not None:
            return Rejected(NON_FINITE, f'opponents[{i}].{bad} is {getattr(o, bad)}')
    return None


def _bad_count(m: WorldModel) -> Rejected | None:
    """A stamp, counter or enum outside what its message field can carry."""
    if not 0.0 <= m.stamp < MAX_STAMP:
        return Rejected(BAD_VALUE, f'stamp {m.stamp:.6g} s is outside [0, 2^31) s')
    for name, limit in _COUNTER_LIMITS.items():
        value = getattr(m, name)
        if not 0 <= value < limit:
            return Rejected(BAD_VALUE, f'{name} {value} is outside [0, 2^{COUNTER_BITS[name]})')
    if m.last_episode_end not in _ENDS:
        return Rejected(BAD_VALUE, f'last_episode_end {m.last_episode_end} is not an END_* value')
    if not m.opponents:
        return None
    if len(m.opponents) > MAX_OPPONENTS:
        return Rejected(BAD_VALUE, f'opponents: {len(m.opponents)}, at most {MAX_OPPONENTS}')
    for i, o in enumerate(m.opponents):
        if not 0 <= o.id < 1 << TRACK_ID_BITS:
            return Rejected(BAD_VALUE, f'opponents[{i}].id {o.id} is outside '
                                       f'[0, 2^{TRACK_ID_BITS})')
        if o.role not in _ROLES:
            return Rejected(BAD_VALUE, f'opponents[{i}].role {o.role} is not a ROLE_* value')
    return None


def _out_of_field(m: WorldModel, config: ProcessingConfig) -> Rejected | None:
    """The first position (own, the ball's when seen, the opponents') outside the field."""
    margin, inside = config.field_margin, config.field.inside
    if not inside(m.x, m.y, margin):
        return _outside('', m.x, m.y, margin)
    if m.ball_visible and not inside(m.ball_x, m.ball_y, margin):
        return _outside('ball_', m.ball_x, m.ball_y, margin)
    for i, o in enumerate(m.opponents):
        if not inside(o.x, o.y, margin):
            return _outside(f'opponents[{i}].', o.x, o.y, margin)
    return None


def _outside(prefix: str, x: float, y: float, margin: float) -> Rejected:
    return Rejected(OUT_OF_FIELD, f'{prefix}x, {prefix}y = ({x:.3g}, {y:.3g}) m: outside '
                                  f'the field and its {margin:g} m margin')


def _bad_motion(m: WorldModel) -> Rejected | None:
    """The first heading beyond [-pi, pi], speed beyond MAX_SPEED or turn beyond MAX_OMEGA."""
    if abs(m.theta) > MAX_HEADING:
        return Rejected(BAD_VALUE, f'theta {m.theta:.6g} rad is outside [-pi, pi]')
    for i, o in enumerate(m.opponents):
        if abs(o.theta) > MAX_HEADING:
            return Rejected(BAD_VALUE, f'opponents[{i}].theta {o.theta:.6g} rad is outside '
                                       f'[-pi, pi]')
    if abs(m.omega) > MAX_OMEGA:
        return Rejected(BAD_VALUE, f'omega {m.omega:.3g} rad/s is beyond {MAX_OMEGA:.3g} rad/s')
    if abs(m.v) > MAX_SPEED:
        return _too_fast('v', abs(m.v))
    if m.ball_visible and math.hypot(m.ball_vx, m.ball_vy) > MAX_SPEED:
        return _too_fast('ball_vx, ball_vy', math.hypot(m.ball_vx, m.ball_vy))
    for i, o in enumerate(m.opponents):
        if math.hypot(o.vx, o.vy) > MAX_SPEED:
            return _too_fast(f'opponents[{i}].vx, opponents[{i}].vy', math.hypot(o.vx, o.vy))
    return None


def _too_fast(name: str, speed: float) -> Rejected:
    return Rejected(BAD_VALUE, f'{name}: {speed:.3g} m/s is beyond {MAX_SPEED:g} m/s')


class BallTracker:
    """Filters the ball's sightings and remembers an unseen ball for a while."""

    def __init__(self, config: ProcessingConfig) -> None:
        self.config = config
        self.reset()

    def reset(self) -> None:
        """Forget the ball (new episode or another source)."""
        self._track: tuple[float, float, float, float] | None = None
        self._seen_at = -math.inf
        self._stamp = 0.0

    def update(self, model: WorldModel) -> tuple[float, float, float, float, bool] | None:
        """(x, y, vx, vy, remembered) of the ball now, or None when nothing is known of it."""
        dt = model.stamp - self._stamp if self._track is not None else 0.0
        self._stamp = model.stamp
        if model.ball_visible:
            if self._track is None or dt <= 0.0:
                self._track = (model.ball_x, model.ball_y, model.ball_vx, model.ball_vy)
            else:
                x, y, vx, vy = self._track
                k, kv = self.config.ball_smoothing, self.config.ball_velocity_smoothing
                px, py = x + vx * dt, y + vy * dt
                self._track = (px + k * (model.ball_x - px), py + k * (model.ball_y - py),
                               vx + kv * (model.ball_vx - vx), vy + kv * (model.ball_vy - vy))
            self._seen_at = model.stamp
            return (*self._track, False)
        if self._track is None or model.stamp - self._seen_at > self.config.ball_memory:
            self._track = None
            return None
        x, y, vx, vy = self._track
        self._track = (x + vx * dt, y + vy * dt, vx, vy)
        return (*self._track, True)


class WorldModelProcessor:
    """Validates, follows one source, tracks, raises events and computes the features."""

    def __init__(self, config: ProcessingConfig | None = None, source: str = AUTO) -> None:
        self.config = config or ProcessingConfig()
        self.source_policy = source
        self.followed: str | None = None if source == AUTO else source
        """The source being followed (None until the first one, under 'auto')."""
        self.rejections: Counter = Counter()
        """Rejected world models by reason."""
        self.other_sources: Counter = Counter()
        """World models seen from sources not followed, by source."""
        self.restarts = 0
        """New runs of the followed source: back from silence with earlier stamps or cycles."""
        self._tracker = BallTracker(self.config)
        self._last: WorldModel | None = None
        self._last_time = -math.inf
        self._stale = False

    def configure(self, config: ProcessingConfig) -> None:
        """Check and track by ``config`` from the next world model on (the ball's track kept)."""
        self.config = config
        self._tracker.config = config

    def set_source(self, source: str) -> None:
        """Change the source policy ('auto' or a source id); takes effect with the next model."""
        self.source_policy = source
        self.followed = None if source == AUTO else source

    def _source_ok(self, model: WorldModel, now: float) -> bool:
        if self.followed is None:
            return True
        if model.source == self.followed:
            return True
        # Under 'auto' a silent followed source gives way to a live other one.
        return self.source_policy == AUTO and now - self._last_time > self.config.stale_timeout

    def process(self, model: WorldModel, now: float) -> WorldStateData | Rejected:
        """The world state of one incoming world model (``now``: receive time, seconds)."""
        problem = validate(model, self.config)
        if problem is None and not self._source_ok(model, now):
            self.other_sources[model.source] += 1
            problem = Rejected(OTHER_SOURCE, f'{model.source!r} while following '
                                             f'{self.followed!r}')
        same_source = self._last is not None and self._last.source == model.source
        gap = now - self._last_time > self.config.stale_timeout
        rerun = False
        if problem is None and same_source and model.stamp <= self._last.stamp:
            # Earlier stamps after a silence: a new run of the source whose clock began again
            # (a simulator in lockstep, a rebooted robot), not a clock going back. The same
            # stamp again is the same world model sent again (lockstep resends it).
            rerun = model.stamp < self._last.stamp and gap
            if not rerun:
                problem = Rejected(STAMP_NOT_RISING,
                                   f'stamp {model.stamp:.3f} after {self._last.stamp:.3f}')
        elif problem is None and same_source and gap:
            # Rising stamps but the cycles counted from the start again: a new run of a source
            # stamped with the wall clock (a simulator in realtime mode).
            rerun = model.cycle < self._last.cycle
        if problem is not None:
            self.rejections[problem.reason] += 1
            return problem

        events = 0
        changed = self._last is not None and (rerun or not same_source)
        if rerun:
            self.restarts += 1
        if changed:
            events |= EVENT_SOURCE_CHANGED
        if self._last is None or changed or model.episode != self._last.episode:
            events |= EVENT_EPISODE_START
            self._tracker.reset()
            if model.last_episode_end == EpisodeEnd.TIMEOUT:
                events |= EVENT_TIMEOUT
        else:
            if model.goals_for > self._last.goals_for:
                events |= EVENT_GOAL_FOR
            if model.goals_against > self._last.goals_against:
                events |= EVENT_GOAL_AGAINST
        if self._stale:
            events |= EVENT_STALE_END
        self.followed = model.source
        self._last, self._last_time, self._stale = model, now, False

        ball = self._tracker.update(model)
        features = compute_features(model, self.config.field,
                                    ball=ball[:4] if ball is not None else None,
                                    ball_remembered=ball is not None and ball[4])
        return WorldStateData(stamp=model.stamp, source=model.source, cycle=model.cycle,
                              episode=model.episode, valid=True, events=events,
                              features=features)

    def check_stale(self, now: float) -> WorldStateData | None:
        """An invalid, stale state the first time ``now`` is past the stale timeout."""
        if self._stale or self._last is None or now - self._last_time <= self.config.stale_timeout:
            return None
        self._stale = True
        last = self._last
        return WorldStateData(stamp=last.stamp, source=last.source, cycle=last.cycle,
                              episode=last.episode, valid=False, stale=True)
