#include <gtest/gtest.h>

#include <cmath>
#include <queue>
#include <string>
#include <vector>

#include "ascii_grid.hpp"
#include "bodyguards/core/distance.hpp"

using namespace bodyguards;
using bodyguards::test::AsciiGrid;

namespace {
const double kInf = std::numeric_limits<double>::infinity();
const double kSqrt2 = std::sqrt(2.0);
}  // namespace

TEST(DistanceField, CorridorDistancesAreStepCountsTimesResolution) {
  const AsciiGrid g({
      "#######",
      ".......",
      "#######",
  }, 0.5);
  const auto d = distanceField(g.view(), {0, 1});
  for (int x = 0; x < 7; ++x) EXPECT_DOUBLE_EQ(d[g.view().index(x, 1)], 0.5 * x);
  EXPECT_EQ(d[g.view().index(3, 0)], kInf);
}

TEST(DistanceField, DiagonalsCostSqrt2AndNeverCutCorners) {
  const AsciiGrid g({
      "...",
      ".#.",
      "...",
  });
  const auto d = distanceField(g.view(), {0, 0});
  EXPECT_DOUBLE_EQ(d[g.view().index(1, 0)], 1.0);
  EXPECT_DOUBLE_EQ(d[g.view().index(0, 2)], 2.0);
  // The diagonal (1,0)->(2,1) would cut past the obstacle at (1,1): go round instead.
  EXPECT_DOUBLE_EQ(d[g.view().index(2, 1)], 3.0);
  EXPECT_DOUBLE_EQ(d[g.view().index(2, 2)], 4.0);
  EXPECT_EQ(d[g.view().index(1, 1)], kInf);
}

TEST(DistanceField, OpenFieldUsesOctileDistance) {
  const AsciiGrid g({
      ".....",
      ".....",
      ".....",
  });
  const auto d = distanceField(g.view(), {0, 0});
  EXPECT_NEAR(d[g.view().index(4, 2)], 2 * kSqrt2 + 2, 1e-12);
}

TEST(DistanceField, TraversalModesTreatUnknownDifferently) {
  const AsciiGrid g({
      "..?..",
  });
  const GridView v = g.view();
  PathConfig known;
  PathConfig unknown;
  unknown.traversal = Traversal::UnknownFree;
  EXPECT_EQ(distanceField(v, {0, 0}, known)[v.index(4, 0)], kInf);
  EXPECT_DOUBLE_EQ(distanceField(v, {0, 0}, unknown)[v.index(4, 0)], 4.0);
}

TEST(DistanceField, BlockedMaskActsAsObstacle) {
  const AsciiGrid g({
      ".....",
  });
  Mask blocked(5, 0);
  blocked[2] = 1;
  const auto d = distanceField(g.view(), {0, 0}, {}, MaskView{blocked.data()});
  EXPECT_EQ(d[4], kInf);
  EXPECT_DOUBLE_EQ(d[1], 1.0);
}

TEST(DistanceField, MaxDistanceStopsTheSearch) {
  const AsciiGrid g({"......"});
  PathConfig cfg;
  cfg.max_distance = 2.5;
  const auto d = distanceField(g.view(), {0, 0}, cfg);
  EXPECT_DOUBLE_EQ(d[2], 2.0);
  EXPECT_EQ(d[3], kInf);
}

TEST(DistanceField, SourceOutsideTheGridThrows) {
  const AsciiGrid g({"..."});
  EXPECT_THROW(distanceField(g.view(), {3, 0}), CoreError);
  EXPECT_THROW(distanceField(g.view(), {0, -1}), CoreError);
}

TEST(AStar, LengthEqualsDistanceFieldAndPathIsConnected) {
  const AsciiGrid g({
      "..........",
      ".########.",
      ".#......#.",
      ".#.####.#.",
      ".#.#..#.#.",
      "...#..#...",
  }, 0.2);
  const GridView v = g.view();
  const auto d = distanceField(v, {4, 4});
  for (int y = 0; y < v.height(); ++y) {
    for (int x = 0; x < v.width(); ++x) {
      const GridPath p = astar(v, {4, 4}, {x, y});
      const double expected = d[v.index(x, y)];
      if (std::isinf(expected)) {
        EXPECT_FALSE(p.found());
        EXPECT_TRUE(std::isinf(p.length));
        continue;
      }
      ASSERT_TRUE(p.found());
      EXPECT_NEAR(p.length, expected, 1e-9);
      EXPECT_EQ(p.cells.front(), (Cell{4, 4}));
      EXPECT_EQ(p.cells.back(), (Cell{x, y}));
      double len = 0.0;
      for (std::size_t k = 1; k < p.cells.size(); ++k) {
        const int dx = std::abs(p.cells[k].x - p.cells[k - 1].x);
        const int dy = std::abs(p.cells[k].y - p.cells[k - 1].y);
        ASSERT_LE(std::max(dx, dy), 1);
        EXPECT_TRUE(v.isFree(v.index(p.cells[k])));
        len += (dx + dy == 2 ? kSqrt2 : 1.0) * 0.2;
      }
      EXPECT_NEAR(len, p.length, 1e-9);
    }
  }
}

