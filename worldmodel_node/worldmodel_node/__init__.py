"""What a world model is, and how it becomes the learner's world state.

The plain dataclass (``model``), the field's geometry (``field``, ``geometry``), the learner's
features (``features``), validation, source following, tracking and events (``processing``),
message conversion (``msgconv``), topics and QoS (``topics``) and node helpers
(``node_support``). The world-model node itself comes with the graph issue.
"""
