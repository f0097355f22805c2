"""rosbag2 MCAP bags in plain Python: what ``ros2 bag`` of this project writes and reads.

``reader``, ``writer`` (with ``metadata`` and the message ``definitions`` it stores),
``recorder``, ``player`` and ``summary`` (what ``info`` prints); ``command`` holds the
``ros2 bag`` verbs. Nothing here knows the soccer packages.
"""
