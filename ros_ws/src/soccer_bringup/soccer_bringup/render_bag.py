"""``ros2 run soccer_bringup render_bag BAG``: draw a recorded run as a GIF (and a PNG).

Each recorded ``world_model`` becomes a frame drawn by the simulator's renderer from what the
robot believed (``Snapshot.from_model``), labelled with its episode, cycle, score and, when the
bag has ``learner_status``, the skill the learner was running. With ``--markers`` the frames
are drawn instead from the recorded ``field_markers`` (what Foxglove's or RViz's 3D panel shows,
seen from above). A person can look at a bag with no ROS tools at all.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from PIL import Image
from rclpy.serialization import deserialize_message
from visualization_msgs.msg import MarkerArray

from sim_node.config import CYCLE_DT
from sim_node.render import Renderer, Snapshot, render_snapshots, save_gif, save_png
from soccer_bringup.marker_picture import MarkerPicture
from soccer_interfaces.msg import LearnerStatus, WorldModel
from soccer_rosbag2.reader import BagError, BagReader
from worldmodel_node.msgconv import world_model_from_msg

WORLD_MODEL_TOPIC = '/world_model'
STATUS_TOPIC = '/learner_status'
MARKERS_TOPIC = '/field_markers'


def snapshots(reader: BagReader, source: str | None = None) -> list[Snapshot]:
    """One snapshot per recorded world model (of one source), in recorded order."""
    skills: dict[tuple[str, int], str] = {}
    models = []
    for message in reader.messages([WORLD_MODEL_TOPIC, STATUS_TOPIC]):
        if message.topic == STATUS_TOPIC:
            status = deserialize_message(message.data, LearnerStatus)
            skills[(status.source, status.cycle)] = status.active_skill
        else:
            msg = deserialize_message(message.data, WorldModel)
            if source is None or msg.source == source:
                models.append(msg)
    if not models:
        raise BagError(f'{reader.path}: no {WORLD_MODEL_TOPIC} messages'
                       + (f' from source {source!r}' if source else ''))
    shots = []
    for msg in models:
        try:
            model = world_model_from_msg(msg)
        except ValueError as exc:
            raise BagError(f'{reader.path}: world model of cycle {msg.cycle}: {exc}') from None
        label = (f'episode {model.episode}  cycle {model.cycle}  '
                 f'{skills.get((msg.source, msg.cycle), "")}  '
                 f'{model.goals_for}:{model.goals_against}')
        shots.append(Snapshot.from_model(model, label))
    return shots


def marker_frames(reader: BagReader, every: int) -> list[Image.Image]:
    """Pictures of the markers on screen after every ``every``-th recorded field_markers."""
    picture, frames = MarkerPicture(), []
    for count, message in enumerate(reader.messages([MARKERS_TOPIC])):
        try:
            picture.apply(deserialize_message(message.data, MarkerArray))
        except Exception as exc:  # rclpy raises several kinds on bytes that are not the type
            raise BagError(f'{reader.path}: {MARKERS_TOPIC} message {count + 1} does not '
                           f'decode as a MarkerArray: {exc}') from None
        if count % every == 0:
            frames.append(picture.frame())
    if not frames:
        raise BagError(f'{reader.path}: no {MARKERS_TOPIC} messages (recorded with the view '
                       'off?)')
    return frames


def main(argv: list[str] | None = None) -> int:
    """Render a bag's world models to a GIF."""
    parser = argparse.ArgumentParser(prog='ros2 run soccer_bringup render_bag',
                                     description=__doc__.split('\n')[0])
    parser.add_argument('bag', help='bag directory or .mcap file')
    parser.add_argument('--out', default='out/bag.gif', help='GIF to write (default out/bag.gif)')
    parser.add_argument('--png', help='also write the last frame to this PNG')
    parser.add_argument('--every', type=int, default=2, help='draw every N-th cycle (default 2)')
    parser.add_argument('--source', help='only world models of this source id')
    parser.add_argument('--markers', action='store_true',
                        help=f'draw the recorded {MARKERS_TOPIC} instead of the world models')
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    if args.every <= 0:
        parser.error('--every must be positive')
    try:
        if args.markers:
            frames = marker_frames(BagReader(args.bag), args.every)
            drawn = f'{MARKERS_TOPIC} messages'
        else:
            shots = snapshots(BagReader(args.bag), args.source)
            frames = render_snapshots(shots, Renderer(), args.every)
            drawn = f'{len(shots)} world models'
    except BagError as exc:
        print(f'render_bag: {exc}', file=sys.stderr)
        return 1
    path = save_gif(frames, args.out, fps=1 / (CYCLE_DT * args.every))
    print(f'wrote {path} ({len(frames)} frames of {drawn})')
    if args.png:
        print(f'wrote {save_png(frames[-1], Path(args.png))}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
