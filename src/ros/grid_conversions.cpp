#include "bodyguards/ros/grid_conversions.hpp"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <utility>

namespace bodyguards {

namespace {

// Quaternion components below this count as zero: a map rotated by less than ~1e-6 rad is
// axis-aligned for any grid a robot can hold.
constexpr double kRotationEps = 1e-6;

std::string str(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

std_msgs::ColorRGBA color(float r, float g, float b, float a) {
  std_msgs::ColorRGBA c;
  c.r = r;
  c.g = g;
  c.b = b;
  c.a = a;
  return c;
}

geometry_msgs::Quaternion yawQuaternion(double yaw) {
  geometry_msgs::Quaternion q;
  q.z = std::sin(yaw / 2.0);
  q.w = std::cos(yaw / 2.0);
  return q;
}

}  // namespace

double decimalResolution(float resolution) {
  char buf[64];
  const std::to_chars_result r = std::to_chars(buf, buf + sizeof(buf) - 1, resolution);
  if (r.ec != std::errc()) return resolution;
  *r.ptr = '\0';
  return std::strtod(buf, nullptr);
}

void validateGrid(const nav_msgs::OccupancyGrid& msg) {
  const auto& info = msg.info;
  if (info.width == 0 || info.height == 0) {
    throw ConversionError("info.width/height: must be positive, got " + std::to_string(info.width) +
                          "x" + std::to_string(info.height));
  }
  // The core indexes cells with int.
  if (info.width > 1u << 30 || info.height > 1u << 30 ||
      static_cast<std::uint64_t>(info.width) * info.height > (1ull << 31)) {
    throw ConversionError("info.width/height: " + std::to_string(info.width) + "x" +
                          std::to_string(info.height) + " is too large");
  }
  const std::uint64_t expected = static_cast<std::uint64_t>(info.width) * info.height;
  if (msg.data.size() != expected) {
    throw ConversionError("data: " + std::to_string(msg.data.size()) + " cells, expected width*height = " +
                          std::to_string(info.width) + "*" + std::to_string(info.height) + " = " +
                          std::to_string(expected));
  }
  if (!(info.resolution > 0.0f) || !std::isfinite(info.resolution)) {
    throw ConversionError("info.resolution: must be a positive finite number [m/cell], got " +
                          str(info.resolution));
  }
  const auto& p = info.origin.position;
  if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
    throw ConversionError("info.origin.position: must be finite [m], got (" + str(p.x) + ", " +
                          str(p.y) + ", " + str(p.z) + ")");
  }
  const auto& q = info.origin.orientation;
  if (!(std::abs(q.x) < kRotationEps && std::abs(q.y) < kRotationEps && std::abs(q.z) < kRotationEps)) {
    throw ConversionError("info.origin.orientation: must be the identity (axis-aligned grid), got (" +
                          str(q.x) + ", " + str(q.y) + ", " + str(q.z) + ", " + str(q.w) + ")");
  }
}

GridView toGridView(const nav_msgs::OccupancyGrid& msg, int occupied_threshold) {
  return toGridView(msg, msg.data, occupied_threshold);
}

GridView toGridView(const nav_msgs::OccupancyGrid& msg, const std::vector<std::int8_t>& cells,
                    int occupied_threshold) {
  validateGrid(msg);
  if (cells.size() != msg.data.size()) {
    throw ConversionError("cells: " + std::to_string(cells.size()) + " entries for a " +
                          std::to_string(msg.info.width) + "x" + std::to_string(msg.info.height) + " grid");
  }
  try {
    return GridView(cells.data(), static_cast<int>(msg.info.width), static_cast<int>(msg.info.height),
                    decimalResolution(msg.info.resolution), msg.info.origin.position.x, msg.info.origin.position.y,
                    occupied_threshold);
  } catch (const CoreError& e) {
    throw ConversionError(e.what());
  }
}

Point2 toPoint2(const geometry_msgs::Point& p) { return {p.x, p.y}; }

geometry_msgs::Point toPointMsg(const Point2& p) {
  geometry_msgs::Point out;
  out.x = p.x;
  out.y = p.y;
  return out;
}

std::optional<Cell> worldToCell(const GridView& grid, const geometry_msgs::Point& p) {
  if (!std::isfinite(p.x) || !std::isfinite(p.y)) return std::nullopt;
  // Range-checked in floating point first: casting a huge value to int is undefined.
  const double fx = std::floor((p.x - grid.originX()) / grid.resolution());
  const double fy = std::floor((p.y - grid.originY()) / grid.resolution());
  if (fx < 0.0 || fy < 0.0 || fx >= grid.width() || fy >= grid.height()) return std::nullopt;
  const Cell c = grid.cellAt(toPoint2(p));
  if (!grid.contains(c)) return std::nullopt;
  return c;
}

geometry_msgs::Point cellToWorld(const GridView& grid, const Cell& c) {
  return toPointMsg(grid.center(c));
}

std::vector<AdversaryCell> toAdversaryCells(const GridView& grid, const AdversaryArray& msg,
                                            double default_risk_range, std::vector<std::string>* skipped) {
  std::vector<AdversaryCell> out;
  out.reserve(msg.adversaries.size());
  for (std::size_t k = 0; k < msg.adversaries.size(); ++k) {
    const Adversary& a = msg.adversaries[k];
    const std::optional<Cell> cell = worldToCell(grid, a.position);
    if (!cell) {
      if (skipped) skipped->push_back(a.id.empty() ? "#" + std::to_string(k) : a.id);
      continue;
    }
    const bool own_range = a.risk_range > 0.0 && std::isfinite(a.risk_range);
    out.push_back({*cell, own_range ? a.risk_range : default_risk_range});
  }
  return out;
}

FrontierArray toFrontierArray(const GridView& grid, const std::vector<FrontierCluster>& frontiers,
                              const std_msgs::Header& header) {
  FrontierArray out;
  out.header = header;
  out.frontiers.reserve(frontiers.size());
  const double res = grid.resolution();
  for (const FrontierCluster& f : frontiers) {
    Frontier m;
    // The core's centroid is a mean cell coordinate [cells]; +0.5 puts it at cell centres.
    m.centroid.x = grid.originX() + (f.centroid_x + 0.5) * res;
    m.centroid.y = grid.originY() + (f.centroid_y + 0.5) * res;
    m.representative = cellToWorld(grid, f.representative);
    m.size = static_cast<std::uint32_t>(f.size());
    out.frontiers.push_back(m);
  }
  return out;
}

visualization_msgs::MarkerArray toFrontierMarkers(const GridView& grid,
                                                  const std::vector<FrontierCluster>& frontiers,
                                                  const std_msgs::Header& header) {
  visualization_msgs::MarkerArray out;
  visualization_msgs::Marker clear;
  clear.header = header;
  clear.action = visualization_msgs::Marker::DELETEALL;
  out.markers.push_back(clear);
  const double res = grid.resolution();
  for (std::size_t k = 0; k < frontiers.size(); ++k) {
    const FrontierCluster& f = frontiers[k];
    visualization_msgs::Marker cells;
    cells.header = header;
    cells.ns = "frontier_cells";
    cells.id = static_cast<int>(k);
    cells.type = visualization_msgs::Marker::CUBE_LIST;
    cells.action = visualization_msgs::Marker::ADD;
    cells.pose.orientation.w = 1.0;
    cells.scale.x = cells.scale.y = res;
    cells.scale.z = 0.05;
    cells.color = color(0.1f, 0.4f, 1.0f, 0.8f);
    cells.points.reserve(f.cells.size());
    for (int i : f.cells) cells.points.push_back(cellToWorld(grid, grid.cell(static_cast<std::size_t>(i))));
    out.markers.push_back(std::move(cells));

    visualization_msgs::Marker goal;
    goal.header = header;
    goal.ns = "frontier_goals";
    goal.id = static_cast<int>(k);
    goal.type = visualization_msgs::Marker::SPHERE;
    goal.action = visualization_msgs::Marker::ADD;
    goal.pose.position = cellToWorld(grid, f.representative);
    goal.pose.orientation.w = 1.0;
    goal.scale.x = goal.scale.y = goal.scale.z = 3.0 * res;
    goal.color = color(1.0f, 0.6f, 0.0f, 0.9f);
    out.markers.push_back(std::move(goal));
  }
  return out;
}

nav_msgs::OccupancyGrid toOccupancyGrid(const nav_msgs::OccupancyGrid& like,
                                        std::vector<std::int8_t> cells) {
  const std::size_t expected = static_cast<std::size_t>(like.info.width) * like.info.height;
  if (cells.size() != expected) {
    throw ConversionError("cells: " + std::to_string(cells.size()) + " entries, expected " +
                          std::to_string(expected));
  }
  nav_msgs::OccupancyGrid out;
  out.header = like.header;
  out.info = like.info;
  out.data = std::move(cells);
  return out;
}

nav_msgs::OccupancyGrid maskToOccupancyGrid(const nav_msgs::OccupancyGrid& like, const Mask& mask,
                                            std::int8_t set_value, std::int8_t clear_value) {
  std::vector<std::int8_t> cells(mask.size());
  for (std::size_t i = 0; i < mask.size(); ++i) cells[i] = mask[i] ? set_value : clear_value;
  return toOccupancyGrid(like, std::move(cells));
}

nav_msgs::Path toPathMsg(const GridView& grid, const std::vector<Cell>& cells,
                         const std_msgs::Header& header) {
  std::vector<Point2> points;
  points.reserve(cells.size());
  for (const Cell& c : cells) points.push_back(grid.center(c));
  return toPathMsg(points, header);
}

nav_msgs::Path toPathMsg(const std::vector<Point2>& points, const std_msgs::Header& header) {
  nav_msgs::Path out;
  out.header = header;
  out.poses.resize(points.size());
  double yaw = 0.0;
  for (std::size_t k = 0; k < points.size(); ++k) {
    // Each pose faces the next point; the last keeps the heading of the last leg.
    if (k + 1 < points.size()) {
      yaw = std::atan2(points[k + 1].y - points[k].y, points[k + 1].x - points[k].x);
    }
    geometry_msgs::PoseStamped& pose = out.poses[k];
    pose.header = header;
    pose.pose.position = toPointMsg(points[k]);
    pose.pose.orientation = yawQuaternion(yaw);
  }
  return out;
}

}  // namespace bodyguards
