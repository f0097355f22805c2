"""Bringing the soccer graph up: the demo, child-process handling, the ros2 command subset."""
