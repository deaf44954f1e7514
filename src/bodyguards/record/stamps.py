"""Stamps of mission time on ROS time, for the bags, the simulator node and the Stage platform."""

# ROS time 0 means "unset": mission time t is stamped t + 1 s.
TIME_OFFSET_S = 1.0
