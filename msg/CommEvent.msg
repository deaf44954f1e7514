# A communication event: a meeting between robots, or a robot's return to the operator.
Header header                   # stamp: when it happened; frame_id: frame of position
string kind                     # "meeting" or "return"
string[] agents                 # who took part, e.g. ["robot_0", "operator"]
geometry_msgs/Point position    # where [m]
