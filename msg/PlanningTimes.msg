# Planner calls of one agent node since its previous report (summary.json's planning_ms in a ROS run).
string agent     # "robot_<i>" or "operator"
string[] kinds   # per call: its kind ("robot_cycle", "operator", "return_opt", ...)
float64[] ms     # per call: how long it took [ms]
