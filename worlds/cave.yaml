world: cave.world
resolution: 0.2
start: [5.9, 22.5]
goal: [46.1, 7.7]
adversaries:
  - {position: [20.3, 8.9], risk_range: 3.0}
  - {position: [18.3, 35.7], risk_range: 3.0}
  - {position: [28.5, 35.3], risk_range: 3.0}
  - {position: [46.7, 18.3], risk_range: 3.0}
  - {position: [33.1, 12.3], risk_range: 3.0}
  - {position: [17.9, 48.7], risk_range: 3.0}
  - {position: [53.3, 32.1], risk_range: 3.0}
robots: 3
