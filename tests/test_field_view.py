"""The field view: shapes drawn from world models, and the node's markers, odometry and /tf."""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable, Iterator
from dataclasses import replace
from itertools import pairwise
from pathlib import Path

import pytest
from conftest import ROS2, wait_until
from diagnostic_msgs.msg import DiagnosticArray
from listeners import Listener
from nav_msgs.msg import Odometry
from rclpy.executors import SingleThreadedExecutor
from rclpy.serialization import deserialize_message
from std_msgs.msg import Header
from tf2_msgs.msg import TFMessage
from visualization_msgs.msg import Marker, MarkerArray

from learner_node.skills import SKILL_NAMES
from sim_node.config import BallConfig, RobotConfig
from soccer_bringup.graph import RECORDED_TOPICS, VIEW_TOPICS
from soccer_bringup.marker_picture import MarkerPicture
from soccer_bringup.processes import Child
from soccer_interfaces.msg import EpisodeSummary, LearnerStatus, WorldModel
from soccer_rosbag2.reader import BagReader
from worldmodel_node.field import FieldConfig
from worldmodel_node.field_view import TF_STATIC_QOS, FieldViewNode, markers
from worldmodel_node.model import Opponent, OpponentRole
from worldmodel_node.model import WorldModel as Model
from worldmodel_node.msgconv import time_to_seconds, world_model_to_msg
from worldmodel_node.scene import (
    BALL_REMEMBERED,
    BALL_SEEN,
    FRAME,
    ROBOT_FRAME,
    Kind,
    Scene,
    ViewConfig,
)
from worldmodel_node.topics import (
    FIELD_MARKERS,
    ODOM,
    STREAM_QOS,
    TF,
    TF_STATIC,
    WORLD_MODEL,
)

GOALKEEPER = Opponent(id=1, role=OpponentRole.GOALKEEPER, x=4.0, y=0.3, theta=math.pi)
PLAYER = Opponent(id=2, role=OpponentRole.FIELD_PLAYER, x=1.0, y=-1.0, theta=0.5)


def model(**fields: object) -> Model:
    """A world model of the robot at (1, 0.5) facing 90 degrees, the ball seen ahead."""
    base = Model(stamp=10.0, source='sim/test', cycle=1, episode=1, x=1.0, y=0.5,
                 theta=math.pi / 2, v=0.4, omega=0.2, ball_visible=True, ball_x=1.0,
                 ball_y=1.5, opponents=[GOALKEEPER, PLAYER], goals_for=2, goals_against=1)
    return replace(base, **fields)


def by_key(shapes: list) -> dict:
    return {shape.key: shape for shape in shapes}


def test_the_view_draws_with_the_simulators_sizes() -> None:
    robot, ball, view = RobotConfig(), BallConfig(), ViewConfig()
    assert (view.robot_length, view.robot_width) == (robot.length, robot.width)
    assert (view.finger_length, view.finger_width, view.cavity_width) == (
        robot.finger_length, robot.finger_width, robot.cavity_width)
    assert view.ball_radius == ball.radius


def test_robot_ball_and_opponents_stand_where_the_world_model_has_them() -> None:
    shapes, gone = Scene().draw(model(), (1.0, 1.5, False), 'approachBall')
    drawn = by_key(shapes)
    body = drawn['robot', 0]
    assert (body.kind, body.x, body.y, body.yaw) == (Kind.CUBE, 1.0, 0.5, math.pi / 2)
    # the fingers stick out ahead of the heading (+y here), one either side of it
    fingers = [drawn['robot', 1], drawn['robot', 2]]
    assert all(f.y > 0.5 + 0.2 for f in fingers)
    assert sorted(round(f.x, 6) for f in fingers) == [round(1.0 - 0.17, 6), round(1.0 + 0.17, 6)]
    arrow = drawn['robot', 3]
    assert arrow.points[0][:2] == (1.0, 0.5) and arrow.points[1][1] > 0.5
    ball = drawn['ball', 0]
    assert (ball.kind, ball.x, ball.y, ball.color) == (Kind.SPHERE, 1.0, 1.5, BALL_SEEN)
    for opponent in (GOALKEEPER, PLAYER):
        cylinder = drawn['opponents', opponent.id]
        assert (cylinder.kind, cylinder.x, cylinder.y) == (Kind.CYLINDER, opponent.x, opponent.y)
    assert drawn['opponent_roles', 1].text == 'goalkeeper 1'
    assert drawn['opponent_roles', 2].text == 'field player 2'
    assert drawn['status', 0].text == 'approachBall   score 2:1   episode 1   cycle 1'
    assert gone == []


