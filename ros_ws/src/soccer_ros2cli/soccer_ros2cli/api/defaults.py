"""The verbs' default waits and limits, in one place, each with where the real tool has it.

Where ros2cli asks a daemon, which already knows the graph, this subset has to discover the
graph first; the spin times below are that discovery.
"""

from __future__ import annotations

DISCOVERY_TIMEOUT = 5.0
"""How long ``topic echo`` and ``topic hz`` wait for the topic they name to be discovered,
seconds (their ``--spin-time``)."""
LIST_SPIN_TIME = 1.5
"""How long the verbs that look at the graph listen to it first, seconds (``--spin-time``; the
real tool's 0.5 s only applies without its daemon). With this package's Fast DDS profile
(config/fastdds.xml) peers announce themselves every 0.5 s and are found within 0.2 to 0.9 s
here; without it, it can take up to 3 s. Verbs that look for one node, topic or service stop
listening as soon as it is seen."""
NODE_TIMEOUT = 1
"""``ros2 param``'s ``--timeout``: seconds to wait for the node after discovery (ros2param's
verbs: ``default=1``); negative waits for ever, as ros2cli's ``wait_for``."""
PARAMETER_SERVICE_TIMEOUT = 5.0
"""How long ``ros2 param`` waits for a node's parameter services, seconds (ros2param.api's
``wait_for_services(timeout_sec=5.0)``)."""
TRUNCATE_LENGTH = 128
"""``topic echo``'s ``--truncate-length`` for strings, bytes and arrays (ros2topic's
``DEFAULT_TRUNCATE_LENGTH``)."""
ECHO_QOS_PROFILE = 'sensor_data'
"""The QoS preset ``topic echo`` starts from before matching the publishers (ros2topic)."""
TEARDOWN_TIMEOUT = 15.0
"""How long a verb's hidden node may take to be destroyed before the verb ends with exit status
1 and its stacks on stderr, seconds (the real tool waits for ever). It takes milliseconds; the
middleware has been seen to hang there (ros2/rclpy#1453)."""
