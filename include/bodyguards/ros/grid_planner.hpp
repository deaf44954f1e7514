#pragma once
/// @file grid_planner.hpp
/// @brief The grid planner behind the `bodyguards/GridPlannerNodelet` nodelet and the
/// `grid_planner_node` node: frontiers, potential risk zones and the safe map of the latest
/// map, and A* path and frontier services, all computed by the core.

#include <cstdint>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <bodyguards/AdversaryArray.h>
#include <bodyguards/GetFrontiers.h>
#include <bodyguards/PlanPath.h>
#include <nav_msgs/OccupancyGrid.h>
#include <ros/ros.h>

#include "bodyguards/core/frontiers.hpp"
#include "bodyguards/core/grid.hpp"
#include "bodyguards/core/risk.hpp"

namespace bodyguards {

/// @brief Parameters of the grid planner (private namespace; README "ROS graph ›
/// grid_planner" lists them). The defaults are the operator strategy's (OperatorParams),
/// so the safe map equals strategy/operator.py's safe_operator_map().
struct GridPlannerParams {
  /// @brief Radius of the potential-risk-zone discs [m], > 0; also the risk range of an
  /// adversary whose message gives none (risk_range <= 0 or NaN).
  double risk_range = 3.0;
  /// @brief Boundary sampling step of the potential risk zones [m], > 0.
  double sample_step = 0.4;
  /// @brief Frontier clusters smaller than this are not published and give no zone [cells], >= 1.
  int min_cluster_size = 3;
  /// @brief Unknown pockets up to this area are filled as occupied before anything else
  /// [m^2], >= 0 (0: none).
  double hole_area = 0.3;
  /// @brief Potential risk zones take no boundary points on the grid's outermost cells (∂W).
  bool ignore_border = true;
  /// @brief Published frontiers exclude cells on the grid's outermost cells.
  bool frontier_ignore_border = false;
  /// @brief Known values at or above it are occupied [%], 1..100.
  int occupied_threshold = 50;
  /// @brief Value written into known risk cells of the safe map [%], 0..100.
  int unsafe_value = kOccupied;
  /// @brief Random OMPL shortcut attempts after the greedy pass [attempts], >= 0.
  int shortcut_attempts = 32;
  /// @brief Seed of the path simplifier (same request, same path), >= 0.
  int simplify_seed = 1;
  /// @brief Publish `frontier_markers`.
  bool publish_markers = true;

  /// @brief Reads every parameter from @p pnh (the private namespace), defaults above.
  /// @throws std::invalid_argument naming the parameter if a value is out of range
  static GridPlannerParams fromParameters(const ros::NodeHandle& pnh);
  /// @brief Throws std::invalid_argument naming the first parameter out of range.
  void validate() const;
};

/// @brief Holds the latest map and adversaries and serves the planner's topics.
///
/// Topics and services are relative to the node handle given: subscribes `map`
/// (nav_msgs/OccupancyGrid) and `adversaries` (bodyguards/AdversaryArray); publishes
/// `frontiers` (bodyguards/FrontierArray), `frontier_markers` (visualization_msgs/MarkerArray),
/// `potential_risk_zones` and `safe_map` (nav_msgs/OccupancyGrid), all latched, whenever the map
/// or the adversaries change; serves `plan_path` (bodyguards/PlanPath) and `get_frontiers`
/// (bodyguards/GetFrontiers). A malformed map is logged with ROS_ERROR and dropped.
class GridPlanner {
 public:
  /// @param nh node handle for topics and services
  /// @param pnh private node handle for parameters
  /// @throws std::invalid_argument naming a parameter that is out of range
  GridPlanner(ros::NodeHandle nh, ros::NodeHandle pnh);

  GridPlanner(const GridPlanner&) = delete;
  GridPlanner& operator=(const GridPlanner&) = delete;

  /// @brief The parameters in use.
  const GridPlannerParams& params() const { return params_; }

 private:
  /// What one map (with the adversaries known then) gives; views borrow `map` and `working`.
  struct Layers {
    nav_msgs::OccupancyGrid::ConstPtr map;
    std::vector<std::int8_t> working;  // the map with unknown holes filled
    std::vector<FrontierCluster> frontiers;  // of `working`
    SafeMap safe;                       // Z_h, D_h and UpdateSafe of `working`
    std::vector<std::string> skipped;   // adversaries that could not be put on the grid
  };

  void onMap(const nav_msgs::OccupancyGrid::ConstPtr& msg);
  void onAdversaries(const AdversaryArray::ConstPtr& msg);
  bool onPlanPath(PlanPath::Request& req, PlanPath::Response& res);
  bool onGetFrontiers(GetFrontiers::Request& req, GetFrontiers::Response& res);

  /// Recomputes the layers of the current map and adversaries and publishes them.
  void update();
  GridView workingView() const;
  GridView safeView() const;
  FrontierConfig frontierConfig(int min_cluster_size) const;

  GridPlannerParams params_;
  ros::Subscriber map_sub_;
  ros::Subscriber adversaries_sub_;
  ros::Publisher frontiers_pub_;
  ros::Publisher markers_pub_;
  ros::Publisher zones_pub_;
  ros::Publisher safe_pub_;
  ros::ServiceServer plan_srv_;
  ros::ServiceServer frontiers_srv_;

  std::mutex mutex_;  // guards everything below (a nodelet may run callbacks in parallel)
  nav_msgs::OccupancyGrid::ConstPtr map_;
  AdversaryArray::ConstPtr adversaries_;
  std::optional<Layers> layers_;
};

}  // namespace bodyguards
