#pragma once
/// @file frontiers.hpp
/// @brief Frontier detection and clustering (Holz et al. 2010 style).

#include <vector>

#include "bodyguards/core/grid.hpp"

namespace bodyguards {

/// @brief Parameters of frontier detection.
struct FrontierConfig {
  /// @brief Clusters smaller than this are dropped [cells], >= 1.
  int min_cluster_size = 1;
  /// @brief When true, cells on the grid's outermost rows/columns are never frontier cells.
  bool ignore_border = false;
  /// @brief Throws CoreError naming the offending field.
  void validate() const;
};

/// @brief One 8-connected cluster of frontier cells.
/// (Not `Frontier`: that is the generated message type bodyguards::Frontier.)
struct FrontierCluster {
  std::vector<int> cells;    ///< row-major cell indices, in BFS order
  double centroid_x = 0.0;   ///< mean column [cells]
  double centroid_y = 0.0;   ///< mean row [cells]
  Cell representative;       ///< the cluster's cell nearest the centroid
  int size() const { return static_cast<int>(cells.size()); }
};

/// @brief Marks frontier cells: known-free cells 8-adjacent to an unknown cell, except where
/// the unknown cell is only diagonal and both cells between are occupied (a wall corner).
/// @return one byte per cell, 1 for a frontier cell
Mask frontierMask(const GridView& grid, bool ignore_border = false);

/// @brief Finds frontier cells and groups them into 8-connected clusters.
/// Clusters are ordered by their first cell in row-major order.
std::vector<FrontierCluster> findFrontiers(const GridView& grid, const FrontierConfig& config = {});

}  // namespace bodyguards
