#pragma once
// Tiny grids for tests, written as text: '.' free, '#' occupied, '?' unknown.
// The first string is row 0 (the row at the map origin).

#include <cstdint>
#include <string>
#include <vector>

#include "bodyguards/core/grid.hpp"

namespace bodyguards::test {

struct AsciiGrid {
  std::vector<std::int8_t> cells;
  int width = 0;
  int height = 0;
  double resolution = 1.0;

  AsciiGrid(const std::vector<std::string>& rows, double res = 1.0) : resolution(res) {
    height = static_cast<int>(rows.size());
    width = static_cast<int>(rows.front().size());
    for (const std::string& r : rows) {
      for (char c : r) cells.push_back(c == '#' ? kOccupied : (c == '?' ? kUnknown : kFree));
    }
  }
  GridView view() const { return GridView(cells.data(), width, height, resolution); }
};

/// A tiny seeded generator (linear congruential) for random test grids: the same seed gives
/// the same numbers on every platform, unlike the standard distributions.
class Lcg {
 public:
  explicit Lcg(std::uint32_t seed) : state_(seed) {}
  std::uint32_t operator()() {
    state_ = state_ * 1664525u + 1013904223u;
    return state_ >> 8;
  }

 private:
  std::uint32_t state_;
};

/// A random w x h room, row-major: each cell occupied with @p occupied_pct percent chance,
/// else unknown with @p unknown_pct, else free (one draw of @p next per cell).
inline std::vector<std::int8_t> randomCells(Lcg& next, int w, int h, unsigned occupied_pct, unsigned unknown_pct) {
  std::vector<std::int8_t> cells(static_cast<std::size_t>(w) * h, kFree);
  for (auto& c : cells) {
    const unsigned roll = next() % 100;
    c = roll < occupied_pct ? kOccupied : (roll < occupied_pct + unknown_pct ? kUnknown : kFree);
  }
  return cells;
}

inline int countSet(const Mask& m) {
  int n = 0;
  for (auto v : m) n += v ? 1 : 0;
  return n;
}

}  // namespace bodyguards::test
