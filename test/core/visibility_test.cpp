#include <gtest/gtest.h>

#include <cmath>

#include "ascii_grid.hpp"
#include "bodyguards/core/visibility.hpp"

using namespace bodyguards;
using bodyguards::test::AsciiGrid;
using bodyguards::test::countSet;

TEST(LosDisc, OpenDiscHoldsEveryCellWithinTheRadius) {
  const AsciiGrid g(std::vector<std::string>(11, "..........."));
  LosConfig cfg;
  cfg.radius = 2.0;
  const Mask m = losDisc(g.view(), {5, 5}, cfg);
  // Cells with dx^2 + dy^2 <= 4: 1 + 4 + 4 + 4 = 13.
  EXPECT_EQ(countSet(m), 13);
  EXPECT_TRUE(m[g.view().index(7, 5)]);
  EXPECT_FALSE(m[g.view().index(7, 6)]);
}

namespace {

/// Cells of the disc of @p radius [cells] from the middle of @p g.
int discCells(const AsciiGrid& g, double radius) {
  LosConfig cfg;
  cfg.radius = radius;
  return countSet(losDisc(g.view(), {10, 10}, cfg));
}

}  // namespace

TEST(LosDisc, ARadiusAHairUnderAWholeNumberIsNotTakenForIt) {
  // Discs are cached per radius: a hair under 7 cells (as 6 cells asked as 0.3 m at 0.05 m is
  // 5.999999999999999) lacks the four cells at 7 on the axes, whichever is asked first.
  const AsciiGrid g(std::vector<std::string>(21, "....................."));
  // Cells with dx^2 + dy^2 <= 49: 149; <= 81: 253.
  EXPECT_EQ(discCells(g, 7.0), 149);
  EXPECT_EQ(discCells(g, std::nextafter(7.0, 0.0)), 149 - 4);
  EXPECT_EQ(discCells(g, std::nextafter(9.0, 0.0)), 253 - 4);
  EXPECT_EQ(discCells(g, 9.0), 253);
}

TEST(LosDisc, AWallBlocksSight) {
  const AsciiGrid g({
      ".......",
      ".......",
      "...#...",
      "...#...",
      "...#...",
      ".......",
      ".......",
  });
  LosConfig cfg;
  cfg.radius = 3.0;
  const GridView v = g.view();
  const Mask m = losDisc(v, {1, 3}, cfg);
  EXPECT_TRUE(m[v.index(2, 3)]);
  EXPECT_TRUE(m[v.index(3, 3)]);   // the wall face itself is seen
  EXPECT_FALSE(m[v.index(4, 3)]);  // behind the wall
  EXPECT_TRUE(m[v.index(1, 0)]);   // round the side, in range
}

TEST(LosDisc, UnknownCellsDoNotBlockSight) {
  const AsciiGrid g({"..???.."});
  LosConfig cfg;
  cfg.radius = 6.0;
  const Mask m = losDisc(g.view(), {0, 0}, cfg);
  EXPECT_EQ(countSet(m), 7);
}

TEST(LosDisc, RadiusScalesWithResolution) {
  const AsciiGrid g(std::vector<std::string>(21, "....................."), 0.25);
  LosConfig cfg;
  cfg.radius = 1.0;  // 4 cells
  const Mask m = losDisc(g.view(), {10, 10}, cfg);
  EXPECT_TRUE(m[g.view().index(14, 10)]);
  EXPECT_FALSE(m[g.view().index(15, 10)]);
}

TEST(LosDisc, DiscIsClippedAtTheGridEdge) {
  const AsciiGrid g({"...", "..."});
  LosConfig cfg;
  cfg.radius = 10.0;
  EXPECT_EQ(countSet(losDisc(g.view(), {0, 0}, cfg)), 6);
  EXPECT_THROW(losDisc(g.view(), {3, 0}, cfg), CoreError);
  cfg.radius = -1.0;
  EXPECT_THROW(losDisc(g.view(), {0, 0}, cfg), CoreError);
}

TEST(Reveal, SeesRoomButNotNextRoom) {
  const AsciiGrid g({
      "#########",
      "#...#...#",
      "#...#...#",
      "#...#...#",
      "#########",
  });
  const GridView v = g.view();
  const Mask m = reveal(v, {2, 2}, 20.0);
  EXPECT_TRUE(m[v.index(1, 1)]);
  EXPECT_TRUE(m[v.index(4, 2)]);
  EXPECT_FALSE(m[v.index(6, 2)]);
  EXPECT_TRUE(m[v.index(0, 2)]);   // the room's own wall
  EXPECT_FALSE(m[v.index(0, 0)]);  // the cell where two walls meet hides behind both
}

