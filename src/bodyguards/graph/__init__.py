"""The ROS graph's logic without ROS: frames and map merging, packets, links, path following.

The rospy nodes in :mod:`bodyguards.ros` convert messages to these types and back; everything
that decides something lives here, where pytest can test it without a ROS master.
"""