def test_the_field_is_drawn_to_its_measures() -> None:
    field = FieldConfig()
    drawn = by_key(Scene(field).draw(model(), None)[0])
    grass = drawn['field', 0]
    assert grass.scale[:2] == (field.length + 2 * field.goal_depth, field.width)
    posts = sorted((s.x, s.y) for s in drawn.values()
                   if s.ns == 'goals' and s.kind == Kind.CYLINDER)
    hl, hg = field.half_length, field.half_goal
    assert posts == [(-hl, -hg), (-hl, hg), (hl, -hg), (hl, hg)]
    lines = drawn['field', 1].points
    assert len(lines) % 2 == 0 and max(abs(p[0]) for p in lines) == hl
    assert max(abs(p[1]) for p in lines) == field.half_width


def test_a_remembered_ball_is_faint_and_a_forgotten_one_is_deleted() -> None:
    scene = Scene()
    scene.draw(model(), (1.0, 1.5, False))
    shapes, gone = scene.draw(model(ball_visible=False), (1.0, 1.6, True))
    assert by_key(shapes)['ball', 0].color == BALL_REMEMBERED and gone == []
    shapes, gone = scene.draw(model(ball_visible=False), None)
    assert ('ball', 0) not in by_key(shapes) and gone == [('ball', 0)]
    assert scene.draw(model(ball_visible=False), None)[1] == []


def test_an_opponent_that_disappears_is_deleted_once_and_nothing_stays() -> None:
    scene = Scene()
    first, _ = scene.draw(model(), None)
    shapes, gone = scene.draw(model(opponents=[GOALKEEPER]), None)
    assert gone == [('opponent_roles', 2), ('opponents', 2)]
    assert len(shapes) == len(first) - 2
    assert scene.draw(model(opponents=[GOALKEEPER]), None)[1] == []
    shapes, gone = scene.draw(model(opponents=[]), None)
    assert gone == [('opponent_roles', 1), ('opponents', 1)]
    assert not [s for s in shapes if s.ns.startswith('opponent')]


class ViewListener(Listener):
    """An in-test node that publishes world models and keeps what the view publishes."""

    def __init__(self) -> None:
        super().__init__()
        self.markers: list[MarkerArray] = []
        self.odom: list[Odometry] = []
        self.tf: list[TFMessage] = []
        self.tf_static: list[TFMessage] = []
        self.node.create_subscription(MarkerArray, FIELD_MARKERS, self.markers.append, STREAM_QOS)
        self.node.create_subscription(Odometry, ODOM, self.odom.append, STREAM_QOS)
        self.node.create_subscription(TFMessage, TF, self.tf.append, 100)
        self.node.create_subscription(TFMessage, TF_STATIC, self.tf_static.append,
                                      TF_STATIC_QOS)
        self.world_models = self.node.create_publisher(WorldModel, WORLD_MODEL, STREAM_QOS)


@pytest.fixture
def view(in_process: None) -> Iterator[tuple[FieldViewNode, ViewListener]]:
    node = FieldViewNode()
    listener = ViewListener()
    yield node, listener
    listener.close()
    node.destroy_node()


def spin(node: FieldViewNode, listener: ViewListener, condition: Callable[[], bool]) -> bool:
    """Spin the view and the listener until ``condition`` holds (at most 20 s)."""
    executor = SingleThreadedExecutor()
    executor.add_node(node)

    def step() -> bool:
        executor.spin_once(timeout_sec=0.01)
        listener.executor.spin_once(timeout_sec=0.01)
        return condition()
    try:
        return wait_until(step, 20.0, interval=0.0)
    finally:
        executor.remove_node(node)
        executor.shutdown()


