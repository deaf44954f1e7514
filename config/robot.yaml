# robot_node: one robot's planner (README: robot_node).
tick: 0.5             # [s] loop period: pose, plan, drive, publish, send
# plan_period, packet_period, contact_timeout, event_gap: graph.agent.RuntimeConfig's defaults
map_period: 1.0       # [s] merged map (on change) and markers published at most this often
goal_tolerance: 0.15  # [m] plan waypoints this close to a straight leg are not goals for move_base
lookahead: 1.0        # [m] the next goal is sent this far before reaching the current one
startup_timeout: 60.0 # [s wall] waiting for the mission briefing and the world frame
world_frame: world
