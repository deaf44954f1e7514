# The frontiers of one map.
Header header                     # stamp and frame of the map they were computed on
bodyguards/Frontier[] frontiers
