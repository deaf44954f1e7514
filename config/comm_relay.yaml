# comm_relay: the comm-relay filter (docs/ros.md: comm_relay).
# Every parameter defaults in the node itself (its read_params, or the config dataclass it fills);
# docs/ros.md: comm_relay lists them with types, defaults and units. Set here only what differs for a
# site, e.g.
#   link_period: 1.0
