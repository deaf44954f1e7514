#include <gtest/gtest.h>

#include "ascii_grid.hpp"
#include "bodyguards/core/risk.hpp"

using namespace bodyguards;
using bodyguards::test::AsciiGrid;
using bodyguards::test::countSet;

TEST(RiskRegions, UnionOfAdversaryDiscsStopsAtWalls) {
  const AsciiGrid g({
      "...#...",
      "...#...",
      "...#...",
  });
  const GridView v = g.view();
  const Mask m = riskRegions(v, {{{0, 1}, 2.0}, {{6, 1}, 1.0}});
  EXPECT_TRUE(m[v.index(2, 1)]);
  EXPECT_FALSE(m[v.index(4, 1)]);  // behind the wall from the first; 2 cells from the second
  EXPECT_TRUE(m[v.index(5, 1)]);
  EXPECT_FALSE(m[v.index(4, 0)]);
}

TEST(PotentialRiskZones, WorkspaceEdgeGivesNoZone) {
  // Unknown only beyond the grid edge: a fully known map has no frontier, no zone.
  const AsciiGrid known(std::vector<std::string>(5, "....."));
  EXPECT_EQ(countSet(potentialRiskZones(known.view())), 0);
  // A corridor two cells wide: every cell lies on the workspace edge, so its frontier does
  // too, and only the option to keep border points makes a zone.
  const AsciiGrid edge({
      ".....??",
      ".....??",
  });
  RiskZoneConfig cfg;
  cfg.risk_range = 2.0;
  cfg.sample_step = 1.0;
  cfg.ignore_border = true;
  EXPECT_EQ(countSet(potentialRiskZones(edge.view(), cfg)), 0);
  cfg.ignore_border = false;
  const Mask m = potentialRiskZones(edge.view(), cfg);
  EXPECT_TRUE(m[edge.view().index(2, 0)]);
  EXPECT_FALSE(m[edge.view().index(1, 0)]);  // 3 cells from the nearest frontier cell
  EXPECT_FALSE(m[edge.view().index(5, 0)]);  // unknown cells are not part of Z_h
}

TEST(PotentialRiskZones, DiscsAroundFrontierReachIntoKnownSpaceOnly) {
  const AsciiGrid g({
      "??????????",
      "??????????",
      "..........",
      "..........",
      "..........",
      "..........",
      "..........",
      "..........",
  });
  RiskZoneConfig cfg;
  cfg.risk_range = 3.0;
  cfg.sample_step = 1.0;
  const GridView v = g.view();
  const Mask m = potentialRiskZones(v, cfg);
  for (int x = 1; x < 9; ++x) {
    EXPECT_TRUE(m[v.index(x, 2)]) << x;
    EXPECT_TRUE(m[v.index(x, 5)]) << x;   // 3 cells from the frontier row
    EXPECT_FALSE(m[v.index(x, 6)]) << x;  // 4 cells away
    EXPECT_FALSE(m[v.index(x, 1)]) << x;  // unknown cells are not part of Z_h
  }
}

TEST(PotentialRiskZones, WallShieldsTheOtherSide) {
  const AsciiGrid g({
      "??????",
      "......",
      "######",
      "......",
  });
  RiskZoneConfig cfg;
  cfg.risk_range = 3.0;
  cfg.sample_step = 1.0;
  const Mask m = potentialRiskZones(g.view(), cfg);
  for (int x = 0; x < 6; ++x) EXPECT_FALSE(m[g.view().index(x, 3)]);
  EXPECT_TRUE(m[g.view().index(2, 1)]);
}

TEST(UpdateSafe, ZonesBecomeUnknownAndRiskBecomesUnsafe) {
  const AsciiGrid g({"....#"});
  Mask zones{1, 1, 0, 0, 1};
  Mask risk{0, 1, 0, 1, 0};
  const auto out = updateSafe(g.view(), MaskView{zones.data()}, MaskView{risk.data()});
  EXPECT_EQ(out[0], kUnknown);
  EXPECT_EQ(out[1], kOccupied);   // risk wins over zone
  EXPECT_EQ(out[2], kFree);
  EXPECT_EQ(out[3], kOccupied);
  EXPECT_EQ(out[4], kOccupied);   // occupied cells stay occupied
  UpdateSafeConfig bad;
  bad.unsafe_value = -3;
  EXPECT_THROW(bad.validate(), CoreError);
}

