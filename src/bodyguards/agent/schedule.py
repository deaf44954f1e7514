"""The timing every agent loop shares, declared once for the simulator, the ROS graph and the relay."""

# [s] a robot's planning period (the operator's is the briefing's MissionParams.replan_period).
ROBOT_PLAN_PERIOD_S = 2.0

# [s] between an agent's repeated exchanges while in contact: the embedded simulator's exchanges
# and the ROS graph's packets.
EXCHANGE_PERIOD_S = 2.0

# [s] agents out of contact this long before they meet again: a new communication event (radios
# flicker at the edge of range).
EVENT_GAP_S = 10.0
