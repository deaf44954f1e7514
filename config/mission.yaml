# The mission briefing on hardware, loaded into /mission by robot.launch and operator.launch
# (in simulation sim_node publishes it from the mission file). README: mission briefing.
goal: [40.0, 12.0]     # [m] p_G in the world frame
robot_speed: 0.8       # [m/s] (Scout-mini, as in the paper)
turn_rate: 1.5         # [rad/s]
operator_speed: 0.3    # [m/s]
sensor_range: 8.0      # [m]
detection_range: 8.0   # [m] adversaries in sight this close are detected (the sensor range, sec:problem)
comm_range: 5.0        # [m] the strategies' model of eq:com (the relay uses measured quality)
replan_period: 2.0     # [s] the operator's replanning period
robots: 2
