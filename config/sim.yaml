# sim_node: the embedded simulator behind ROS interfaces (docs/ros.md: sim_node).
# Every parameter defaults in the node itself (its read_params, or the config dataclass it fills);
# docs/ros.md: sim_node lists them with types, defaults and units. Set here only what differs for a
# site, e.g.
#   dt: 0.25