TEST(Reveal, SeesALongWallAtAGrazingAngleButNotBehindIt) {
  const AsciiGrid g({
      "....................",
      "####################",
      "....................",
  });
  const GridView v = g.view();
  // The ray to (15, 1)'s centre enters the wall row at x = 8.5: the line of sight alone misses it.
  LosConfig cfg;
  cfg.radius = 20.0;
  EXPECT_FALSE(losDisc(v, {1, 2}, cfg)[v.index(15, 1)]);
  const Mask m = reveal(v, {1, 2}, 20.0);
  for (int x = 0; x < 20; ++x) {
    EXPECT_TRUE(m[v.index(x, 1)]) << "wall cell " << x;  // its face beside the free row is seen
    EXPECT_FALSE(m[v.index(x, 0)]) << "cell " << x << " behind the wall";
  }
  EXPECT_FALSE(reveal(v, {1, 2}, 10.0)[v.index(15, 1)]);  // out of range
}

TEST(Scan, RangesReachTheFirstOccupiedCell) {
  const AsciiGrid g({
      "##########",
      "#........#",
      "#........#",
      "##########",
  }, 0.5);
  // Robot at x = 1.25 m, y = 1.0 m (on the edge between rows 1 and 2).
  const std::vector<double> angles{0.0, M_PI, M_PI / 2};
  ScanConfig cfg;
  cfg.max_range = 10.0;
  const auto r = scan(g.view(), 1.25, 0.75, angles, cfg);
  EXPECT_NEAR(r[0], 4.5 - 1.25, 1e-9);  // wall column 9 starts at 4.5 m
  EXPECT_NEAR(r[1], 1.25 - 0.5, 1e-9);  // wall column 0 ends at 0.5 m
  EXPECT_NEAR(r[2], 1.5 - 0.75, 1e-9);  // wall row 3 starts at 1.5 m
  cfg.max_range = 1.0;
  const auto short_r = scan(g.view(), 1.25, 0.75, angles, cfg);
  EXPECT_DOUBLE_EQ(short_r[0], 1.0);
  EXPECT_NEAR(short_r[1], 0.75, 1e-9);
}

TEST(Scan, PoseOutsideTheGridThrows) {
  const AsciiGrid g({"..."});
  EXPECT_THROW(scan(g.view(), -1.0, 0.5, {0.0}), CoreError);
  EXPECT_THROW(scan(g.view(), NAN, 0.5, {0.0}), CoreError);
}

TEST(LosDisc, AStaircaseWallBlocksSightAtItsCorners) {
  const AsciiGrid g({
      "....",
      ".#..",
      "..#.",
      "....",
  });
  LosConfig cfg;
  cfg.radius = 5.0;
  const GridView v = g.view();
  // From (1, 2) to (2, 1) the segment passes exactly between wall cells (1, 1) and (2, 2).
  const Mask blocked = losDisc(v, {1, 2}, cfg);
  EXPECT_FALSE(blocked[v.index(2, 1)]);   // behind the corner between (1, 1) and (2, 2)
  const AsciiGrid open_g({
      "....",
      ".#..",
      "....",
      "....",
  });
  EXPECT_TRUE(losDisc(open_g.view(), {1, 2}, cfg)[open_g.view().index(2, 1)]);  // one side free
}

TEST(CountVisibleUnknown, EqualsTheRevealedUnknownCellsFromEveryCell) {
  const AsciiGrid g({
      "??????????????",
      "?....#.....???",
      "?.##.#..?..#.?",
      "?.#?.....#..??",
      "?....###.#.?.?",
      "??.?...#.....?",
      "??????????????",
  }, 0.5);
  const GridView v = g.view();
  for (double range : {1.0, 2.5, 6.0}) {
    for (int y = 0; y < v.height(); ++y) {
      for (int x = 0; x < v.width(); ++x) {
        const Mask seen = reveal(v, {x, y}, range);
        std::size_t expected = 0;
        for (std::size_t i = 0; i < seen.size(); ++i) expected += (seen[i] && v.data()[i] < 0) ? 1 : 0;
        EXPECT_EQ(countVisibleUnknown(v, {x, y}, range), expected) << x << "," << y << " r " << range;
      }
    }
  }
  EXPECT_THROW(countVisibleUnknown(v, {14, 0}, 1.0), CoreError);
}

