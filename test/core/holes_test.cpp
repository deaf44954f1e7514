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
