world: office.world
resolution: 0.2
start: [2.5, 47.5]
goal: [47.5, 2.5]
adversaries:
  - {position: [40.9, 29.7], risk_range: 3.0}
  - {position: [15.7, 10.7], risk_range: 3.0}
  - {position: [12.7, 43.7], risk_range: 3.0}
  - {position: [38.9, 35.3], risk_range: 3.0}
  - {position: [35.1, 5.1], risk_range: 3.0}
  - {position: [10.5, 30.1], risk_range: 3.0}
robots: 3
