"""Pictures of an episode: PNG frames and animated GIFs.

They show the field, robots, ball, the learner's field of view and the active skill.

A frame is drawn from a ``Snapshot``: either the simulator's truth or a robot's world model
(what it believed; this is how a recorded bag is drawn without ROS tools).

``ros2 run sim_node render --scenario goalkeeper --out out/episode.gif`` plays episodes with the
hand-coded player driving the learner and writes the GIF (and ``--png`` the last frame).
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from PIL import Image, ImageDraw

from sim_node.config import CYCLE_DT, BallConfig, RobotConfig, SensorConfig
from sim_node.world import Truth
from worldmodel_node.atomic import atomic_path
from worldmodel_node.field import FieldConfig
from worldmodel_node.model import EpisodeEnd, WorldModel

_GRASS, _LINE, _WALL = (46, 120, 52), (235, 235, 235), (90, 90, 90)
_LEARNER, _OPPONENT, _BALL = (40, 90, 220), (210, 50, 50), (255, 140, 0)
_FOV = (255, 255, 160, 60)


@dataclass
class Snapshot:
    """What one frame shows: poses (m, m, rad), the ball if known (m), and a label."""

    learner: tuple[float, float, float]
    ball: tuple[float, float] | None
    opponents: list[tuple[float, float, float]] = field(default_factory=list)
    label: str = ''

    @classmethod
    def from_truth(cls, truth: Truth, label: str = '') -> Snapshot:
        """The simulator's true state."""
        return cls(truth.learner, truth.ball, list(truth.opponents), label)

    @classmethod
    def from_model(cls, model: WorldModel, label: str = '') -> Snapshot:
        """A robot's world model: its pose, the ball only when seen, the opponents it saw."""
        ball = (model.ball_x, model.ball_y) if model.ball_visible else None
        return cls((model.x, model.y, model.theta), ball,
                   [(o.x, o.y, o.theta) for o in model.opponents], label)


class Renderer:
    """Draws snapshots of one field at a fixed scale."""

    def __init__(self, field_config: FieldConfig | None = None,
                 robot: RobotConfig | None = None, sensor: SensorConfig | None = None,
                 ball_radius: float = BallConfig().radius,
                 pixels_per_metre: float = 60.0) -> None:
        self.field = field_config or FieldConfig()
        self.ball_radius = ball_radius
        self.robot = robot or RobotConfig()
        self.sensor = sensor or SensorConfig()
        self.scale = pixels_per_metre
        margin = self.field.goal_depth + 0.3
        self._half_w = self.field.half_length + margin
        self._half_h = self.field.half_width + 0.3
        self.size = (round(2 * self._half_w * self.scale), round(2 * self._half_h * self.scale))

    def _px(self, x: float, y: float) -> tuple[float, float]:
        return (x + self._half_w) * self.scale, (self._half_h - y) * self.scale

    def frame(self, snap: Snapshot) -> Image.Image:
        """One picture of a snapshot (RGB)."""
        image = Image.new('RGB', self.size, _GRASS)
        overlay = Image.new('RGBA', self.size, (0, 0, 0, 0))
        draw = ImageDraw.Draw(image)
        self._field(draw)
        self._fov(ImageDraw.Draw(overlay), snap.learner)
        image.paste(overlay, (0, 0), overlay)
        for pose in snap.opponents:
            self._robot(draw, pose, _OPPONENT)
        self._robot(draw, snap.learner, _LEARNER)
        if snap.ball is not None:
            bx, by = self._px(*snap.ball)
            r = self.ball_radius * self.scale
            draw.ellipse((bx - r, by - r, bx + r, by + r), fill=_BALL, outline=(0, 0, 0))
        if snap.label:
            draw.rectangle((4, 4, 8 + 6 * len(snap.label), 20), fill=(0, 0, 0))
            draw.text((7, 6), snap.label, fill=(255, 255, 255))
        return image

    def _field(self, draw: ImageDraw.ImageDraw) -> None:
        f = self.field
        hl, hw, hg = f.half_length, f.half_width, f.half_goal
        draw.rectangle((*self._px(-hl, hw), *self._px(hl, -hw)), outline=_LINE, width=2)
        draw.line((*self._px(0, hw), *self._px(0, -hw)), fill=_LINE, width=2)
        cx, cy = self._px(0, 0)
        r = 1.0 * self.scale
        draw.ellipse((cx - r, cy - r, cx + r, cy + r), outline=_LINE, width=2)
        for s in (1.0, -1.0):
            back = s * (hl + f.goal_depth)
            draw.line([self._px(s * hl, hg), self._px(back, hg), self._px(back, -hg),
                       self._px(s * hl, -hg)], fill=(250, 250, 120), width=3)
        draw.rectangle((*self._px(-hl - 0.05, hw + 0.05), *self._px(hl + 0.05, -hw - 0.05)),
                       outline=_WALL, width=3)

    def _fov(self, draw: ImageDraw.ImageDraw, pose: tuple[float, float, float]) -> None:
        x, y, theta = pose
        half, reach = self.sensor.ball_fov / 2, self.sensor.ball_range
        points = [self._px(x, y)]
        for i in range(13):
            a = theta - half + i * 2 * half / 12
            points.append(self._px(x + reach * math.cos(a), y + reach * math.sin(a)))
        draw.polygon(points, fill=_FOV)

    def _robot(self, draw: ImageDraw.ImageDraw, pose: tuple[float, float, float],
               colour: tuple[int, int, int]) -> None:
        rc = self.robot
        x, y, theta = pose
        c, s = math.cos(theta), math.sin(theta)

        def world(px: float, py: float) -> tuple[float, float]:
            return self._px(x + px * c - py * s, y + px * s + py * c)

        front, hw, gap = rc.front, rc.width / 2, rc.cavity_width / 2
        tip, outer = front + rc.finger_length, min(hw, gap + rc.finger_width)
        draw.polygon([world(-front, -hw), world(front, -hw), world(front, hw), world(-front, hw)],
                     fill=colour, outline=(0, 0, 0))
        for side in (1.0, -1.0):
            draw.polygon([world(front, side * gap), world(tip, side * gap),
                          world(tip, side * outer), world(front, side * outer)],
                         fill=(30, 30, 30))
        draw.line((*world(0, 0), *world(front, 0)), fill=(255, 255, 255), width=2)


