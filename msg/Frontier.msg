# A frontier cluster: known free cells next to unknown ones (Holz et al.).
geometry_msgs/Point centroid        # [m] mean of the cluster's cells
geometry_msgs/Point representative  # [m] the cluster cell nearest its centroid (a goal robots can reach)
uint32 size                         # cells in the cluster
