#include "bodyguards/core/frontiers.hpp"

#include <limits>
#include <string>

namespace bodyguards {

namespace {

constexpr int kDx[8] = {1, -1, 0, 0, 1, 1, -1, -1};
constexpr int kDy[8] = {0, 0, 1, -1, 1, -1, 1, -1};

bool touchesUnknown(const GridView& grid, int x, int y) {
  for (int k = 0; k < 8; ++k) {
    const int nx = x + kDx[k];
    const int ny = y + kDy[k];
    if (grid.contains(nx, ny) && grid.isUnknown(grid.index(nx, ny))) return true;
  }
  return false;
}

}  // namespace

void FrontierConfig::validate() const {
  if (min_cluster_size < 1) {
    throw CoreError("min_cluster_size: must be >= 1 [cells], got " +
                    std::to_string(min_cluster_size));
  }
}

Mask frontierMask(const GridView& grid, bool ignore_border) {
  Mask mask(grid.size(), 0);
  const int w = grid.width();
  const int h = grid.height();
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const std::size_t i = grid.index(x, y);
      if (!grid.isFree(i)) continue;
      if (ignore_border && grid.onBorder(x, y)) continue;
      if (touchesUnknown(grid, x, y)) mask[i] = 1;
    }
  }
  return mask;
}

std::vector<Frontier> findFrontiers(const GridView& grid, const FrontierConfig& config) {
  config.validate();
  Mask mask = frontierMask(grid, config.ignore_border);
  std::vector<Frontier> result;
  std::vector<int> queue;
  queue.reserve(1024);
  for (std::size_t seed = 0; seed < mask.size(); ++seed) {
    if (mask[seed] != 1) continue;
    // Breadth-first flood over 8-connected frontier cells; 2 marks "taken".
    queue.clear();
    queue.push_back(static_cast<int>(seed));
    mask[seed] = 2;
    for (std::size_t head = 0; head < queue.size(); ++head) {
      const Cell c = grid.cell(queue[head]);
      for (int k = 0; k < 8; ++k) {
        const int nx = c.x + kDx[k];
        const int ny = c.y + kDy[k];
        if (!grid.contains(nx, ny)) continue;
        const std::size_t n = grid.index(nx, ny);
        if (mask[n] == 1) {
          mask[n] = 2;
          queue.push_back(static_cast<int>(n));
        }
      }
    }
    if (static_cast<int>(queue.size()) < config.min_cluster_size) continue;
    Frontier f;
    f.cells = queue;
    double sx = 0.0;
    double sy = 0.0;
    for (int i : f.cells) {
      const Cell c = grid.cell(i);
      sx += c.x;
      sy += c.y;
    }
    f.centroid_x = sx / f.cells.size();
    f.centroid_y = sy / f.cells.size();
    double best = std::numeric_limits<double>::infinity();
    for (int i : f.cells) {
      const Cell c = grid.cell(i);
      const double d = (c.x - f.centroid_x) * (c.x - f.centroid_x) +
                       (c.y - f.centroid_y) * (c.y - f.centroid_y);
      if (d < best) {
        best = d;
        f.representative = c;
      }
    }
    result.push_back(std::move(f));
  }
  return result;
}

}  // namespace bodyguards
