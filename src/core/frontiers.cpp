#include "bodyguards/core/frontiers.hpp"

#include <limits>
#include <string>

namespace bodyguards {

namespace {

constexpr int kDx[8] = {1, -1, 0, 0, 1, 1, -1, -1};
constexpr int kDy[8] = {0, 0, 1, -1, 1, -1, 1, -1};

}  // namespace

void FrontierConfig::validate() const {
  if (min_cluster_size < 1) {
    throw CoreError("min_cluster_size: must be >= 1 [cells], got " +
                    std::to_string(min_cluster_size));
  }
}

Mask frontierMask(const GridView& grid, bool ignore_border) {
  // Branch-free passes over a padded unknown mask, which the compiler vectorises: a free
  // cell is marked 1 when an unknown cell is beside it, 2 when one is only at a corner.
  const int w = grid.width();
  const int h = grid.height();
  const int pw = w + 2;
  const std::int8_t* data = grid.data();
  const int occ = grid.occupiedThreshold();
  std::vector<std::uint8_t> unknown_pad(static_cast<std::size_t>(pw) * (h + 2), 0);
  for (int y = 0; y < h; ++y) {
    const std::int8_t* row = data + static_cast<std::size_t>(y) * w;
    std::uint8_t* u = unknown_pad.data() + static_cast<std::size_t>(y + 1) * pw + 1;
    for (int x = 0; x < w; ++x) u[x] = row[x] < 0;
  }
  std::vector<std::uint8_t> across(unknown_pad.size(), 0);  // unknown in the cell or beside it in its row
  for (std::size_t i = 1; i + 1 < across.size(); ++i) {
    across[i] = unknown_pad[i - 1] | unknown_pad[i] | unknown_pad[i + 1];
  }
  Mask mask(grid.size(), 0);
  for (int y = 0; y < h; ++y) {
    const std::int8_t* row = data + static_cast<std::size_t>(y) * w;
    const std::size_t p = static_cast<std::size_t>(y + 1) * pw + 1;
    const std::uint8_t* u = unknown_pad.data() + p;
    const std::uint8_t* u_below = u - pw;
    const std::uint8_t* u_above = u + pw;
    const std::uint8_t* a = across.data() + p;
    const std::uint8_t* a_below = a - pw;
    const std::uint8_t* a_above = a + pw;
    std::uint8_t* out = mask.data() + static_cast<std::size_t>(y) * w;
    for (int x = 0; x < w; ++x) {
      const std::uint8_t is_free = (row[x] >= 0) & (row[x] < occ);
      const std::uint8_t side = u[x - 1] | u[x + 1] | u_below[x] | u_above[x];
      const std::uint8_t any = a_below[x] | a[x] | a_above[x];
      out[x] = static_cast<std::uint8_t>((is_free & any) * (2 - side));
    }
  }
  // Cells that touch unknown only diagonally, through the corner between two occupied
  // cells, look past a solid (staircase) wall: sight does not pass there (see LosConfig)
  // and no path may cut that corner, so they are not frontiers.
  auto unknown = [&](int x, int y) { return grid.contains(x, y) && data[grid.index(x, y)] < 0; };
  auto occupied = [&](int x, int y) { return !grid.contains(x, y) || data[grid.index(x, y)] >= occ; };
  for (std::size_t i = 0; i < mask.size(); ++i) {
    if (mask[i] != 2) continue;
    const Cell c = grid.cell(i);
    bool open_corner = false;
    for (int dy = -1; dy <= 1; dy += 2) {
      for (int dx = -1; dx <= 1; dx += 2) {
        open_corner = open_corner || (unknown(c.x + dx, c.y + dy) &&
                                      !(occupied(c.x + dx, c.y) && occupied(c.x, c.y + dy)));
      }
    }
    mask[i] = open_corner ? 1 : 0;
  }
  if (ignore_border) {
    for (int x = 0; x < w; ++x) mask[grid.index(x, 0)] = mask[grid.index(x, h - 1)] = 0;
    for (int y = 0; y < h; ++y) mask[grid.index(0, y)] = mask[grid.index(w - 1, y)] = 0;
  }
  return mask;
}

std::vector<FrontierCluster> findFrontiers(const GridView& grid, const FrontierConfig& config) {
  config.validate();
  Mask mask = frontierMask(grid, config.ignore_border);
  std::vector<FrontierCluster> result;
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
    FrontierCluster f;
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
