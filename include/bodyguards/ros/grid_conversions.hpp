#pragma once
/// @file grid_conversions.hpp
/// @brief Conversions between ROS messages and the core's grid types (the only seam where
/// nav_msgs meets the core).

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <bodyguards/AdversaryArray.h>
#include <bodyguards/FrontierArray.h>
#include <geometry_msgs/Point.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Path.h>
#include <std_msgs/Header.h>
#include <visualization_msgs/MarkerArray.h>

#include "bodyguards/core/frontiers.hpp"
#include "bodyguards/core/grid.hpp"
#include "bodyguards/core/risk.hpp"

namespace bodyguards {

/// @brief A message that cannot be converted; what() names the offending field.
class ConversionError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// @brief Throws ConversionError naming the field unless @p msg is a grid the core can use:
/// width and height > 0, data.size() == width * height, resolution a positive finite number
/// [m/cell], a finite origin [m] and no rotation about z (the core's grids are axis-aligned;
/// an all-zero quaternion counts as identity, as many publishers leave it).
void validateGrid(const nav_msgs::OccupancyGrid& msg);

/// @brief The shortest decimal that rounds to the float32 @p resolution [m/cell]: 0.05f gives
/// 0.05, what the map's YAML said, where widening gives 0.0500000007. Risk discs and zones
/// measure distances in cells (range / resolution), so the widened value would drop the
/// cells at exactly the risk range and differ from maps built in Python from the same
/// numbers. Python equivalent: `float(str(numpy.float32(resolution)))`.
double decimalResolution(float resolution);

/// @brief A core view borrowing @p msg.data (no copy: @p msg must outlive the view), with the
/// resolution read by decimalResolution().
/// @param occupied_threshold known values at or above it are occupied [0..100]
/// @throws ConversionError if validateGrid() fails or the threshold is out of 1..100
GridView toGridView(const nav_msgs::OccupancyGrid& msg, int occupied_threshold = 50);

/// @brief A view with @p msg's geometry over other cells (@p cells outlives the view and
/// has msg.info.width * msg.info.height entries).
GridView toGridView(const nav_msgs::OccupancyGrid& msg, const std::vector<std::int8_t>& cells,
                    int occupied_threshold = 50);

/// @brief The world point (@p p.x, @p p.y) [m]; z is ignored.
Point2 toPoint2(const geometry_msgs::Point& p);

/// @brief A geometry_msgs/Point at (@p p.x, @p p.y, 0) [m].
geometry_msgs::Point toPointMsg(const Point2& p);

/// @brief The cell containing world point @p p [m], or nothing when @p p is not finite or
/// lies off the grid.
std::optional<Cell> worldToCell(const GridView& grid, const geometry_msgs::Point& p);

/// @brief The world centre [m] of cell @p c.
geometry_msgs::Point cellToWorld(const GridView& grid, const Cell& c);

/// @brief The adversaries of @p msg on @p grid: the cell of each position and its
/// risk_range [m], or @p default_risk_range [m] where the message's is not a positive
/// finite number.
/// @param skipped if not null, receives the ids (or "#k" for an empty id) of adversaries
///   whose position is not finite or off the grid; they are left out
std::vector<AdversaryCell> toAdversaryCells(const GridView& grid, const AdversaryArray& msg,
                                            double default_risk_range,
                                            std::vector<std::string>* skipped = nullptr);

/// @brief Frontier clusters as a message: centroid and representative [m] in the grid's
/// frame, size [cells].
FrontierArray toFrontierArray(const GridView& grid, const std::vector<FrontierCluster>& frontiers,
                              const std_msgs::Header& header);

/// @brief RViz markers of @p frontiers: a DELETEALL, then per cluster its cells (namespace
/// "frontier_cells", a CUBE_LIST one cell wide) and its representative (namespace
/// "frontier_goals", a SPHERE), marker id = cluster index.
visualization_msgs::MarkerArray toFrontierMarkers(const GridView& grid,
                                                  const std::vector<FrontierCluster>& frontiers,
                                                  const std_msgs::Header& header);

/// @brief An OccupancyGrid with @p like's header and info over @p cells (like.info.width *
/// like.info.height entries).
nav_msgs::OccupancyGrid toOccupancyGrid(const nav_msgs::OccupancyGrid& like,
                                        std::vector<std::int8_t> cells);

/// @brief A mask as an OccupancyGrid with @p like's header and info: @p set_value where the
/// mask is set, @p clear_value elsewhere [-1..100].
nav_msgs::OccupancyGrid maskToOccupancyGrid(const nav_msgs::OccupancyGrid& like, const Mask& mask,
                                            std::int8_t set_value = kOccupied,
                                            std::int8_t clear_value = kFree);

/// @brief A path through the centres of @p cells [m], in @p header's frame.
nav_msgs::Path toPathMsg(const GridView& grid, const std::vector<Cell>& cells,
                         const std_msgs::Header& header);

/// @brief A path through @p points [m], in @p header's frame.
nav_msgs::Path toPathMsg(const std::vector<Point2>& points, const std_msgs::Header& header);

}  // namespace bodyguards
