"""What the field view draws, as plain shapes: the field, the robot, the ball, the opponents.

ROS-free, so it is tested without a graph; ``field_view`` turns each ``Shape`` into one
``visualization_msgs/Marker`` (``Kind`` holds the Marker type numbers). Every shape is in the
field frame (see ``model``): metres, radians, colours RGBA in 0..1. A ``Scene`` draws one world
model completely (the field too, so a viewer that joins late or opens a bag anywhere sees it
all) and says which shapes of the previous one are gone, so that they are deleted.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import IntEnum
from itertools import pairwise

from worldmodel_node.field import FieldConfig
from worldmodel_node.model import OpponentRole, WorldModel

FRAME = 'field'
"""The fixed frame of every shape (REP 105 would call it ``map``: the field is the map)."""
ROBOT_FRAME = 'base_link'
"""The robot's body frame: +x forward, +y left, origin at its centre on the floor."""


class Kind(IntEnum):
    """Shape kinds; the values are visualization_msgs/Marker's type constants."""

    ARROW = 0
    CUBE = 1
    SPHERE = 2
    CYLINDER = 3
    LINE_LIST = 5
    TEXT = 9
    """TEXT_VIEW_FACING."""


Color = tuple[float, float, float, float]
Point = tuple[float, float, float]

GRASS: Color = (0.18, 0.47, 0.2, 1.0)
LINE: Color = (0.92, 0.92, 0.92, 1.0)
WALL: Color = (0.35, 0.35, 0.35, 1.0)
OPPONENT_GOAL: Color = (0.95, 0.85, 0.1, 1.0)
"""The goal the robot attacks (yellow, as in the RoboCup mid-size league of 2002)."""
OWN_GOAL: Color = (0.15, 0.35, 0.95, 1.0)
ROBOT: Color = (0.16, 0.35, 0.86, 1.0)
BALL_SEEN: Color = (1.0, 0.55, 0.0, 1.0)
BALL_REMEMBERED: Color = (1.0, 0.55, 0.0, 0.35)
"""A remembered ball: the same orange, mostly transparent."""
ROLE_COLORS: dict[OpponentRole, Color] = {
    OpponentRole.GOALKEEPER: (0.95, 0.85, 0.1, 1.0),
    OpponentRole.FIELD_PLAYER: (0.82, 0.2, 0.2, 1.0),
    OpponentRole.UNKNOWN: (0.6, 0.6, 0.6, 1.0),
}
ROLE_NAMES = {OpponentRole.GOALKEEPER: 'goalkeeper', OpponentRole.FIELD_PLAYER: 'field player',
              OpponentRole.UNKNOWN: 'opponent'}
TEXT_COLOR: Color = (1.0, 1.0, 1.0, 1.0)
CENTRE_CIRCLE = 1.0
"""Radius of the centre circle, metres (drawn only: the simulator has no lines)."""


@dataclass(frozen=True)
class ViewConfig:
    """Sizes the view draws with, metres; the defaults are the simulator's (sim_node.config)."""

    robot_length: float = 0.44
    robot_width: float = 0.5
    robot_height: float = 0.4
    finger_length: float = 0.12
    finger_width: float = 0.08
    cavity_width: float = 0.26
    ball_radius: float = 0.11
    opponent_diameter: float = 0.5
    line_width: float = 0.05
    text_height: float = 0.3


@dataclass(frozen=True)
class Shape:
    """One drawn thing: where (x, y, z m; yaw rad), its size (m), colour, and lines or text."""

    ns: str
    id: int
    kind: Kind
    x: float
    y: float
    z: float
    yaw: float
    scale: Point
    color: Color
    points: tuple[Point, ...] = ()
    text: str = ''

    @property
    def key(self) -> tuple[str, int]:
        """(namespace, id): what identifies a marker between messages."""
        return self.ns, self.id


def yaw_quaternion(yaw: float) -> tuple[float, float, float, float]:
    """(x, y, z, w) of the rotation by ``yaw`` radians about +z."""
    return 0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)


def _segments(corners: list[tuple[float, float]], closed: bool = True) -> list[Point]:
    """LINE_LIST points (pairs) of the polyline through ``corners``, on the floor."""
    ends = corners + corners[:1] if closed else corners
    points: list[Point] = []
    for (x0, y0), (x1, y1) in pairwise(ends):
        points += [(x0, y0, 0.0), (x1, y1, 0.0)]
    return points


def field_shapes(field: FieldConfig, view: ViewConfig) -> list[Shape]:
    """The field: grass, lines, centre circle, walls, and both goals with posts and nets."""
    hl, hw, hg, depth = field.half_length, field.half_width, field.half_goal, field.goal_depth
    lw, wall = view.line_width, field.wall_thickness
    circle = [(CENTRE_CIRCLE * math.cos(a), CENTRE_CIRCLE * math.sin(a))
              for a in (2 * math.pi * i / 32 for i in range(32))]
    lines = [*_segments([(-hl, -hw), (hl, -hw), (hl, hw), (-hl, hw)]),
             (0.0, -hw, 0.0), (0.0, hw, 0.0), *_segments(circle)]
    shapes = [
        Shape('field', 0, Kind.CUBE, 0.0, 0.0, -0.01, 0.0,
              (field.length + 2 * depth, field.width, 0.02), GRASS),
        Shape('field', 1, Kind.LINE_LIST, 0.0, 0.0, 0.001, 0.0, (lw, 0.0, 0.0), LINE,
              tuple(lines)),
    ]
    walls = [(0.0, hw + wall / 2, field.length + 2 * wall, wall),
             (0.0, -hw - wall / 2, field.length + 2 * wall, wall)]
    side = (hw - hg) / 2
    for sign in (1.0, -1.0):
        walls += [(sign * (hl + wall / 2), hg + side, wall, hw - hg),
                  (sign * (hl + wall / 2), -hg - side, wall, hw - hg)]
    shapes += [Shape('walls', i, Kind.CUBE, x, y, 0.15, 0.0, (sx, sy, 0.3), WALL)
               for i, (x, y, sx, sy) in enumerate(walls)]
    for i, (sign, color) in enumerate(((1.0, OPPONENT_GOAL), (-1.0, OWN_GOAL))):
        line, back = sign * hl, sign * (hl + depth)
        net = _segments([(line, -hg), (back, -hg), (back, hg), (line, hg)], closed=False)
        shapes.append(Shape('goals', 3 * i, Kind.LINE_LIST, 0.0, 0.0, 0.3, 0.0,
                            (lw, 0.0, 0.0), color, tuple(net)))
        shapes += [Shape('goals', 3 * i + 1 + k, Kind.CYLINDER, line, post, 0.3, 0.0,
                         (0.1, 0.1, 0.6), color) for k, post in enumerate((-hg, hg))]
    return shapes