TEST(AStar, UnreachableGoalIsANormalResult) {
  const AsciiGrid g({
      "..#..",
  });
  const GridPath p = astar(g.view(), {0, 0}, {4, 0});
  EXPECT_FALSE(p.found());
  EXPECT_EQ(p.length, kInf);
  const GridPath same = astar(g.view(), {0, 0}, {0, 0});
  EXPECT_DOUBLE_EQ(same.length, 0.0);
  EXPECT_EQ(same.cells.size(), 1u);
}

TEST(DistancesTo, EqualsTheFieldBitForBitAtEveryTarget) {
  const AsciiGrid g({
      "..........",
      ".########.",
      ".#......#.",
      ".#.####.#.",
      ".#.#..#.#?",
      "...#..#..?",
  }, 0.2);
  const GridView v = g.view();
  for (Traversal t : {Traversal::KnownFree, Traversal::UnknownFree}) {
    PathConfig cfg;
    cfg.traversal = t;
    const auto d = distanceField(v, {4, 4}, cfg);
    // One near target (stops early), a far one, an unreachable one, a duplicate, the source.
    const std::vector<Cell> targets{{5, 4}, {9, 0}, {4, 1}, {5, 4}, {4, 4}, {9, 5}};
    const auto some = distancesTo(v, {4, 4}, targets, cfg);
    ASSERT_EQ(some.size(), targets.size());
    for (std::size_t k = 0; k < targets.size(); ++k) {
      EXPECT_EQ(some[k], d[v.index(targets[k])]) << "target " << k;  // exact, not near
    }
  }
}

TEST(DistancesTo, HonoursBlockedCellsAndMaxDistance) {
  const AsciiGrid g({"......"});
  Mask blocked(6, 0);
  blocked[3] = 1;
  EXPECT_EQ(distancesTo(g.view(), {0, 0}, {{5, 0}, {2, 0}}, {}, MaskView{blocked.data()}),
            (std::vector<double>{kInf, 2.0}));
  PathConfig cfg;
  cfg.max_distance = 2.5;
  EXPECT_EQ(distancesTo(g.view(), {0, 0}, {{2, 0}, {3, 0}}, cfg), (std::vector<double>{2.0, kInf}));
  EXPECT_TRUE(distancesTo(g.view(), {0, 0}, {}).empty());
  EXPECT_THROW(distancesTo(g.view(), {0, 0}, {{6, 0}}), CoreError);
}

TEST(UnknownCost, StepsIntoUnknownCellsCostKTimesTheirLength) {
  const AsciiGrid g({
      "..??..",
  });
  const GridView v = g.view();
  PathConfig cfg;
  cfg.traversal = Traversal::UnknownFree;
  cfg.unknown_cost = 3.0;
  const auto d = distanceField(v, {0, 0}, cfg);
  EXPECT_DOUBLE_EQ(d[v.index(1, 0)], 1.0);
  EXPECT_DOUBLE_EQ(d[v.index(2, 0)], 4.0);  // the step into an unknown cell costs 3
  EXPECT_DOUBLE_EQ(d[v.index(3, 0)], 7.0);
  EXPECT_DOUBLE_EQ(d[v.index(5, 0)], 9.0);  // steps into free cells cost 1 again
}

TEST(UnknownCost, PrefersTheLongerWayThroughKnownSpaceWhenUnknownCostsMore) {
  // From (0,0) to (4,0): straight through the unknown is 4 steps; round through the known
  // row below, 2 straight and 2 diagonal ones.
  const AsciiGrid g({
      ".???.",
      ".....",
  });
  const GridView v = g.view();
  PathConfig cfg;
  cfg.traversal = Traversal::UnknownFree;
  EXPECT_DOUBLE_EQ(distanceField(v, {0, 0}, cfg)[v.index(4, 0)], 4.0);
  cfg.unknown_cost = 2.0;
  EXPECT_DOUBLE_EQ(distanceField(v, {0, 0}, cfg)[v.index(4, 0)], 2.0 + 2.0 * kSqrt2);
  EXPECT_DOUBLE_EQ(distanceField(v, {0, 0}, cfg)[v.index(2, 0)], 4.0);  // two steps into the unknown
}