TEST(LosDisc, TheSameRoomSeesTheSameInGridsOfEveryWidth) {
  // Sight lines are kept as offsets of the flat cell index, per grid width: a room copied into
  // a wider grid (same radius, asked right after) must cast the same shadow.
  const std::vector<std::string> room = {
      ".........", ".........", "...#.....", "...#..#..", ".........",
      "..##.....", ".........", "....#....", ".........",
  };
  std::vector<std::string> wide;
  for (const std::string& r : room) wide.push_back(r + std::string(20, '.'));
  const AsciiGrid narrow_g(room);
  const AsciiGrid wide_g(wide);
  LosConfig cfg;
  cfg.radius = 4.0;
  for (int repeat = 0; repeat < 2; ++repeat) {
    const Mask a = losDisc(narrow_g.view(), {4, 4}, cfg);
    const Mask b = losDisc(wide_g.view(), {4, 4}, cfg);
    for (int y = 0; y < 9; ++y) {
      for (int x = 0; x < 9; ++x) {
        EXPECT_EQ(a[narrow_g.view().index(x, y)], b[wide_g.view().index(x, y)]) << x << ", " << y;
      }
    }
    EXPECT_EQ(countVisibleUnknown(narrow_g.view(), {4, 4}, 4.0), 0u);
  }
  // The wall at (3, 2)-(3, 3) hides (2, 1) from (4, 4); (1, 4) is in sight past it.
  const Mask a = losDisc(narrow_g.view(), {4, 4}, cfg);
  EXPECT_FALSE(a[narrow_g.view().index(2, 1)]);
  EXPECT_TRUE(a[narrow_g.view().index(1, 4)]);
}

TEST(LosDiscs, AddsTheSameCellsAsOneDiscAtATime) {
  // Random rooms, radii and centres (some near the border): the union of addLosDiscs()
  // restricted to free cells equals addLosDisc() called centre by centre.
  bodyguards::test::Lcg next(7);
  for (int trial = 0; trial < 40; ++trial) {
    const int w = 10 + static_cast<int>(next() % 40);
    const int h = 10 + static_cast<int>(next() % 40);
    std::vector<std::int8_t> cells = bodyguards::test::randomCells(next, w, h, 15, 15);
    const GridView v(cells.data(), w, h, 0.2);
    Mask free(v.size(), 0);
    for (std::size_t i = 0; i < v.size(); ++i) free[i] = v.isFree(i) ? 1 : 0;
    std::vector<Cell> centers;
    for (int k = 0; k < 12; ++k) centers.push_back({static_cast<int>(next() % w), static_cast<int>(next() % h)});
    const double radius = 0.2 * (2 + next() % 12) + 0.05;
    Mask one_by_one(v.size(), 0);
    for (const Cell& c : centers) addLosDisc(v, c, radius, one_by_one, MaskView{free.data()});
    Mask together(v.size(), 0);
    addLosDiscs(v, centers, radius, together, MaskView{free.data()});
    EXPECT_EQ(one_by_one, together) << "trial " << trial;
    Mask unrestricted(v.size(), 0);
    for (const Cell& c : centers) addLosDisc(v, c, radius, unrestricted);
    Mask unrestricted_together(v.size(), 0);
    addLosDiscs(v, centers, radius, unrestricted_together);
    EXPECT_EQ(unrestricted, unrestricted_together) << "trial " << trial;
  }
}

TEST(Reveal, IsTheLosDiscPlusTheWallFacesBesideItsFreeCells) {
  // reveal() must see what addLosDisc() sees, plus the wall faces: occupied cells in range
  // beside a free cell in sight. Random rooms, radii up to 16 cells (some wider than the
  // grid), centres anywhere.
  bodyguards::test::Lcg next(11);
  for (int trial = 0; trial < 60; ++trial) {
    const int w = 6 + static_cast<int>(next() % 50);
    const int h = 6 + static_cast<int>(next() % 50);
    const unsigned clutter = 5 + next() % 30;
    std::vector<std::int8_t> cells = bodyguards::test::randomCells(next, w, h, clutter, 15);
    const GridView v(cells.data(), w, h, 0.2);
    const double range = 0.2 * (1 + next() % 16) + (trial % 2 ? 0.05 : 0.0);
    for (int k = 0; k < 8; ++k) {
      const Cell c{static_cast<int>(next() % w), static_cast<int>(next() % h)};
      Mask expected(v.size(), 0);
      addLosDisc(v, c, range, expected);
      const Mask disc = expected;
      const auto seen_free = [&](int x, int y) {
        return v.contains(x, y) && disc[v.index(x, y)] && !v.isOccupied(v.index(x, y));
      };
      const double r2 = (range / 0.2) * (range / 0.2);
      for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
          const double dx = x - c.x, dy = y - c.y;
          if (dx * dx + dy * dy > r2 || !v.isOccupied(v.index(x, y)) || disc[v.index(x, y)]) continue;
          if (seen_free(x + 1, y) || seen_free(x - 1, y) || seen_free(x, y + 1) || seen_free(x, y - 1)) {
            expected[v.index(x, y)] = 1;
          }
        }
      }
      EXPECT_EQ(reveal(v, c, range), expected) << "trial " << trial << " centre " << c.x << "," << c.y;
    }
  }
}