STREAMS = {WORLD_MODEL, FIELD_MARKERS, ODOM, TF.lstrip('/')}
"""The topics between the view and ``ViewListener``: the world model in, what is drawn out."""


def matched(node: FieldViewNode, listener: ViewListener) -> bool:
    """Both ends of every stream between the view and the listener matched to something.

    The graph can list an endpoint before the DDS writer and reader have matched (CI under
    load once lost the first drawing so), and a volatile stream reaches only matched readers.
    Under load a count can also still include the previous test's listener, whose participant
    is gone but not yet forgotten (CI lost a first drawing so too): ``send`` resends.
    """
    def streams(endpoints: Iterator) -> list:
        return [e for e in endpoints if e.topic_name.lstrip('/') in STREAMS]
    nodes = (node, listener.node)
    return (all(w.get_subscription_count() > 0
                for w in streams(p for n in nodes for p in n.publishers))
            and all(r.get_publisher_count() > 0
                    for r in streams(s for n in nodes for s in n.subscriptions)))


RESEND = 2.0
"""Seconds ``send`` waits for a drawing before it publishes the world model again."""


def send(node: FieldViewNode, listener: ViewListener, m: Model) -> MarkerArray:
    """Publish one world model until it is drawn; the first MarkerArray drawn from it.

    Drawing the same world model again changes nothing in the scene (no deletions), so a
    resend lost to a match not yet made costs only a repeated drawing.
    """
    assert spin(node, listener, lambda: matched(node, listener))
    msg = world_model_to_msg(m)
    sent = [-math.inf]

    def drawn() -> list[MarkerArray]:
        return [a for a in listener.markers
                if time_to_seconds(a.markers[-1].header.stamp) == m.stamp]

    def arrived() -> bool:
        if drawn():
            return True
        if time.monotonic() - sent[0] >= RESEND:
            listener.world_models.publish(msg)
            sent[0] = time.monotonic()
        return False
    assert spin(node, listener, arrived)
    return drawn()[0]


def keyed(array: MarkerArray, action: int = Marker.ADD) -> dict[tuple[str, int], Marker]:
    return {(m.ns, m.id): m for m in array.markers if m.action == action}


@pytest.mark.ros
@pytest.mark.timeout(60)
def test_the_node_publishes_markers_odometry_and_tf_from_a_world_model(
        view: tuple[FieldViewNode, ViewListener]) -> None:
    node, listener = view
    array = send(node, listener, model())
    assert {m.header.frame_id for m in array.markers} == {FRAME}
    assert {time_to_seconds(m.header.stamp) for m in array.markers} == {10.0}
    added = keyed(array)
    assert len(added) == len(array.markers) == len(Scene().draw(model(), (1, 1.5, False))[0])
    body = added['robot', 0]
    assert (body.type, body.pose.position.x, body.pose.position.y) == (Marker.CUBE, 1.0, 0.5)
    assert body.pose.orientation.z == pytest.approx(math.sin(math.pi / 4))
    assert (added['ball', 0].pose.position.x, added['ball', 0].pose.position.y) == (1.0, 1.5)
    assert added['opponents', 2].pose.position.x == PLAYER.x
    assert spin(node, listener, lambda: listener.odom and listener.tf and listener.tf_static)
    odom = listener.odom[-1]
    assert (odom.header.frame_id, odom.child_frame_id) == (FRAME, ROBOT_FRAME)
    assert (odom.pose.pose.position.x, odom.pose.pose.position.y) == (1.0, 0.5)
    assert (odom.twist.twist.linear.x, odom.twist.twist.angular.z) == (0.4, 0.2)
    (t,) = listener.tf[-1].transforms
    assert (t.header.frame_id, t.child_frame_id) == (FRAME, ROBOT_FRAME)
    assert (t.transform.translation.x, t.transform.translation.y) == (1.0, 0.5)
    (kicker,) = listener.tf_static[-1].transforms
    assert (kicker.header.frame_id, kicker.child_frame_id) == (ROBOT_FRAME, 'kicker')


