"""rosbag2 MCAP bags: what ``ros2 bag`` of this project writes and reads."""
