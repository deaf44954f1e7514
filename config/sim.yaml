# sim_node: the embedded simulator behind ROS interfaces (README: sim_node).
dt: 0.5             # [s] simulation step (and /clock granularity), as the embedded simulator
map_period: 1.0     # [s] robots' own maps are published on change, at most this often
time_limit: 0.0     # [s] mission time limit; 0: the mission file's
comm_range: 0.0     # [m] override of the mission's communication range; 0: the mission's
world_frame: world
