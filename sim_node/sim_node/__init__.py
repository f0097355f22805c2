"""The simulator: field, robot drive and perception (plain Python), and the ROS node around it."""
