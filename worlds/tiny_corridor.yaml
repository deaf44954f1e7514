world: tiny_corridor.world
resolution: 0.2
start: [0.7, 1.0]
goal: [11.3, 1.0]
adversaries:
  - {position: [6.0, 1.0], risk_range: 3.0}
robots: 1
