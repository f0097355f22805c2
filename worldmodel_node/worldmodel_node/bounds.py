"""The bounds every field of a world model must keep, said once for every check of them.

``processing.validate`` checks a world model against them, in the world-model node and in the
robot bridge alike (the bridge validates every datagram it decodes, and
``robot_bridge/PROTOCOL.md`` lists the same bounds for firmware). Positions are bounded by the
field (``field.FieldConfig``) widened by ``ProcessingConfig.field_margin``; everything else by
the constants here. A value beyond its bound is refused, never clamped or wrapped. Flags and
the source id have no bound beyond their type.
"""

from __future__ import annotations

import math

MAX_STAMP = 2.0**31
"""Stamps are seconds in [0, 2^31): what a ROS time (int32 seconds) can carry."""
ANGLE_TOLERANCE = 1e-6
"""Radians a heading may lie beyond [-pi, pi]: rounding only (pi in single precision is
8.7e-8 rad above pi). Headings are not wrapped: one further out is refused."""
MAX_HEADING = math.pi + ANGLE_TOLERANCE
"""Largest |heading| accepted, radians (own theta and every opponent's)."""
MAX_SPEED = 20.0
"""Faster robots or balls are not believed, metres per second (the robots drive at 1 m/s, a
strong kick gives the ball 4.5 m/s)."""
MAX_OMEGA = 4 * math.pi
"""Faster turning is not believed, radians per second: two turns a second, four times the
robots' rotational speed limit (sim_node's ``RobotConfig.max_omega``, pi rad/s), leaving room
for a robot spun by a collision (the simulator measures up to about 4.1 rad/s)."""
MAX_OPPONENTS = 4
"""Opponents one world model may list (the robot link's datagram has this many slots)."""
COUNTER_BITS = {'cycle': 64, 'episode': 32, 'goals_for': 16, 'goals_against': 16}
"""Width of each counter's unsigned field in ``WorldModel.msg`` (and in the datagram): a
counter lies in [0, 2^bits)."""
TRACK_ID_BITS = 8
"""Width of an opponent's track id (``Opponent.msg`` uint8): ids lie in [0, 2^8)."""
