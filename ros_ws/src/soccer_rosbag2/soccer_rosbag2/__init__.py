"""rosbag2 bags in plain Python: what ``ros2 bag`` of this project writes and reads, as Jazzy's.

Writing (MCAP): ``writer`` (with ``metadata`` for metadata.yaml, ``definitions`` for the stored
message definitions and ``atomic`` for replacing files), ``recorder`` (which topics:
``topic_filter``; service events: ``service_events``). Reading (MCAP and sqlite3): ``reader``
(with rosbags), ``damage`` (checking and salvaging damaged MCAP files), ``reindex``. Replaying:
``player`` (with ``clock`` and ``keyboard``). ``summary`` is what ``info`` prints,
``console`` the log lines, ``command`` and ``verb`` the ``ros2 bag`` verbs. Nothing here knows
the soccer packages.
"""
