// The grid planner as a standalone node: `rosrun bodyguards grid_planner_node`.

#include <stdexcept>

#include <ros/ros.h>

#include "bodyguards/ros/grid_planner.hpp"

int main(int argc, char** argv) {
  ros::init(argc, argv, "grid_planner");
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  try {
    const bodyguards::GridPlanner planner(nh, pnh);
    ROS_INFO("grid planner ready (risk_range %.2f m, sample_step %.2f m, min_cluster_size %d)",
             planner.params().risk_range, planner.params().sample_step, planner.params().min_cluster_size);
    ros::spin();
  } catch (const std::invalid_argument& e) {
    ROS_FATAL("%s", e.what());
    return 1;
  }
  return 0;
}
