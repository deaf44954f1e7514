#include "bodyguards/core/holes.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace bodyguards {

void HoleConfig::validate() const {
  if (!(max_area >= 0.0) || !std::isfinite(max_area)) {
    throw CoreError("max_area: must be a finite area >= 0 [m^2]");
  }
}

std::vector<std::int8_t> fillUnknownHoles(const GridView& grid, const HoleConfig& config,
                                          std::size_t* filled) {
  config.validate();
  std::vector<std::int8_t> out(grid.data(), grid.data() + grid.size());
  const double cells = config.max_area / (grid.resolution() * grid.resolution());
  const std::size_t max_cells = static_cast<std::size_t>(std::min(cells, 1e15));
  // Unknown cells still to visit, with a one-cell border of zeros: neighbours are fixed
  // offsets and need no bounds checks.
  const int w = grid.width();
  const int pw = w + 2;
  std::vector<std::uint8_t> todo(static_cast<std::size_t>(pw) * (grid.height() + 2), 0);
  for (int y = 0; y < grid.height(); ++y) {
    const std::int8_t* row = grid.data() + static_cast<std::size_t>(y) * w;
    std::uint8_t* t = todo.data() + static_cast<std::size_t>(y + 1) * pw + 1;
    for (int x = 0; x < w; ++x) t[x] = row[x] < 0;
  }
  // A row of more than max_cells unknown cells in a row lies in a component too large to be a
  // hole: those cells are marked kLarge and never flooded, so a flood covers only the unknown
  // cells near known ones (a large component's other cells find it large by touching them).
  constexpr std::uint8_t kLarge = 2;
  for (int y = 1; y <= grid.height(); ++y) {
    std::uint8_t* t = todo.data() + static_cast<std::size_t>(y) * pw;
    for (int x = 1; x <= w;) {
      if (!t[x]) {
        ++x;
        continue;
      }
      int end = x;
      while (t[end]) ++end;  // the border column is 0
      if (static_cast<std::size_t>(end - x) > max_cells) std::fill(t + x, t + end, kLarge);
      x = end;
    }
  }
  const int offsets[8] = {1, -1, pw, -pw, pw + 1, pw - 1, -pw + 1, -pw - 1};
  std::vector<int> stack;
  std::vector<int> component;
  std::size_t total = 0;
  for (std::size_t p = 0; p < todo.size(); ++p) {
    if (todo[p] != 1) continue;
    // Flood the component's cells not yet known to be large; collect them only while it
    // may still be a hole.
    component.clear();
    std::size_t size = 0;
    bool large = false;
    stack.assign(1, static_cast<int>(p));
    todo[p] = 0;
    while (!stack.empty()) {
      const int i = stack.back();
      stack.pop_back();
      if (++size <= max_cells) component.push_back(i);
      for (int o : offsets) {
        if (todo[i + o] == 1) {
          todo[i + o] = 0;
          stack.push_back(i + o);
        } else if (todo[i + o] == kLarge) {
          large = true;
        }
      }
    }
    if (large || size > max_cells) continue;
    for (int i : component) out[static_cast<std::size_t>(i / pw - 1) * w + (i % pw - 1)] = kOccupied;
    total += size;
  }
  if (filled != nullptr) *filled = total;
  return out;
}

}  // namespace bodyguards
