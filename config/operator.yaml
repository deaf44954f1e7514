# operator_node: the operator's tablet (README: operator_node).
tick: 0.5             # [s] loop period
packet_period: 2.0    # [s] between packets to whoever is in contact
contact_timeout: 3.0  # [s]
startup_timeout: 60.0 # [s wall]
map_frame: operator/map
world_frame: world