@pytest.mark.ros
@pytest.mark.timeout(60)
def test_the_node_deletes_what_is_gone_and_clears_for_a_new_source(
        view: tuple[FieldViewNode, ViewListener]) -> None:
    node, listener = view
    send(node, listener, model())
    array = send(node, listener, model(stamp=10.1, cycle=2, ball_visible=False,
                                       opponents=[GOALKEEPER]))
    assert set(keyed(array, Marker.DELETE)) == {('opponents', 2), ('opponent_roles', 2)}
    assert keyed(array)['ball', 0].color.a == pytest.approx(BALL_REMEMBERED[3])
    # past the ball memory (1 s) the ball is forgotten, and its marker deleted
    array = send(node, listener, model(stamp=11.5, cycle=3, ball_visible=False,
                                       opponents=[GOALKEEPER]))
    assert set(keyed(array, Marker.DELETE)) == {('ball', 0)}
    array = send(node, listener, model(stamp=0.1, source='robot/other', cycle=1))
    assert array.markers[0].action == Marker.DELETEALL
    assert not keyed(array, Marker.DELETE)


@pytest.mark.ros
@pytest.mark.timeout(60)
def test_a_bad_world_model_is_not_drawn_and_the_node_goes_on(
        view: tuple[FieldViewNode, ViewListener]) -> None:
    node, listener = view
    send(node, listener, model())
    listener.world_models.publish(world_model_to_msg(model(x=math.nan, cycle=2)))
    listener.world_models.publish(world_model_to_msg(model(x=50.0, cycle=3)))
    array = send(node, listener, model(stamp=10.3, cycle=4))
    assert 'cycle 4' in keyed(array)['status', 0].text
    captions = [keyed(a)['status', 0].text for a in listener.markers]
    assert not [c for c in captions if 'cycle 2' in c or 'cycle 3' in c], captions


@pytest.mark.ros
@pytest.mark.timeout(120)
def test_the_view_node_holds_ten_hertz_beside_the_simulator(
        spawn: Callable[..., Child], ros_domain: int) -> None:
    listener = ViewListener()
    try:
        spawn('field_view', ROS2, 'run', 'worldmodel_node', 'field_view')
        spawn('sim_node', ROS2, 'run', 'sim_node', 'sim_node', '--ros-args',
              '-p', 'scenario:=goalkeeper')

        def spun() -> bool:
            listener.executor.spin_once(timeout_sec=0.05)
            return len(listener.markers) >= 40
        assert wait_until(spun, 60.0, interval=0.0), len(listener.markers)
        drawn = listener.markers[-30:]
        # every cycle of the simulator's 10 Hz is drawn, none skipped (the caption names it) ...
        cycles = [int(a.markers[-1].text.rsplit('cycle ', 1)[1]) for a in drawn]
        assert [b - a for a, b in pairwise(cycles)] == [1] * 29, cycles
        # ... stamped in realtime with the wall clock: rising, about 0.1 s apart, and now
        stamps = [time_to_seconds(a.markers[-1].header.stamp) for a in drawn]
        assert all(0.0 < b - a < 0.5 for a, b in pairwise(stamps)), stamps
        assert abs(stamps[-1] - time.time()) < 5.0
        assert {m.header.frame_id for m in listener.markers[-1].markers} == {FRAME}
    finally:
        listener.close()


LAYOUT = Path(__file__).resolve().parent.parent / 'docs' / 'foxglove' / 'soccer_layout.json'
TOPIC_TYPES = {'/field_markers': MarkerArray, '/odom': Odometry,
               '/learner_status': LearnerStatus, '/learner_episodes': EpisodeSummary,
               '/diagnostics': DiagnosticArray}


def _field_of(message_type: type, path: str) -> object:
    """The value a Foxglove message path ('field.sub[2]') names in a default message."""
    value = message_type()
    for part in path.split('.'):
        name, _, index = part.partition('[')
        value = getattr(value, name)
        if index:
            assert hasattr(value, '__len__'), f'{path}: {name} is not an array'
    return value


