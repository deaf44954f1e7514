# robot_node: one robot's planner (README: robot_node).
tick: 0.5             # [s] loop period: pose, plan, drive, publish, send
plan_period: 2.0      # [s] replanning period (a robot without waypoints plans every tick)
packet_period: 2.0    # [s] between packets to whoever is in contact
contact_timeout: 3.0  # [s] an agent heard within this is in contact
event_gap: 10.0       # [s] a robot heard again after this long is a new meeting: replan now
map_period: 1.0       # [s] merged map (on change) and markers published at most this often
goal_tolerance: 0.15  # [m] plan waypoints this close to a straight leg are not goals for move_base
lookahead: 1.0        # [m] the next goal is sent this far before reaching the current one
startup_timeout: 60.0 # [s wall] waiting for the mission briefing and the world frame
world_frame: world