def save_gif(frames: Sequence[Image.Image], path: str | Path, fps: float = 10.0) -> Path:
    """Write frames as an animated GIF, atomically."""
    if not frames:
        raise ValueError('no frames to write')
    with atomic_path(path) as tmp:
        frames[0].save(tmp, format='GIF', save_all=True, append_images=list(frames[1:]),
                       duration=round(1000 / fps), loop=0, optimize=True)
    return Path(path)


def save_png(frame: Image.Image, path: str | Path) -> Path:
    """Write one frame as a PNG, atomically."""
    with atomic_path(path) as tmp:
        frame.save(tmp, format='PNG')
    return Path(path)


def render_snapshots(snapshots: Iterable[Snapshot], renderer: Renderer | None = None,
                     every: int = 1) -> list[Image.Image]:
    """Frames of every ``every``-th snapshot."""
    renderer = renderer or Renderer()
    return [renderer.frame(s) for i, s in enumerate(snapshots) if i % every == 0]


def main(argv: list[str] | None = None) -> int:
    """Play episodes with the hand-coded player and write them as a GIF."""
    from sim_node.handcoded import HandCodedPlayer
    from sim_node.scenarios import SCENARIOS, reset
    from sim_node.world import World

    parser = argparse.ArgumentParser(description='Render episodes of a scenario, played by the '
                                     'hand-coded player, to an animated GIF.')
    parser.add_argument('--scenario', default='goalkeeper', choices=list(SCENARIOS))
    parser.add_argument('--episodes', type=int, default=1)
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument('--every', type=int, default=2, help='draw every N-th cycle')
    parser.add_argument('--out', default='out/episode.gif', help='GIF to write')
    parser.add_argument('--png', help='also write the last frame to this PNG')
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    if args.episodes <= 0 or args.every <= 0:
        parser.error('--episodes and --every must be positive')
    world = World(seed=args.seed)
    player = HandCodedPlayer(world.config.field, world.config.robot)
    snapshots = []
    for _ in range(args.episodes):
        model = reset(world, args.scenario, world.done or EpisodeEnd.NONE)
        while world.done is None:
            model = world.step(*player(model))
            label = (f'episode {model.episode}  {player.skill}  '
                     f't={world.episode_time:4.1f} s  {model.goals_for}:{model.goals_against}')
            snapshots.append(Snapshot.from_truth(world.truth(), label))
    renderer = Renderer(world.config.field, world.config.robot, world.config.sensor,
                        world.config.ball.radius)
    frames = render_snapshots(snapshots, renderer, args.every)
    path = save_gif(frames, args.out, fps=1 / (CYCLE_DT * args.every))
    print(f'wrote {path} ({len(frames)} frames, {len(snapshots)} cycles, '
          f'ended {world.done.name})')
    if args.png:
        print(f'wrote {save_png(frames[-1], args.png)}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
