"""A Stage-style robot platform without Stage: the ROS-free parts.

Differential-drive kinematics with a collision stop (:mod:`.diff_drive`), a planar laser
on the core's ray casting (:mod:`.laser`), log-odds occupancy mapping (:mod:`.log_odds_mapper`),
footprints and map inflation (:mod:`.footprint`), a pure-pursuit path follower
(:mod:`.pure_pursuit`), the navigator's per-goal logic (:mod:`.navigation`) and the
simulated robots of a mission or world (:mod:`.stage_setup`). The rospy nodes over them
are in :mod:`bodyguards.ros` (``stage_platform``, ``mapper_node``, ``navigator_node``).
"""
