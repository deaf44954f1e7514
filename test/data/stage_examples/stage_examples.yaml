# A short escort through stage_examples.world: from the first room, through the zoned
# door, to the far room's goal area.
world: stage_examples.world
resolution: 0.2
start: [1.5, 4.0]
goal: [10.5, 6.5]
robots: 2
comm_range: .inf
time_limit: 900
