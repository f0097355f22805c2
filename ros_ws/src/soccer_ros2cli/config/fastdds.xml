<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS participant defaults for a ROS 2 graph on one machine, and for this ros2 subset,
  which has no daemon that already knows the graph.

  With ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST, a participant that misses a peer's initial
  announcements only finds it at the peer's next periodic announcement, by default every 3 s:
  measured here, a new node or `ros2 topic list` found a running node after 0.1 s or, about half
  the time, after 2 to 2.7 s. Announcing every 0.5 s bounds that to under 1 s (measured: 0.2 to
  0.9 s) for a few hundred bytes per second on loopback.

  The project's ros2 command, launcher and tests point FASTRTPS_DEFAULT_PROFILES_FILE here
  unless it is already set; set it yourself to use another profile.
-->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <participant profile_name="soccer_participant" is_default_profile="true">
    <rtps>
      <builtin>
        <discovery_config>
          <initialAnnouncements>
            <count>10</count>
            <period><nanosec>100000000</nanosec></period>
          </initialAnnouncements>
          <leaseAnnouncement><nanosec>500000000</nanosec></leaseAnnouncement>
        </discovery_config>
      </builtin>
    </rtps>
  </participant>
</profiles>
