"""The hierarchical learner: tile coding, Sarsa(lambda) skills, SMDP Q(lambda) selection.

Plain Python and numpy, no ROS inside; the learner node adapts it to the graph. Its code comes
with the learning-core issue.
"""
