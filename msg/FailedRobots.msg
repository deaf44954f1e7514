# The robots that have failed so far: each has stopped and fallen silent for good.
# In simulation sim_node's fault injector publishes it (latched) when a robot fails; the
# simulated bodies (sim_node, stage_sim) stop and the comm relay carries nothing from or to them.
Header header
string[] robots   # robot_<i>
float64[] times   # [s] mission time each one failed
