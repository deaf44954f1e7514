# The mission briefing on hardware, loaded into /mission by robot.launch and operator.launch
# (in simulation sim_node publishes it from the mission file). docs/ros.md: mission briefing.
# Only what differs from MissionParams' defaults (agent/strategy_api.py): robot_speed 0.8 m/s
# (Scout-mini, as in the paper), turn_rate 1.5 rad/s, operator_speed 0.3 m/s, sensor_range and
# detection_range 8 m, comm_range 5 m (the strategies' model of eq:com; the relay uses measured
# quality), replan_period 2 s.
goal: [40.0, 12.0]     # [m] p_G in the world frame
robots: 2
