#include "bodyguards/ros/grid_planner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <utility>

#include "bodyguards/core/distance.hpp"
#include "bodyguards/core/holes.hpp"
#include "bodyguards/core/simplify.hpp"
#include "bodyguards/ros/grid_conversions.hpp"

namespace bodyguards {

namespace {

template <typename T>
void require(bool ok, const std::string& name, const std::string& rule, T value) {
  if (ok) return;
  std::ostringstream s;
  s << "~" << name << ": must be " << rule << ", got " << value;
  throw std::invalid_argument(s.str());
}

std::string formatPoint(const geometry_msgs::Point& p) {
  std::ostringstream s;
  s.precision(3);
  s << std::fixed << "(" << p.x << ", " << p.y << ") m";
  return s.str();
}

std::string mapBounds(const GridView& g) {
  std::ostringstream s;
  s.precision(3);
  s << std::fixed << "[" << g.originX() << ", " << g.originX() + g.width() * g.resolution() << "] x ["
    << g.originY() << ", " << g.originY() + g.height() * g.resolution() << "] m";
  return s.str();
}

// Same geometry and cells: a republished map changes nothing (its stamp aside).
bool sameMap(const nav_msgs::OccupancyGrid& a, const nav_msgs::OccupancyGrid& b) {
  return a.header.frame_id == b.header.frame_id && a.info.width == b.info.width &&
         a.info.height == b.info.height && a.info.resolution == b.info.resolution &&
         a.info.origin == b.info.origin && a.data == b.data;
}

bool sameAdversaries(const AdversaryArray& a, const AdversaryArray& b) {
  return a.header.frame_id == b.header.frame_id && a.adversaries == b.adversaries;
}

}  // namespace

GridPlannerParams GridPlannerParams::fromParameters(const ros::NodeHandle& pnh) {
  GridPlannerParams p;
  pnh.param("risk_range", p.risk_range, p.risk_range);
  pnh.param("sample_step", p.sample_step, p.sample_step);
  pnh.param("min_cluster_size", p.min_cluster_size, p.min_cluster_size);
  pnh.param("hole_area", p.hole_area, p.hole_area);
  pnh.param("ignore_border", p.ignore_border, p.ignore_border);
  pnh.param("frontier_ignore_border", p.frontier_ignore_border, p.frontier_ignore_border);
  pnh.param("occupied_threshold", p.occupied_threshold, p.occupied_threshold);
  pnh.param("unsafe_value", p.unsafe_value, p.unsafe_value);
  pnh.param("shortcut_attempts", p.shortcut_attempts, p.shortcut_attempts);
  pnh.param("simplify_seed", p.simplify_seed, p.simplify_seed);
  pnh.param("publish_markers", p.publish_markers, p.publish_markers);
  p.validate();
  return p;
}

void GridPlannerParams::validate() const {
  require(risk_range > 0.0 && std::isfinite(risk_range), "risk_range", "a positive distance [m]", risk_range);
  require(sample_step > 0.0 && std::isfinite(sample_step), "sample_step", "a positive distance [m]",
          sample_step);
  require(min_cluster_size >= 1, "min_cluster_size", ">= 1 [cells]", min_cluster_size);
  require(hole_area >= 0.0 && std::isfinite(hole_area), "hole_area", ">= 0 [m^2]", hole_area);
  require(occupied_threshold >= 1 && occupied_threshold <= 100, "occupied_threshold", "in 1..100",
          occupied_threshold);
  require(unsafe_value >= 0 && unsafe_value <= 100, "unsafe_value", "in 0..100", unsafe_value);
  require(shortcut_attempts >= 0, "shortcut_attempts", ">= 0", shortcut_attempts);
  require(simplify_seed >= 0, "simplify_seed", ">= 0", simplify_seed);
}

GridPlanner::GridPlanner(ros::NodeHandle nh, ros::NodeHandle pnh)
    : params_(GridPlannerParams::fromParameters(pnh)) {
  constexpr bool latch = true;
  frontiers_pub_ = nh.advertise<FrontierArray>("frontiers", 1, latch);
  if (params_.publish_markers) {
    markers_pub_ = nh.advertise<visualization_msgs::MarkerArray>("frontier_markers", 1, latch);
  }
  zones_pub_ = nh.advertise<nav_msgs::OccupancyGrid>("potential_risk_zones", 1, latch);
  safe_pub_ = nh.advertise<nav_msgs::OccupancyGrid>("safe_map", 1, latch);
  plan_srv_ = nh.advertiseService("plan_path", &GridPlanner::onPlanPath, this);
  frontiers_srv_ = nh.advertiseService("get_frontiers", &GridPlanner::onGetFrontiers, this);
  map_sub_ = nh.subscribe("map", 1, &GridPlanner::onMap, this);
  adversaries_sub_ = nh.subscribe("adversaries", 1, &GridPlanner::onAdversaries, this);
}

void GridPlanner::onMap(const nav_msgs::OccupancyGrid::ConstPtr& msg) {
  try {
    validateGrid(*msg);
  } catch (const ConversionError& e) {
    ROS_ERROR("%s: dropped a malformed map: %s", map_sub_.getTopic().c_str(), e.what());
    return;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  if (map_ && sameMap(*map_, *msg)) return;
  map_ = msg;
  update();
}

void GridPlanner::onAdversaries(const AdversaryArray::ConstPtr& msg) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (adversaries_ && sameAdversaries(*adversaries_, *msg)) return;
  adversaries_ = msg;
  if (map_) update();
}

GridView GridPlanner::workingView() const {
  return toGridView(*layers_->map, layers_->working, params_.occupied_threshold);
}

GridView GridPlanner::safeView() const {
  return toGridView(*layers_->map, layers_->safe.grid, params_.occupied_threshold);
}

FrontierConfig GridPlanner::frontierConfig(int min_cluster_size) const {
  FrontierConfig fc;
  fc.min_cluster_size = min_cluster_size;
  fc.ignore_border = params_.frontier_ignore_border;
  return fc;
}

void GridPlanner::update() {
  const std::string& frame = map_->header.frame_id;
  Layers l;
  l.map = map_;
  try {
    const GridView raw = toGridView(*map_, params_.occupied_threshold);
    // The operator strategy's order: fill holes, then frontiers and eq:map-update on the result.
    l.working = fillUnknownHoles(raw, HoleConfig{params_.hole_area});
    const GridView grid = toGridView(*map_, l.working, params_.occupied_threshold);
    l.frontiers = findFrontiers(grid, frontierConfig(params_.min_cluster_size));

    std::vector<AdversaryCell> adversaries;
    if (adversaries_) {
      const std::string& adv_frame = adversaries_->header.frame_id;
      if (!adv_frame.empty() && adv_frame != frame) {
        // No tf here: positions in another frame cannot be placed on this map.
        ROS_ERROR_THROTTLE(10.0, "%s: frame '%s' differs from the map frame '%s'; these adversaries are ignored",
                  adversaries_sub_.getTopic().c_str(), adv_frame.c_str(), frame.c_str());
      } else {
        adversaries = toAdversaryCells(grid, *adversaries_, params_.risk_range, &l.skipped);
      }
    }
    if (!l.skipped.empty()) {
      std::string ids;
      for (const std::string& id : l.skipped) ids += (ids.empty() ? "" : ", ") + id;
      ROS_WARN_THROTTLE(10.0, "%s: adversaries not on the map %s are left out of the risk regions: %s",
                        adversaries_sub_.getTopic().c_str(), mapBounds(grid).c_str(), ids.c_str());
    }
    RiskZoneConfig zc;
    zc.risk_range = params_.risk_range;
    zc.sample_step = params_.sample_step;
    zc.ignore_border = params_.ignore_border;
    zc.min_cluster_size = params_.min_cluster_size;
    UpdateSafeConfig uc;
    uc.unsafe_value = static_cast<std::int8_t>(params_.unsafe_value);
    l.safe = computeSafeMap(grid, adversaries, zc, uc, &raw);  // sight through filled pockets
  } catch (const std::invalid_argument& e) {
    // Validated above, so this is a core limit the message check does not know about.
    ROS_ERROR("%s: map not processed: %s", map_sub_.getTopic().c_str(), e.what());
    return;
  }
  layers_ = std::move(l);

  const GridView grid = workingView();
  std_msgs::Header header = map_->header;
  frontiers_pub_.publish(toFrontierArray(grid, layers_->frontiers, header));
  if (params_.publish_markers) markers_pub_.publish(toFrontierMarkers(grid, layers_->frontiers, header));
  zones_pub_.publish(maskToOccupancyGrid(*map_, layers_->safe.zones));
  safe_pub_.publish(toOccupancyGrid(*map_, layers_->safe.grid));
}

bool GridPlanner::onPlanPath(PlanPath::Request& req, PlanPath::Response& res) {
  std::lock_guard<std::mutex> lock(mutex_);
  res.found = false;
  res.length = std::numeric_limits<double>::infinity();
  if (!layers_) {
    res.message = "no map received yet on " + map_sub_.getTopic();
    return true;
  }
  PathConfig pc;
  if (req.mode == PlanPath::Request::KNOWN_ONLY) {
    pc.traversal = Traversal::KnownFree;
  } else if (req.mode == PlanPath::Request::UNKNOWN_FREE) {
    pc.traversal = Traversal::UnknownFree;
  } else {
    res.message = "mode: " + std::to_string(req.mode) + " is neither KNOWN_ONLY (0) nor UNKNOWN_FREE (1)";
    return true;
  }
  const GridView grid = req.avoid_risk ? safeView() : workingView();
  const std::optional<Cell> start = worldToCell(grid, req.start);
  const std::optional<Cell> goal = worldToCell(grid, req.goal);
  if (!start || !goal) {
    res.message = std::string(!start ? "start " + formatPoint(req.start) : "goal " + formatPoint(req.goal)) +
                  " is outside the map " + mapBounds(grid);
    return true;
  }
  const GridPath path = astar(grid, *start, *goal, pc);
  std_msgs::Header header;
  header.frame_id = layers_->map->header.frame_id;
  header.stamp = ros::Time::now();
  res.path.header = header;
  if (!path.found()) {
    res.message = "no path from " + formatPoint(req.start) + " to " + formatPoint(req.goal) +
                  (pc.traversal == Traversal::KnownFree ? " through known free cells" : " with unknown as free") +
                  (req.avoid_risk ? " of the safe map" : "");
    return true;
  }
  res.found = true;
  res.length = path.length;
  res.path = toPathMsg(grid, path.cells, header);
  if (req.simplify && path.cells.size() > 2) {
    SimplifyConfig sc;
    sc.traversal = pc.traversal;
    sc.shortcut_attempts = params_.shortcut_attempts;
    sc.seed = static_cast<std::uint32_t>(params_.simplify_seed);
    try {
      const WorldPath simple = simplifyPath(grid, path.cells, sc);
      res.length = simple.length;
      res.path = toPathMsg(simple.points, header);
    } catch (const CoreError& e) {
      // A start cell A* may leave but not enter (e.g. marked occupied under the robot) is
      // not passable step by step: keep the grid path.
      res.message = std::string("not simplified: ") + e.what();
    }
  }
  return true;
}

bool GridPlanner::onGetFrontiers(GetFrontiers::Request& req, GetFrontiers::Response& res) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!layers_) {
    res.frontiers.header.stamp = ros::Time::now();
    return true;  // no map yet: no frontiers
  }
  const int min_size = req.min_cluster_size == 0 ? params_.min_cluster_size
                                                  : static_cast<int>(std::min<std::uint32_t>(req.min_cluster_size, 1u << 30));
  const GridView grid = req.safe_map ? safeView() : workingView();
  if (!req.safe_map && min_size == params_.min_cluster_size) {
    res.frontiers = toFrontierArray(grid, layers_->frontiers, layers_->map->header);
  } else {
    res.frontiers = toFrontierArray(grid, findFrontiers(grid, frontierConfig(min_size)), layers_->map->header);
  }
  return true;
}

}  // namespace bodyguards
