# A planned ring meeting (eq:meeting-point): with whom, where and when.
string peer                 # the other robot, e.g. "robot_1"
geometry_msgs/Point point   # [m] p+_ij, in the frame of the carrying message
time stamp                  # t+_ij
