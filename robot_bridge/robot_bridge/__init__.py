"""The real-robot side of the graph: the UDP wire protocol, the bridge node, a robot emulator.

Its code comes with the robot-bridge issue.
"""
