#include <gtest/gtest.h>

#include "ascii_grid.hpp"
#include "bodyguards/core/frontiers.hpp"

using namespace bodyguards;
using bodyguards::test::AsciiGrid;

TEST(Frontiers, TwoSeparateUnknownPocketsGiveTwoClusters) {
  const AsciiGrid g({
      "..........",
      ".??.......",
      ".??.......",
      "..........",
      "......??..",
      "......??..",
      "..........",
  });
  const auto fs = findFrontiers(g.view());
  ASSERT_EQ(fs.size(), 2u);
  // Each 2x2 pocket is ringed by 12 free cells.
  EXPECT_EQ(fs[0].size(), 12);
  EXPECT_EQ(fs[1].size(), 12);
  EXPECT_NEAR(fs[0].centroid_x, 1.5, 1e-12);
  EXPECT_NEAR(fs[0].centroid_y, 1.5, 1e-12);
  EXPECT_NEAR(fs[1].centroid_x, 6.5, 1e-12);
  EXPECT_NEAR(fs[1].centroid_y, 4.5, 1e-12);
}

TEST(Frontiers, RepresentativeIsAFrontierCellNearestTheCentroid) {
  // An L-shaped frontier whose centroid is not itself a frontier cell.
  const AsciiGrid g({
      "?????",
      "?....",
      "?....",
      "?....",
  });
  const auto fs = findFrontiers(g.view());
  ASSERT_EQ(fs.size(), 1u);
  const Mask mask = frontierMask(g.view());
  const Cell r = fs[0].representative;
  EXPECT_TRUE(mask[g.view().index(r)]);
  // Frontier cells: row 1 (x=1..4) and column 1 (y=1..3): 4 + 2 = 6 cells.
  EXPECT_EQ(fs[0].size(), 6);
  // Centroid (2, 1.5): the nearest frontier cell is (2, 1).
  EXPECT_EQ(r, (Cell{2, 1}));
}

TEST(Frontiers, OccupiedAndUnknownCellsAreNeverFrontiers) {
  const AsciiGrid g({
      "#?#",
      "#?#",
      "#.#",
  });
  const Mask mask = frontierMask(g.view());
  EXPECT_EQ(bodyguards::test::countSet(mask), 1);
  EXPECT_TRUE(mask[g.view().index(1, 2)]);
}

TEST(Frontiers, MinClusterSizeDropsSmallClusters) {
  const AsciiGrid g({
      ".....",
      "..?..",
      ".....",
  });
  FrontierConfig cfg;
  cfg.min_cluster_size = 9;
  EXPECT_TRUE(findFrontiers(g.view(), cfg).empty());
  cfg.min_cluster_size = 8;
  EXPECT_EQ(findFrontiers(g.view(), cfg).size(), 1u);
}

TEST(Frontiers, IgnoreBorderDropsCellsOnTheWorkspaceEdge) {
  const AsciiGrid g({
      "?...",
      "....",
      "....",
  });
  EXPECT_EQ(findFrontiers(g.view()).front().size(), 3);
  FrontierConfig cfg;
  cfg.ignore_border = true;
  const auto fs = findFrontiers(g.view(), cfg);
  ASSERT_EQ(fs.size(), 1u);
  EXPECT_EQ(fs[0].size(), 1);
  EXPECT_EQ(fs[0].representative, (Cell{1, 1}));
}

TEST(Frontiers, InvalidConfigIsRejected) {
  FrontierConfig cfg;
  cfg.min_cluster_size = 0;
  EXPECT_THROW(cfg.validate(), CoreError);
}

TEST(Grid, RejectsBadGeometry) {
  std::vector<std::int8_t> d(4, 0);
  EXPECT_THROW(GridView(d.data(), 0, 4), CoreError);
  EXPECT_THROW(GridView(d.data(), 2, 2, 0.0), CoreError);
  EXPECT_THROW(GridView(d.data(), 2, 2, 1.0, 0.0, 0.0, 101), CoreError);
  const GridView g(d.data(), 2, 2, 0.5, -1.0, 2.0);
  EXPECT_EQ(g.cellAt({-0.9, 2.6}), (Cell{0, 1}));
  EXPECT_DOUBLE_EQ(g.center({1, 0}).x, -0.25);
}

TEST(Frontiers, UnknownBehindAStaircaseWallCornerIsNoFrontier) {
  // (1, 1) touches unknown (2, 2) only through the corner between occupied (2, 1) and (1, 2).
  const AsciiGrid g({
      "....",
      "..#.",
      ".#?.",
      "....",
  });
  const Mask m = frontierMask(g.view());
  EXPECT_FALSE(m[g.view().index(1, 1)]);
  EXPECT_TRUE(m[g.view().index(3, 2)]);   // 4-adjacent
  EXPECT_TRUE(m[g.view().index(3, 3)]);   // diagonal through an open corner: (3, 2) is free
}
