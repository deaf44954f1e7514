# A static adversary: where it is and how far its line of sight is dangerous.
string id                         # stable name, e.g. "adv_3"
geometry_msgs/Point position      # [m], in header.frame_id of the carrying message
float64 risk_range                # [m] radius of the risk region (def:dangerous-region)