def test_the_foxglove_layout_shows_topics_and_fields_the_graph_has() -> None:
    layout = json.loads(LAYOUT.read_text())
    panels = layout['configById']

    def leaves(node: object) -> list[str]:
        if isinstance(node, str):
            return [node]
        return leaves(node['first']) + leaves(node['second'])
    assert sorted(leaves(layout['layout'])) == sorted(panels)
    three_d = panels['3D!field']
    assert three_d['followTf'] == FRAME and three_d['topics']['/field_markers']['visible']
    paths = [p['value'] for key, panel in panels.items() if key.startswith(('Plot', 'State'))
             for p in panel['paths']]
    for path in paths:
        topic, _, fields = path.partition('.')
        _field_of(TOPIC_TYPES[topic], fields)
    assert panels['DiagnosticSummary!diagnostics']['topicToRender'] == '/diagnostics'
    # the Q-value plot's labels are the selector's options, in the learner's order
    q = [p['label'] for p in panels['Plot!selector_q']['paths']]
    assert q == list(SKILL_NAMES)
    assert {'/' + t.lstrip('/') for t in (*RECORDED_TOPICS, *VIEW_TOPICS)} >= {
        p.partition('.')[0] for p in paths}


def test_a_bag_is_drawn_from_its_markers_as_a_3d_panel_keeps_them() -> None:
    scene, header = Scene(), Header(frame_id=FRAME)
    picture = MarkerPicture()
    picture.apply(markers(*scene.draw(model(), (1.0, 1.5, False)), header))
    assert ('opponents', 2) in picture.shown and ('ball', 0) in picture.shown
    first = picture.frame()
    picture.apply(markers(*scene.draw(model(opponents=[GOALKEEPER]), None), header))
    assert ('opponents', 2) not in picture.shown and ('ball', 0) not in picture.shown
    assert first.size == picture.size and first.tobytes() != picture.frame().tobytes()
    picture.apply(markers([], [], header, clear=True))
    assert picture.shown == {}
    # the robot's body is drawn where the world model has it: blue at (1, 0.5)
    picture.apply(markers(*scene.draw(model(), None), header))
    x, y = picture.pixel(1.0, 0.5)
    r, _, b = picture.frame().getpixel((round(x), round(y)))
    assert b > 150 and r < 100


SAMPLE = Path(__file__).resolve().parent.parent / 'bags' / 'sample'


@pytest.mark.ros
@pytest.mark.timeout(180)
def test_the_view_draws_a_bag_played_back_as_it_drew_it_live(
        spawn: Callable[..., Child], ros_domain: int) -> None:
    recorded = {time_to_seconds(a.markers[-1].header.stamp): a for a in (
        deserialize_message(m.data, MarkerArray)
        for m in BagReader(SAMPLE).messages(['/field_markers']))}
    listener = ViewListener()
    try:
        view = spawn('field_view', ROS2, 'run', 'worldmodel_node', 'field_view')
        assert wait_until(lambda: 'drawing' in view.output(), 60.0), view.output()

        def matched() -> bool:
            listener.executor.spin_once(timeout_sec=0.05)
            return listener.node.count_publishers(FIELD_MARKERS) > 0
        assert wait_until(matched, 60.0, interval=0.0)
        spawn('play', ROS2, 'bag', 'play', str(SAMPLE), '--topics', '/world_model',
              '--delay', '1.5')

        def drawn() -> bool:
            listener.executor.spin_once(timeout_sec=0.05)
            return len(listener.markers) >= len(recorded) - 5
        assert wait_until(drawn, 90.0, interval=0.0), (len(listener.markers), len(recorded))
        # what it draws from the replay is what it drew from the live graph, cycle for cycle
        # (but the running skill: only world_model is replayed, no learner_status)
        def shown(array: MarkerArray) -> list[tuple]:
            return [(m.ns, m.id, m.action, m.pose.position.x, m.pose.position.y, m.color.a,
                     m.text.split('score')[-1]) for m in array.markers]
        same = 0
        for array in listener.markers:
            live = recorded.get(time_to_seconds(array.markers[-1].header.stamp))
            if live is not None:
                assert shown(array) == shown(live)
                same += 1
        assert same >= len(recorded) - 5
    finally:
        listener.close()
