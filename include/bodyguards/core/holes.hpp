#pragma once
/// @file holes.hpp
/// @brief Small unknown pockets ("holes") of a map, which no pose will ever see.

#include <cstdint>
#include <vector>

#include "bodyguards/core/grid.hpp"

namespace bodyguards {

/// @brief Parameters of hole filling.
struct HoleConfig {
  /// @brief 8-connected unknown components of at most this area are holes [m^2], >= 0.
  double max_area = 0.3;
  void validate() const;
};

/// @brief A copy of @p grid with every hole (a small 8-connected component of unknown
/// cells) marked occupied. Sensors grazing rock faces and wall corners leave such pockets;
/// left unknown, each stays a frontier, and a potential risk zone, for ever.
/// @param filled if not null, receives the number of cells filled [cells]
std::vector<std::int8_t> fillUnknownHoles(const GridView& grid, const HoleConfig& config = {},
                                          std::size_t* filled = nullptr);

}  // namespace bodyguards
