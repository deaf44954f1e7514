#pragma once
// Internal: a passability copy of a grid with a one-cell impassable border, so that
// neighbour loops need no bounds checks and neighbours are fixed index offsets.

#include <cstdint>
#include <vector>

#include "bodyguards/core/distance.hpp"
#include "bodyguards/core/grid.hpp"

namespace bodyguards::detail {

class PaddedPassability {
 public:
  PaddedPassability(const GridView& grid, Traversal traversal, MaskView blocked)
      : width_(grid.width() + 2), height_(grid.height() + 2),
        pass_(static_cast<std::size_t>(width_) * height_, 0) {
    const std::int8_t* data = grid.data();
    const int occ = grid.occupiedThreshold();
    const bool unknown_ok = traversal == Traversal::UnknownFree;
    for (int y = 0; y < grid.height(); ++y) {
      const std::int8_t* row = data + static_cast<std::size_t>(y) * grid.width();
      std::uint8_t* out = pass_.data() + padded(0, y);
      const std::uint8_t* b = blocked.empty() ? nullptr : blocked.data + static_cast<std::size_t>(y) * grid.width();
      for (int x = 0; x < grid.width(); ++x) {
        const std::int8_t v = row[x];
        const bool ok = v < 0 ? unknown_ok : v < occ;
        // 2 marks a passable unknown cell, for steps weighed by PathConfig::unknown_cost.
        out[x] = (ok && (b == nullptr || b[x] == 0)) ? (v < 0 ? 2 : 1) : 0;
      }
    }
  }
  int width() const { return width_; }
  std::size_t size() const { return pass_.size(); }
  /// Padded index of unpadded cell (x, y).
  std::size_t padded(int x, int y) const { return static_cast<std::size_t>(y + 1) * width_ + x + 1; }
  const std::uint8_t* data() const { return pass_.data(); }

 private:
  int width_;
  int height_;
  std::vector<std::uint8_t> pass_;
};

}  // namespace bodyguards::detail
