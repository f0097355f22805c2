"""The project's subset of the ``ros2`` command, for ROS 2 installed from PyPI wheels.

Laid out like ros2cli: ``main`` dispatches to one module per command (``run``, ``pkg``, ``node``,
``topic``, ``service``, ``param``, ``interface``, and those other packages register, as
soccer_rosbag2 does ``bag``), each of whose verbs returns an exit code or raises
``api.errors.CliError`` to refuse; shared helpers live in ``api``. Where a real ROS 2
installation is sourced, ``main`` hands over to its ``ros2`` instead. Nothing here knows the
soccer packages.
"""