TEST(UnknownCost, MatchesAPlainDijkstraOnRandomGrids) {
  // A reference Dijkstra with a priority queue over the same moves and costs.
  bodyguards::test::Lcg next(7);
  for (int trial = 0; trial < 20; ++trial) {
    const int w = 17, h = 13;
    std::vector<std::string> rows(h, std::string(w, '.'));
    for (auto& row : rows)
      for (char& c : row) {
        const auto r = next() % 10;
        c = r < 4 ? '?' : (r < 5 ? '#' : '.');
      }
    const AsciiGrid g(rows, 0.3);
    const GridView v = g.view();
    PathConfig cfg;
    cfg.traversal = Traversal::UnknownFree;
    cfg.unknown_cost = 1.0 + (trial % 4) * 0.7;
    const Cell source{static_cast<int>(next() % w), static_cast<int>(next() % h)};
    const auto d = distanceField(v, source, cfg);
    std::vector<double> ref(v.size(), kInf);
    using Item = std::pair<double, int>;
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
    ref[v.index(source)] = 0.0;
    open.push({0.0, static_cast<int>(v.index(source))});
    auto ok = [&](int x, int y) {
      return x >= 0 && y >= 0 && x < w && y < h && passable(v, v.index(x, y), cfg.traversal, {});
    };
    while (!open.empty()) {
      const auto [dist, i] = open.top();
      open.pop();
      if (dist > ref[i]) continue;
      const int x = i % w, y = i / w;
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy) {
          if ((dx == 0 && dy == 0) || !ok(x + dx, y + dy)) continue;
          if (dx != 0 && dy != 0 && !(ok(x + dx, y) && ok(x, y + dy))) continue;
          const int n = static_cast<int>(v.index(x + dx, y + dy));
          const double step = 0.3 * ((dx != 0 && dy != 0) ? kSqrt2 : 1.0) * (v.data()[n] < 0 ? cfg.unknown_cost : 1.0);
          if (dist + step < ref[n]) {
            ref[n] = dist + step;
            open.push({ref[n], n});
          }
        }
    }
    for (std::size_t k = 0; k < v.size(); ++k) {
      if (std::isinf(ref[k])) {
        EXPECT_EQ(d[k], kInf) << "trial " << trial << " cell " << k;
      } else {
        EXPECT_NEAR(d[k], ref[k], 1e-9) << "trial " << trial << " cell " << k;
      }
    }
    const std::vector<Cell> targets{{0, 0}, {w - 1, h - 1}, source};
    const auto some = distancesTo(v, source, targets, cfg);
    for (std::size_t k = 0; k < targets.size(); ++k) EXPECT_EQ(some[k], d[v.index(targets[k])]);
  }
}

TEST(UnknownCost, IsCheckedAndLeftToTheFieldsAlone) {
  const AsciiGrid g({"..?.."});
  PathConfig cfg;
  cfg.traversal = Traversal::UnknownFree;
  cfg.unknown_cost = 0.5;
  EXPECT_THROW(distanceField(g.view(), {0, 0}, cfg), CoreError);
  cfg.unknown_cost = kInf;
  EXPECT_THROW(distanceField(g.view(), {0, 0}, cfg), CoreError);
  cfg.unknown_cost = 2.0;
  EXPECT_THROW(astar(g.view(), {0, 0}, {4, 0}, cfg), CoreError);
}

TEST(UnknownCost, HonoursBlockedCellsAndMaxDistance) {
  const AsciiGrid g({"..??.."});
  const GridView v = g.view();
  PathConfig cfg;
  cfg.traversal = Traversal::UnknownFree;
  cfg.unknown_cost = 2.0;
  cfg.max_distance = 5.0;  // 1 + 2 + 2 = 5 reaches (3,0); (4,0) at 6 is beyond
  const auto d = distanceField(v, {0, 0}, cfg);
  EXPECT_DOUBLE_EQ(d[v.index(3, 0)], 5.0);
  EXPECT_EQ(d[v.index(4, 0)], kInf);
  Mask blocked(6, 0);
  blocked[2] = 1;  // the first unknown cell
  cfg.max_distance = kInf;
  EXPECT_EQ(distancesTo(v, {0, 0}, {{1, 0}, {5, 0}}, cfg, MaskView{blocked.data()}),
            (std::vector<double>{1.0, kInf}));
}
