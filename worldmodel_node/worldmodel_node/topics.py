"""Topic names and QoS profiles of the graph, said once for every node and tool.

Topics are relative, so namespaces and remapping work; only ``/clock``, ``/diagnostics``,
``/tf`` and ``/tf_static`` are absolute, as every ROS tool expects them.
"""

from __future__ import annotations

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

WORLD_MODEL = 'world_model'
WORLD_STATE = 'world_state'
COMMAND = 'command'
CMD_VEL = 'cmd_vel'
LEARNER_STATUS = 'learner_status'
LEARNER_EPISODES = 'learner_episodes'
FIELD_MARKERS = 'field_markers'
ODOM = 'odom'
CLOCK = '/clock'
TF = '/tf'
TF_STATIC = '/tf_static'
DIAGNOSTICS = '/diagnostics'

# 10 Hz streams: reliable, so lockstep runs and recordings lose nothing, with a short queue so
# a slow subscriber gets recent cycles rather than an old backlog.
STREAM_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=10,
    reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
# Commands: reliable; only the newest matters, but none may be silently dropped in lockstep.
COMMAND_QOS = STREAM_QOS
HISTORY_DEPTH = 1000
"""Messages a stream's publisher keeps until its reliable readers have them (100 s at 10 Hz)."""
# The streams as their publishers offer them: STREAM_QOS with a deep history. DDS discovery is
# not symmetric: a publisher can match a reader (and send to it) before the reader knows of the
# publisher. What is sent in between reaches the reader from the history once it matches, as
# long as it is still there and no newer message reached the reader first (hence sim_node's
# hold on the first cycle); a reader that lags (a recorder under load) is covered the same way.
# With a depth of 10, 200 messages sent before a recorder knew the publisher lost the first
# ones (tests/test_bag_graph.py). Still volatile: a reader that joins later gets nothing older
# than itself.
STREAM_PUBLISHER_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=HISTORY_DEPTH,
    reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
# /clock as simulators publish it: reliable publishers match best-effort and reliable
# subscribers (rclpy's time source subscribes best-effort), and only the latest time counts.
CLOCK_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=1,
    reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
# Finished episodes: rare and each one matters; a late subscriber gets the recent ones.
EPISODES_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=100,
    reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
