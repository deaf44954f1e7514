#pragma once
/// @file distance.hpp
/// @brief Geodesic distance fields and A* on an occupancy grid (the d and g of def:via-distance).

#include <limits>
#include <vector>

#include "bodyguards/core/grid.hpp"

namespace bodyguards {

/// @brief Which cells a path may use.
enum class Traversal {
  KnownFree,    ///< only known-free cells: d(.) of def:via-distance
  UnknownFree,  ///< known-free and unknown cells: g(.) of def:via-distance
};

/// @brief Parameters shared by the distance field and A*.
///
/// Moves are 8-connected with octile costs (resolution for a straight step,
/// sqrt(2)*resolution for a diagonal one). A diagonal step is allowed only when both
/// cells it cuts past are passable, so paths never squeeze between two obstacles.
struct PathConfig {
  Traversal traversal = Traversal::KnownFree;
  /// @brief The distance field stops expanding beyond this distance [m], > 0.
  double max_distance = std::numeric_limits<double>::infinity();
  /// @brief A step into an unknown cell costs this many times its length, >= 1 (1: the
  /// paper's unknown-as-free g). Only distanceField() and distancesTo() weigh steps; astar()
  /// requires 1.
  double unknown_cost = 1.0;
  void validate() const;
};

/// @brief A grid path and its length.
struct GridPath {
  std::vector<Cell> cells;                                   ///< start..goal, empty if none
  double length = std::numeric_limits<double>::infinity();  ///< [m], inf when unreachable
  bool found() const { return !cells.empty(); }
};

/// @brief True when a path may enter cell @p i under @p traversal and the blocked mask.
inline bool passable(const GridView& grid, std::size_t i, Traversal traversal, MaskView blocked) {
  if (blocked[i]) return false;
  const std::int8_t v = grid.data()[i];
  if (v < 0) return traversal == Traversal::UnknownFree;
  return v < grid.occupiedThreshold();
}

/// @brief Shortest-path distance [m] from @p source to every cell (inf where unreachable).
///
/// The source itself is always at distance 0, even if it is not passable; every other
/// cell is reached only through passable cells. Exact Dijkstra in O(cells): with only two
/// step costs, two FIFO queues replace the priority queue.
std::vector<double> distanceField(const GridView& grid, Cell source, const PathConfig& config = {},
                                  MaskView blocked = {});

/// @brief distanceField() at @p targets only [m], in their order (inf where unreachable).
///
/// The same Dijkstra, stopped once every target is settled: a settled cell's distance is
/// final, so each value equals distanceField(grid, source, config, blocked) at that cell,
/// bit for bit, while only the cells nearer than the farthest target are expanded.
std::vector<double> distancesTo(const GridView& grid, Cell source, const std::vector<Cell>& targets,
                                const PathConfig& config = {}, MaskView blocked = {});

/// @brief Point-to-point A* with the same moves and costs as distanceField().
///
/// Its length equals distanceField(grid, start)[goal]. An unreachable goal is a normal
/// result: no cells and infinite length.
GridPath astar(const GridView& grid, Cell start, Cell goal, const PathConfig& config = {},
               MaskView blocked = {});

}  // namespace bodyguards
