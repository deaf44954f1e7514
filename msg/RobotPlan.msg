# A robot's current plan and mode.
Header header                   # stamp: when it was planned; frame_id: frame of the waypoints
string robot                    # e.g. "robot_0"
string mode                     # "explore", "return", "ring", "wait" or "idle"
bool has_target
geometry_msgs/Point target      # [m] the frontier, meeting point or waiting point (if has_target)
nav_msgs/Path path              # remaining waypoints
string rule                     # why it comes back while "return" or "wait" (agent/contacts.py), else "contact"
