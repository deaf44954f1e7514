# What one agent hands another when eq:com holds: its map, adversaries and view of the operator.
Header header                       # stamp: when it was sent; frame_id: frame of the map and points
string sender                       # "robot_0" ... or "operator"
string receiver                     # intended receiver, or "" for anyone in contact
uint32 seq                          # sender's packet counter (the relay logs drops by it)
nav_msgs/OccupancyGrid map          # the sender's local map (0 x 0 cells: none yet)
uint8[] cleared                     # per map cell, row-major like map.data: 1 where the sender
                                    # has checked the cell for adversaries (within detection range); empty: none
bodyguards/Adversary[] adversaries  # adversaries the sender knows
time operator_stamp                 # when the sender last heard the operator's plan (0: never)
nav_msgs/Path operator_plan         # the operator's plan as the sender knows it
bool has_temporary_goal
geometry_msgs/Point temporary_goal  # [m] the operator's temporary goal (if has_temporary_goal)
bodyguards/Appointment[] appointments  # the sender's planned ring meetings
bodyguards/RobotPlan plan           # the sender's own plan (empty robot name for the operator)
string[] acked                      # agents the sender has packets from ...
uint32[] acked_seq                  # ... and the seq of the latest of each (same order)
