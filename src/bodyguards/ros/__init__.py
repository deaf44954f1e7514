"""rospy nodes of the BodyGuards ROS graph (the only package that imports rospy)."""
