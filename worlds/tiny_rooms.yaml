world: tiny_rooms.world
resolution: 0.2
start: [1.5, 1.5]
goal: [14.5, 10.5]
adversaries:
  - {position: [4.0, 9.0], risk_range: 3.0}
  - {position: [13.5, 1.0], risk_range: 3.0}
robots: 2
