#include <gtest/gtest.h>

#include "ascii_grid.hpp"
#include "bodyguards/core/holes.hpp"

using namespace bodyguards;
using bodyguards::test::AsciiGrid;

TEST(Holes, SmallUnknownPocketsBecomeOccupiedLargeOnesStay) {
  const AsciiGrid g({
      "?.........",
      "....??....",
      "....??....",
      ".........?",
      "??????????",
  });
  HoleConfig cfg;
  cfg.max_area = 4.0;  // cells are 1 m^2
  std::size_t filled = 0;
  const auto out = fillUnknownHoles(g.view(), cfg, &filled);
  const GridView v = g.view();
  EXPECT_EQ(out[v.index(0, 0)], kOccupied);   // one cell, on the border
  EXPECT_EQ(out[v.index(4, 1)], kOccupied);   // the 2x2 pocket
  EXPECT_EQ(out[v.index(9, 3)], kUnknown);    // joins the 11-cell bottom strip diagonally
  EXPECT_EQ(out[v.index(3, 4)], kUnknown);
  EXPECT_EQ(filled, 5u);
  cfg.max_area = -1.0;
  EXPECT_THROW(cfg.validate(), CoreError);
}

namespace {

/// fillUnknownHoles() written plainly: every 8-connected unknown component of at most
/// @p max_cells cells becomes occupied.
std::vector<std::int8_t> plainFill(const GridView& v, std::size_t max_cells, std::size_t* filled) {
  std::vector<std::int8_t> out(v.data(), v.data() + v.size());
  std::vector<int> label(v.size(), -1);
  *filled = 0;
  for (std::size_t seed = 0; seed < v.size(); ++seed) {
    if (v.data()[seed] >= 0 || label[seed] >= 0) continue;
    std::vector<std::size_t> comp{seed};
    label[seed] = 1;
    for (std::size_t head = 0; head < comp.size(); ++head) {
      const Cell c = v.cell(comp[head]);
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          if (!v.contains(c.x + dx, c.y + dy)) continue;
          const std::size_t n = v.index(c.x + dx, c.y + dy);
          if (v.data()[n] < 0 && label[n] < 0) {
            label[n] = 1;
            comp.push_back(n);
          }
        }
      }
    }
    if (comp.size() > max_cells) continue;
    for (std::size_t i : comp) out[i] = kOccupied;
    *filled += comp.size();
  }
  return out;
}

}  // namespace

TEST(Holes, FillsExactlyTheSmallComponentsOfRandomMaps) {
  // Long unknown rows are taken as large without a flood; the result must not change.
  bodyguards::test::Lcg next(11);
  for (int trial = 0; trial < 60; ++trial) {
    const int w = 5 + static_cast<int>(next() % 40);
    const int h = 5 + static_cast<int>(next() % 40);
    const unsigned unknown_share = 10 + next() % 70;
    std::vector<std::int8_t> cells(static_cast<std::size_t>(w) * h);
    for (auto& c : cells) {
      const unsigned roll = next() % 100;
      c = roll < unknown_share ? kUnknown : (roll < unknown_share + 15 ? kOccupied : kFree);
    }
    const GridView v(cells.data(), w, h, 0.5);
    HoleConfig cfg;
    cfg.max_area = 0.25 * static_cast<double>(next() % 12);  // 0 to 11 cells
    std::size_t filled = 0, expected_filled = 0;
    const auto out = fillUnknownHoles(v, cfg, &filled);
    const auto expected = plainFill(v, static_cast<std::size_t>(cfg.max_area / 0.25), &expected_filled);
    EXPECT_EQ(out, expected) << "trial " << trial;
    EXPECT_EQ(filled, expected_filled) << "trial " << trial;
  }
}
