"""What a world model is: the plain dataclass, its message conversion, topics and QoS.

Validation, tracking, features and the world-model node come with the graph issue.
"""