def robot_shapes(model: WorldModel, view: ViewConfig) -> list[Shape]:
    """The robot: its body, two fingers at the front and an arrow for its heading and speed."""
    c, s, yaw = math.cos(model.theta), math.sin(model.theta), model.theta
    half_z = view.robot_height / 2
    shapes = [Shape('robot', 0, Kind.CUBE, model.x, model.y, half_z, yaw,
                    (view.robot_length, view.robot_width, view.robot_height), ROBOT)]
    ahead = view.robot_length / 2 + view.finger_length / 2
    aside = view.cavity_width / 2 + view.finger_width / 2
    for i, side in enumerate((aside, -aside)):
        shapes.append(Shape('robot', 1 + i, Kind.CUBE, model.x + c * ahead - s * side,
                            model.y + s * ahead + c * side, half_z / 2, yaw,
                            (view.finger_length, view.finger_width, half_z), ROBOT))
    reach = view.robot_length / 2 + 0.2 + max(model.v, 0.0)
    tip = (model.x + c * reach, model.y + s * reach, view.robot_height + 0.05)
    shapes.append(Shape('robot', 3, Kind.ARROW, 0.0, 0.0, 0.0, 0.0, (0.05, 0.12, 0.15),
                        LINE, ((model.x, model.y, view.robot_height + 0.05), tip)))
    return shapes


def ball_shape(ball: tuple[float, float, bool], view: ViewConfig) -> Shape:
    """The ball at (x, y), drawn faint when it is ``remembered`` rather than seen."""
    x, y, remembered = ball
    d = 2 * view.ball_radius
    return Shape('ball', 0, Kind.SPHERE, x, y, view.ball_radius, 0.0, (d, d, d),
                 BALL_REMEMBERED if remembered else BALL_SEEN)


def opponent_shapes(model: WorldModel, view: ViewConfig) -> list[Shape]:
    """Each opponent seen: a cylinder coloured by its role and its role's name above it."""
    shapes = []
    d, h = view.opponent_diameter, view.robot_height
    for o in model.opponents:
        role = OpponentRole(o.role)
        shapes.append(Shape('opponents', o.id, Kind.CYLINDER, o.x, o.y, h / 2, o.theta,
                            (d, d, h), ROLE_COLORS[role]))
        shapes.append(Shape('opponent_roles', o.id, Kind.TEXT, o.x, o.y, h + 0.25, 0.0,
                            (0.0, 0.0, view.text_height * 0.7), TEXT_COLOR,
                            text=f'{ROLE_NAMES[role]} {o.id}'))
    return shapes


def status_text(model: WorldModel, skill: str | None) -> str:
    """The caption: the running skill (when a learner reports one), score, episode, cycle."""
    head = f'{skill}   ' if skill else ''
    return (f'{head}score {model.goals_for}:{model.goals_against}   episode {model.episode}'
            f'   cycle {model.cycle}')


class Scene:
    """Draws world models one after another and remembers what it drew, to delete what is gone."""

    def __init__(self, field: FieldConfig | None = None, view: ViewConfig | None = None) -> None:
        self.field = field or FieldConfig()
        self.view = view or ViewConfig()
        self.static = field_shapes(self.field, self.view)
        """The field's shapes: the same objects, first, in every draw."""
        self._drawn: set[tuple[str, int]] = set()

    def draw(self, model: WorldModel, ball: tuple[float, float, bool] | None,
             skill: str | None = None) -> tuple[list[Shape], list[tuple[str, int]]]:
        """(every shape of this cycle, the keys drawn last cycle and gone now, sorted).

        The shapes start with ``static``, the field, which never changes.

        ``ball`` is (x, y, remembered) as the world-model processing tracks it, or None when
        nothing is known of the ball; ``skill`` the learner's running skill, if any.
        """
        shapes = [*self.static, *robot_shapes(model, self.view),
                  *opponent_shapes(model, self.view)]
        if ball is not None:
            shapes.append(ball_shape(ball, self.view))
        shapes.append(Shape('status', 0, Kind.TEXT, 0.0, self.field.half_width + 0.8, 0.5, 0.0,
                            (0.0, 0.0, self.view.text_height), TEXT_COLOR,
                            text=status_text(model, skill)))
        keys = {shape.key for shape in shapes}
        gone = sorted(self._drawn - keys)
        self._drawn = keys
        return shapes, gone

    def forget(self) -> None:
        """Start afresh (a new source): the next draw deletes nothing it did not draw itself."""
        self._drawn = set()
