"""Topic names and QoS profiles of the graph, said once for every node and tool.

Topics are relative, so namespaces and remapping work; only ``/clock`` and ``/diagnostics``
are absolute.
"""

from __future__ import annotations

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

WORLD_MODEL = 'world_model'
WORLD_STATE = 'world_state'
COMMAND = 'command'
CMD_VEL = 'cmd_vel'
LEARNER_STATUS = 'learner_status'
LEARNER_EPISODES = 'learner_episodes'
CLOCK = '/clock'
DIAGNOSTICS = '/diagnostics'

# 10 Hz streams: reliable, so lockstep runs and recordings lose nothing, with a short queue so
# a slow subscriber gets recent cycles rather than an old backlog.
STREAM_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=10,
    reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
# Commands: reliable; only the newest matters, but none may be silently dropped in lockstep.
COMMAND_QOS = STREAM_QOS
# /clock as simulators publish it: reliable publishers match best-effort and reliable
# subscribers (rclpy's time source subscribes best-effort), and only the latest time counts.
CLOCK_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=1,
    reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
# Finished episodes: rare and each one matters; a late subscriber gets the recent ones.
EPISODES_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=100,
    reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
