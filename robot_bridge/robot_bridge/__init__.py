"""The real-robot side of the graph: the UDP wire protocol, the bridge node, a robot emulator.

``protocol`` is the datagram format (PROTOCOL.md), ``link`` the bridge's UDP end with its
counters, ``node`` the ROS node, ``emulator`` a stand-in robot on loopback.
"""
