// The grid planner as a nodelet: `bodyguards/GridPlannerNodelet`.

#include <memory>

#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include "bodyguards/ros/grid_planner.hpp"

namespace bodyguards {

/// @brief Nodelet wrapper of GridPlanner: topics in the nodelet's namespace, parameters in
/// its private namespace.
class GridPlannerNodelet : public nodelet::Nodelet {
 private:
  void onInit() override {
    // A parameter out of range throws: the manager reports the load as failed.
    planner_ = std::make_unique<GridPlanner>(getNodeHandle(), getPrivateNodeHandle());
    NODELET_INFO("grid planner ready (risk_range %.2f m, sample_step %.2f m, min_cluster_size %d)",
                 planner_->params().risk_range, planner_->params().sample_step,
                 planner_->params().min_cluster_size);
  }

  std::unique_ptr<GridPlanner> planner_;
};

}  // namespace bodyguards

PLUGINLIB_EXPORT_CLASS(bodyguards::GridPlannerNodelet, nodelet::Nodelet)
