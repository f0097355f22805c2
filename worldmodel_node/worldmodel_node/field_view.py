"""``field_view``: the game as standard ROS messages, for Foxglove's 3D panel and RViz.

It subscribes ``world_model`` (and ``learner_status`` when a learner runs) and publishes, for
every accepted world model, stamped with the model's own time:

- ``field_markers`` (visualization_msgs/MarkerArray, frame ``field``): the field, the goals,
  the robot with its fingers and heading, the ball (faint when remembered, not seen), the
  opponents with their roles, and a caption with the running skill, score, episode and cycle.
  Each array is complete; shapes gone since the last one are DELETEd, and a new source starts
  with DELETEALL, so nothing stale stays on screen;
- ``odom`` (nav_msgs/Odometry): the robot's pose in ``field`` and its velocity in ``base_link``;
- ``/tf``: ``field`` -> ``base_link``; ``/tf_static``: ``base_link`` -> ``kicker`` (where the
  ball sits between the fingers).

It works the same on the live graph (simulator or robot) and on ``ros2 bag play`` of a recorded
``world_model``. What is drawn is ``scene``'s; this node only converts and publishes.
"""

from __future__ import annotations

import sys
import time
from dataclasses import replace

from builtin_interfaces.msg import Duration
from geometry_msgs.msg import Point, TransformStamped
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import ColorRGBA, Header
from tf2_msgs.msg import TFMessage
from visualization_msgs.msg import Marker, MarkerArray

from soccer_interfaces.msg import LearnerStatus, WorldModel
from worldmodel_node.model import WorldModel as WorldModelData
from worldmodel_node.msgconv import seconds_to_time, world_model_from_msg
from worldmodel_node.node_support import declare, run_node
from worldmodel_node.processing import BallTracker, ProcessingConfig, validate
from worldmodel_node.scene import FRAME, ROBOT_FRAME, Scene, Shape, ViewConfig, yaw_quaternion
from worldmodel_node.topics import (
    FIELD_MARKERS,
    LEARNER_STATUS,
    ODOM,
    STREAM_PUBLISHER_QOS,
    STREAM_QOS,
    TF,
    TF_STATIC,
    WORLD_MODEL,
)

KICKER_FRAME = 'kicker'
# /tf and /tf_static as tf2_ros broadcasts them: reliable; the static one transient local, so a
# viewer that starts later still gets it.
TF_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=100,
                    reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
TF_STATIC_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                           reliability=ReliabilityPolicy.RELIABLE,
                           durability=DurabilityPolicy.TRANSIENT_LOCAL)


def marker(shape: Shape, header: Header) -> Marker:
    """The Marker (ADD) drawing one shape."""
    m = Marker(header=header, ns=shape.ns, id=shape.id, type=int(shape.kind),
               action=Marker.ADD, text=shape.text, frame_locked=False, lifetime=Duration())
    m.pose.position.x, m.pose.position.y, m.pose.position.z = shape.x, shape.y, shape.z
    q = m.pose.orientation
    q.x, q.y, q.z, q.w = yaw_quaternion(shape.yaw)
    m.scale.x, m.scale.y, m.scale.z = shape.scale
    m.color = ColorRGBA(r=shape.color[0], g=shape.color[1], b=shape.color[2], a=shape.color[3])
    m.points = [Point(x=x, y=y, z=z) for x, y, z in shape.points]
    return m


def markers(shapes: list[Shape], gone: list[tuple[str, int]], header: Header,
            clear: bool = False, drawn: list[Marker] = ()) -> MarkerArray:
    """One cycle's MarkerArray: DELETEALL first when ``clear``, the gone DELETEd, then the rest.

    ``drawn`` are Markers made before for the first of ``shapes`` (the field, which never
    changes); they are restamped instead of made again, which halves the cost of a cycle.
    """
    out = [Marker(header=header, action=Marker.DELETEALL)] if clear else []
    out += [Marker(header=header, ns=ns, id=i, action=Marker.DELETE) for ns, i in gone]
    for made in drawn:
        made.header = header
    out += drawn
    out += [marker(shape, header) for shape in shapes[len(drawn):]]
    return MarkerArray(markers=out)


def odometry(model: WorldModelData, header: Header) -> Odometry:
    """The robot's pose in ``field`` and its velocity in its own frame (m/s, rad/s)."""
    odom = Odometry(header=header, child_frame_id=ROBOT_FRAME)
    pose = odom.pose.pose
    pose.position.x, pose.position.y = model.x, model.y
    q = pose.orientation
    q.x, q.y, q.z, q.w = yaw_quaternion(model.theta)
    odom.twist.twist.linear.x = model.v
    odom.twist.twist.angular.z = model.omega
    return odom


