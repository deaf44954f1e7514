"""Mission records: ROS 1 bags."""
