"""What every agent layer speaks and runs: plans, views, knowledge, mission parameters, the radio
condition, and the agent runtime (planning schedule, packets, knowledge merge, plan following)
that the embedded simulator, the ROS nodes and the Stage platform share."""