def transform(header: Header, child: str, x: float, y: float, z: float,
              yaw: float) -> TransformStamped:
    """``header.frame_id`` -> ``child``: a translation (m) and a rotation about +z (rad)."""
    t = TransformStamped(header=header, child_frame_id=child)
    t.transform.translation.x, t.transform.translation.y = x, y
    t.transform.translation.z = z
    q = t.transform.rotation
    q.x, q.y, q.z, q.w = yaw_quaternion(yaw)
    return t


class FieldViewNode(Node):
    """The thin ROS adapter around ``scene.Scene``."""

    def __init__(self) -> None:
        super().__init__('field_view')
        memory = declare(self, 'ball_memory', 1.0,
                         'Seconds an unseen ball is still drawn (faint) where it is believed.',
                         low=0.0, high=10.0)
        self.max_rate = declare(self, 'max_rate', 0.0,
                                'Most world models drawn per wall-clock second (the newest is '
                                'drawn, those in between skipped); 0: every one. For lockstep, '
                                'which runs many times faster than 10 Hz.', low=0.0, high=1000.0)
        self._config = ProcessingConfig(ball_memory=memory)
        self.view = ViewConfig()
        self.scene = Scene(view=self.view)
        self._field = [marker(shape, Header()) for shape in self.scene.static]
        self._last_drawn = -float('inf')
        self._tracker = BallTracker(self._config)
        self._run: tuple[str, int] | None = None
        self._skill: dict[str, str] = {}
        self.drawn = 0
        self._markers = self.create_publisher(MarkerArray, FIELD_MARKERS, STREAM_PUBLISHER_QOS)
        self._odom = self.create_publisher(Odometry, ODOM, STREAM_PUBLISHER_QOS)
        self._tf = self.create_publisher(TFMessage, TF, TF_QOS)
        self._tf_static = self.create_publisher(TFMessage, TF_STATIC, TF_STATIC_QOS)
        self._tf_static.publish(TFMessage(transforms=[transform(
            Header(frame_id=ROBOT_FRAME), KICKER_FRAME,
            self.view.robot_length / 2 + self.view.ball_radius, 0.0, self.view.ball_radius, 0.0)]))
        self.create_subscription(WorldModel, WORLD_MODEL, self._on_world_model, STREAM_QOS)
        self.create_subscription(LearnerStatus, LEARNER_STATUS, self._on_status, STREAM_QOS)
        self.add_post_set_parameters_callback(self._on_parameters_set)
        self.get_logger().info(f'drawing {WORLD_MODEL} on {FIELD_MARKERS}, {ODOM} and {TF}')

    def _on_parameters_set(self, params: list[Parameter]) -> None:
        for p in params:
            if p.name == 'max_rate':
                self.max_rate = p.value
            elif p.name == 'ball_memory':
                self._config = replace(self._config, ball_memory=p.value)
                self._tracker.config = self._config

    def _on_status(self, msg: LearnerStatus) -> None:
        self._skill[msg.source] = msg.active_skill

    def _on_world_model(self, msg: WorldModel) -> None:
        try:
            model = world_model_from_msg(msg)
        except ValueError as exc:
            self._refuse(msg, str(exc))
            return
        rejected = validate(model, self._config)
        if rejected is not None:
            self._refuse(msg, f'{rejected.reason} ({rejected.detail})')
            return
        clear = self._run is not None and self._run[0] != model.source
        if self._run != (model.source, model.episode):
            self._tracker.reset()
            if clear:
                self.scene.forget()
            self._run = (model.source, model.episode)
        track = self._tracker.update(model)
        now = time.monotonic()
        if self.max_rate > 0.0 and now - self._last_drawn < 1.0 / self.max_rate and not clear:
            return
        self._last_drawn = now
        ball = None if track is None else (track[0], track[1], track[4])
        shapes, gone = self.scene.draw(model, ball, self._skill.get(model.source))
        header = Header(stamp=seconds_to_time(model.stamp), frame_id=FRAME)
        self._markers.publish(markers(shapes, gone, header, clear, self._field))
        self._odom.publish(odometry(model, header))
        self._tf.publish(TFMessage(transforms=[
            transform(header, ROBOT_FRAME, model.x, model.y, 0.0, model.theta)]))
        self.drawn += 1

    def _refuse(self, msg: WorldModel, why: str) -> None:
        self.get_logger().warning(f'not drawing a world model from {msg.source!r} (cycle '
                                  f'{msg.cycle}): {why}', throttle_duration_sec=2.0)


def main(args: list[str] | None = None) -> int:
    """Entry point of ``ros2 run worldmodel_node field_view``."""
    return run_node(FieldViewNode, args if args is not None else sys.argv)


if __name__ == '__main__':
    sys.exit(main())
