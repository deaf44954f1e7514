# The mission briefing on hardware, loaded into /mission by robot.launch and operator.launch
# (in simulation sim_node publishes it from the mission file). docs/ros.md: mission briefing.
# What differs from MissionParams' defaults (agent/strategy_api.py), and pose_error: robot_speed 0.8 m/s
# (Scout-mini, as in the paper), turn_rate 1.5 rad/s, operator_speed 0.3 m/s, sensor_range and
# detection_range 8 m, comm_range 5 m (the strategies' model of eq:com; the relay uses measured
# quality), replan_period 2 s, pose_error 0 m.
goal: [40.0, 12.0]     # [m] p_G in the world frame
robots: 2
pose_error: 0.0       # [m] how far a robot may misplace what it maps: its localisation error bound.
                      # Set it on real robots: the operator keeps that much farther from adversaries (E18).
