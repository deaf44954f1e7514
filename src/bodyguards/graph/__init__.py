"""The ROS graph's logic without ROS: the mission briefing, packet limits, links, the simulated world.

The rospy nodes in :mod:`bodyguards.ros` convert messages to these types and back; everything
that decides something lives here or in :mod:`bodyguards.agent` (the agent runtime, its
packets, frames and path following), where pytest can test it without a ROS master.
"""
