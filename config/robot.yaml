# robot_node: one robot's planner (docs/ros.md: robot_node).
# Every parameter defaults in the node itself (its read_params, or the config dataclass it fills);
# docs/ros.md: robot_node lists them with types, defaults and units. Set here only what differs for a
# site, e.g.
#   tick: 0.25
