#pragma once
/// @file simplify.hpp
/// @brief Straight segments through passable cells: any-angle shortcutting of grid paths
/// with OMPL's path simplifier, and a tree steered from a root through given samples.

#include <cstdint>
#include <vector>

#include "bodyguards/core/distance.hpp"
#include "bodyguards/core/grid.hpp"

namespace bodyguards {

/// @brief Parameters of path simplification.
struct SimplifyConfig {
  /// @brief Cells a shortcut may cross: KnownFree never crosses unknown cells.
  Traversal traversal = Traversal::KnownFree;
  /// @brief Random shortcut attempts of OMPL's PathSimplifier after the greedy pass
  /// [attempts], >= 0; 0 keeps only the deterministic greedy pass.
  int shortcut_attempts = 32;
  /// @brief Seed of the simplifier's random choices: same input, same output.
  std::uint32_t seed = 1;
  void validate() const;
};

/// @brief A polyline in the world frame and its length.
struct WorldPath {
  std::vector<Point2> points;  ///< [m]
  double length = 0.0;         ///< [m]
};

/// @brief True when the segment a-b [m] touches only passable cells (conservatively: a
/// segment through a cell corner touches all cells around it).
bool segmentPassable(const GridView& grid, Point2 a, Point2 b, Traversal traversal,
                     MaskView blocked = {});

/// @brief Grows a tree from @p root [m] through @p samples [m], in their order (an RRT's
/// extension step, with the samples drawn by the caller).
///
/// Each sample is steered to at most @p step [m] from its nearest node (the first of equally
/// near ones) and kept when that edge is segmentPassable(); a sample within half a cell of its
/// nearest node is skipped. Growth stops once @p max_nodes nodes besides the root are kept.
/// @returns the kept nodes [m] in the order they were added, without the root
/// @throws CoreError if @p step is not a finite number > 0, @p max_nodes < 0, or a point is
/// not finite
std::vector<Point2> growTree(const GridView& grid, Point2 root, const std::vector<Point2>& samples,
                             int max_nodes, double step, Traversal traversal = Traversal::KnownFree,
                             MaskView blocked = {});

/// @brief Shortcuts a grid path (cell centres) into an any-angle path.
///
/// Collinear cells are dropped, a deterministic greedy pass connects each vertex to the
/// farthest later vertex in sight, and OMPL's shortcutPath (seeded) refines the rest.
/// The result never touches a blocked, occupied or (KnownFree) unknown cell that the
/// segments between consecutive input cells did not, and is never longer than the input.
/// @throws CoreError if the input itself is not passable step by step
WorldPath simplifyPath(const GridView& grid, const std::vector<Cell>& cells,
                       const SimplifyConfig& config = {}, MaskView blocked = {});

}  // namespace bodyguards
