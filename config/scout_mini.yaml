# AgileX Scout-mini: what the navigator (navigator_node), stage_sim and, on a real robot,
# move_base need to know about the base (docs/ros.md: "Stage-style platform").
# Body 612 mm x 580 mm x 245 mm, four-wheel differential (skid) steering, top speed 3 m/s
# (Weston Robot's Scout Mini specification; AgileX quotes 10 km/h). The limits below are the
# paper's mission limits (Sec. VI-A: 0.8 m/s, 1.5 rad/s), well inside the base's own.

# Outline in base_link, x forward [m]; also move_base's costmap footprint.
footprint: [[0.306, 0.290], [-0.306, 0.290], [-0.306, -0.290], [0.306, -0.290]]
max_speed: 0.8          # [m/s]
max_turn_rate: 1.5      # [rad/s]
goal_tolerance: 0.2     # [m] navigator: a goal this close is reached
lookahead: 0.6          # [m] navigator: pure-pursuit lookahead
# inflation_radius: -1  # [m] navigator: < 0 means the footprint's inscribed radius (0.29 m)

# move_base's local planner when this file is loaded into a real move_base's namespace
# (launch/robot.launch); ignored by the BodyGuards nodes.
DWAPlannerROS:
  max_vel_x: 0.8
  min_vel_x: -0.2
  max_vel_trans: 0.8
  min_vel_trans: 0.05
  max_vel_theta: 1.5
  min_vel_theta: 0.2
  acc_lim_x: 1.0
  acc_lim_theta: 2.0
  xy_goal_tolerance: 0.2
  yaw_goal_tolerance: 6.3   # the BodyGuards goals have no meaningful heading
