"""Pictures of episodes: frames show what they should, GIFs and PNGs are real image files."""

from __future__ import annotations

import subprocess
from pathlib import Path

import numpy as np
from conftest import ROS2
from PIL import Image

from sim_node.render import Renderer, Snapshot, render_snapshots, save_gif, save_png
from sim_node.scenarios import reset
from sim_node.world import World
from worldmodel_node.model import WorldModel


def test_frame_shows_robot_ball_and_label_where_they_are() -> None:
    renderer = Renderer()
    empty = np.asarray(renderer.frame(Snapshot((0.0, 0.0, 0.0), None)))
    with_ball = np.asarray(renderer.frame(Snapshot((0.0, 0.0, 0.0), (2.0, 1.0), label='x')))
    bx, by = (round(v) for v in renderer._px(2.0, 1.0))
    assert tuple(with_ball[by, bx]) == (255, 140, 0)       # the ball, in orange
    assert tuple(empty[by, bx]) != (255, 140, 0)
    cx, cy = (round(v) for v in renderer._px(-0.1, 0.1))
    assert tuple(with_ball[cy, cx]) == (40, 90, 220)       # the learner's body, in blue
    assert with_ball[5:20, 5:20].mean() < empty[5:20, 5:20].mean()  # the label's box


def test_snapshot_from_a_world_model_shows_only_what_was_seen() -> None:
    unseen = Snapshot.from_model(WorldModel(x=1.0, ball_visible=False, ball_x=3.0))
    seen = Snapshot.from_model(WorldModel(x=1.0, ball_visible=True, ball_x=3.0, ball_y=-1.0))
    assert unseen.ball is None and seen.ball == (3.0, -1.0)
    assert seen.learner == (1.0, 0.0, 0.0)


def test_episode_gif_and_png(tmp_path: Path) -> None:
    world = World(seed=1)
    reset(world, 'approachBall')
    snapshots = []
    for _ in range(20):
        world.step(0.5, 0.2)
        snapshots.append(Snapshot.from_truth(world.truth(), 'approachBall'))
    frames = render_snapshots(snapshots, every=2)
    gif = save_gif(frames, tmp_path / 'a' / 'episode.gif')
    with Image.open(gif) as image:
        assert image.n_frames == 10
        assert image.size == Renderer().size
    png = save_png(frames[-1], tmp_path / 'last.png')
    assert Image.open(png).format == 'PNG'
    assert not list(tmp_path.rglob('*.tmp'))


def test_render_command_writes_a_gif(tmp_path: Path) -> None:
    out = tmp_path / 'ep.gif'
    result = subprocess.run([ROS2, 'run', 'sim_node', 'render', '--scenario', 'shootGoal',
                             '--seed', '3', '--out', str(out)], capture_output=True, text=True,
                            timeout=120)
    assert result.returncode == 0, result.stderr
    assert out.is_file() and Image.open(out).n_frames > 1
