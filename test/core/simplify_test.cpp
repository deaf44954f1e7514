#include <gtest/gtest.h>

#include <cmath>

#include "ascii_grid.hpp"
#include "bodyguards/core/distance.hpp"
#include "bodyguards/core/simplify.hpp"

using namespace bodyguards;
using bodyguards::test::AsciiGrid;

namespace {

void expectSafe(const GridView& v, const WorldPath& p, Traversal t) {
  for (std::size_t k = 1; k < p.points.size(); ++k) {
    EXPECT_TRUE(segmentPassable(v, p.points[k - 1], p.points[k], t)) << "segment " << k;
  }
}

}  // namespace

TEST(Simplify, StraightensAnOpenRoomPathToOneSegment) {
  const AsciiGrid g(std::vector<std::string>(8, "............"), 0.5);
  const GridView v = g.view();
  const GridPath p = astar(v, {0, 0}, {11, 7});
  const WorldPath s = simplifyPath(v, p.cells);
  ASSERT_EQ(s.points.size(), 2u);
  EXPECT_NEAR(s.length, 0.5 * std::hypot(11.0, 7.0), 1e-9);
  EXPECT_LT(s.length, p.length);
}

TEST(Simplify, GoesRoundAWallNeverThroughIt) {
  const AsciiGrid g({
      "..........",
      "..........",
      "....#.....",
      "....#.....",
      "....#.....",
      "....#.....",
      "....#.....",
      "..........",
  });
  const GridView v = g.view();
  const GridPath p = astar(v, {1, 4}, {8, 4});
  for (int attempts : {0, 32}) {
    SimplifyConfig cfg;
    cfg.shortcut_attempts = attempts;
    const WorldPath s = simplifyPath(v, p.cells, cfg);
    EXPECT_LE(s.length, p.length + 1e-12);
    EXPECT_GE(s.points.size(), 3u);
    expectSafe(v, s, Traversal::KnownFree);
    EXPECT_DOUBLE_EQ(s.points.front().x, 1.5);
    EXPECT_DOUBLE_EQ(s.points.back().x, 8.5);
  }
}

TEST(Simplify, KnownFreeShortcutsNeverCrossUnknown) {
  const AsciiGrid g({
      "......",
      ".???..",
      ".???..",
      "......",
  });
  const GridView v = g.view();
  PathConfig pc;
  const GridPath p = astar(v, {0, 3}, {5, 0}, pc);
  ASSERT_TRUE(p.found());
  const WorldPath s = simplifyPath(v, p.cells);
  expectSafe(v, s, Traversal::KnownFree);
  EXPECT_FALSE(segmentPassable(v, {0.5, 3.5}, {5.5, 0.5}, Traversal::KnownFree));
  EXPECT_TRUE(segmentPassable(v, {0.5, 3.5}, {5.5, 0.5}, Traversal::UnknownFree));
}

TEST(Simplify, SameSeedSameResult) {
  const AsciiGrid g({
      "..............",
      "...#......#...",
      "...#..##..#...",
      "...#..##..#...",
      "..............",
  });
  const GridView v = g.view();
  const GridPath p = astar(v, {0, 2}, {13, 2});
  const WorldPath a = simplifyPath(v, p.cells);
  const WorldPath b = simplifyPath(v, p.cells);
  ASSERT_EQ(a.points.size(), b.points.size());
  for (std::size_t k = 0; k < a.points.size(); ++k) {
    EXPECT_DOUBLE_EQ(a.points[k].x, b.points[k].x);
    EXPECT_DOUBLE_EQ(a.points[k].y, b.points[k].y);
  }
}

TEST(Simplify, RejectsAnInputThatIsNotPassable) {
  const AsciiGrid g({"..#.."});
  EXPECT_THROW(simplifyPath(g.view(), {{0, 0}, {1, 0}, {2, 0}, {3, 0}}), CoreError);
  EXPECT_THROW(simplifyPath(g.view(), {{0, 0}, {7, 0}}), CoreError);
  SimplifyConfig bad;
  bad.shortcut_attempts = -1;
  EXPECT_THROW(bad.validate(), CoreError);
}

TEST(Segment, CornerTouchCountsAsTouchingBothSideCells) {
  const AsciiGrid g({
      ".#",
      "..",
  });
  const GridView v = g.view();
  // (0.5,0.5) -> (1.5,1.5) passes exactly through the corner next to occupied (1,0).
  EXPECT_FALSE(segmentPassable(v, {0.5, 0.5}, {1.5, 1.5}, Traversal::KnownFree));
  EXPECT_TRUE(segmentPassable(v, {0.5, 0.5}, {0.5, 1.5}, Traversal::KnownFree));
}

TEST(GrowTree, SteersEachSampleToAtMostOneStepFromItsNearestNode) {
  const AsciiGrid g(std::vector<std::string>(10, ".........."), 1.0);
  const GridView v = g.view();
  // (8.5, 0.5) is 8 m from the root: steered to 2 m; (2.6, 0.5) is then 0.1 m from that node.
  const std::vector<Point2> nodes = growTree(v, {0.5, 0.5}, {{8.5, 0.5}, {2.6, 0.5}, {0.5, 1.5}}, 10, 2.0);
  ASSERT_EQ(nodes.size(), 2u);
  EXPECT_DOUBLE_EQ(nodes[0].x, 2.5);
  EXPECT_DOUBLE_EQ(nodes[0].y, 0.5);
  EXPECT_DOUBLE_EQ(nodes[1].x, 0.5);  // 1 m from the root: kept as drawn
  EXPECT_DOUBLE_EQ(nodes[1].y, 1.5);
}

TEST(GrowTree, KeepsNoEdgeThroughAWallAndStopsAtMaxNodes) {
  const AsciiGrid g({
      "...#....",
      "...#....",
      "...#....",
      "........",
  });
  const GridView v = g.view();
  const std::vector<Point2> behind = growTree(v, {0.5, 0.5}, {{5.5, 0.5}}, 5, 10.0);
  EXPECT_TRUE(behind.empty());
  const std::vector<Point2> round = growTree(v, {0.5, 0.5}, {{0.5, 3.5}, {5.5, 3.5}, {5.5, 0.5}, {7.5, 0.5}}, 3, 10.0);
  ASSERT_EQ(round.size(), 3u);  // the fourth sample comes after max_nodes
  EXPECT_DOUBLE_EQ(round[2].x, 5.5);
  EXPECT_DOUBLE_EQ(round[2].y, 0.5);
  for (std::size_t k = 0; k < round.size(); ++k) EXPECT_TRUE(v.isFree(v.index(v.cellAt(round[k]))));
  EXPECT_THROW(growTree(v, {0.5, 0.5}, {}, 3, 0.0), CoreError);
  EXPECT_THROW(growTree(v, {0.5, 0.5}, {{NAN, 0.5}}, 3, 1.0), CoreError);
}