TEST(SafeMap, ComputesZonesRiskAndTheSafeGridTogether) {
  const AsciiGrid g({
      "?.........",
      "..........",
      "..........",
  });
  RiskZoneConfig cfg;
  cfg.risk_range = 1.5;
  cfg.sample_step = 1.0;
  cfg.ignore_border = false;
  const SafeMap sm = computeSafeMap(g.view(), {{{9, 2}, 1.0}}, cfg);
  EXPECT_TRUE(sm.zones[g.view().index(1, 1)]);
  EXPECT_TRUE(sm.risk[g.view().index(8, 2)]);
  EXPECT_EQ(sm.grid[g.view().index(1, 1)], kUnknown);
  EXPECT_EQ(sm.grid[g.view().index(8, 2)], kOccupied);
  EXPECT_EQ(sm.grid[g.view().index(5, 1)], kFree);
}

TEST(SafeMap, RiskRegionsAreJudgedBySightOnTheSightMap) {
  // A pocket filled as an obstacle to walk (row 1, x = 3 on the working map) stands between
  // the adversary at (5, 1) and the cell (1, 1); on the map as seen the pocket is unknown,
  // which an adversary sees through.
  const AsciiGrid seen({
      "#######",
      "#..?..#",
      "#######",
  });
  const AsciiGrid filled({
      "#######",
      "#..#..#",
      "#######",
  });
  RiskZoneConfig cfg;
  cfg.risk_range = 5.0;
  cfg.ignore_border = false;
  const std::vector<AdversaryCell> adversary{{{5, 1}, 5.0}};
  const int behind = filled.view().index(1, 1);
  EXPECT_FALSE(computeSafeMap(filled.view(), adversary, cfg).risk[behind]);
  const GridView sight = seen.view();
  const SafeMap sm = computeSafeMap(filled.view(), adversary, cfg, {}, &sight);
  EXPECT_TRUE(sm.risk[behind]);
  EXPECT_EQ(sm.grid[behind], kOccupied);
  const AsciiGrid other({"###", "#.#", "###"});
  const GridView wrong = other.view();
  EXPECT_THROW(computeSafeMap(filled.view(), adversary, cfg, {}, &wrong), CoreError);
}

TEST(PotentialRiskZones, SmallFrontierClustersCanBeIgnored) {
  // One unseen wall cell at (3, 1) leaves a frontier cluster of three cells in row 2.
  const AsciiGrid g({
      "#####?",
      "###?##",
      "#....#",
      "#....#",
      "######",
  });
  RiskZoneConfig cfg;
  cfg.risk_range = 2.0;
  cfg.sample_step = 1.0;
  cfg.ignore_border = false;
  EXPECT_GT(countSet(potentialRiskZones(g.view(), cfg)), 0);
  cfg.min_cluster_size = 4;
  EXPECT_EQ(countSet(potentialRiskZones(g.view(), cfg)), 0);
  cfg.min_cluster_size = 0;
  EXPECT_THROW(cfg.validate(), CoreError);
}

TEST(PocketZones, AFilledPocketMaySeeOutButNotThroughWalls) {
  // bench safety mission 719: an adversary stood in a one-cell pocket against a wall.
  const AsciiGrid seen({
      "#########",
      "#...?...#",
      "####.####",
      "#########",
  });
  const AsciiGrid filled({
      "#########",
      "#...#...#",
      "####.####",
      "#########",
  });
  const Mask z = pocketZones(filled.view(), seen.view(), 2.0);
  const GridView g = filled.view();
  EXPECT_TRUE(z[g.index(3, 1)]);    // beside the pocket, in its sight
  EXPECT_TRUE(z[g.index(5, 1)]);
  EXPECT_TRUE(z[g.index(4, 2)]);
  EXPECT_FALSE(z[g.index(4, 1)]);   // the pocket itself is no known free space
  EXPECT_FALSE(z[g.index(1, 1)]);   // out of range
  EXPECT_EQ(countSet(pocketZones(seen.view(), seen.view(), 2.0)), 0);  // nothing filled
  const GridView sight = seen.view();
  const SafeMap sm = computeSafeMap(filled.view(), {}, RiskZoneConfig{}, {}, &sight);
  EXPECT_TRUE(sm.zones[g.index(3, 1)]);
  EXPECT_EQ(sm.grid[g.index(3, 1)], kUnknown);
  EXPECT_THROW(pocketZones(filled.view(), seen.view(), 0.0), CoreError);
}
