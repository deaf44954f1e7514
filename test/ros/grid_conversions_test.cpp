// Message <-> core conversions; plain messages, no roscore.

#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "bodyguards/ros/grid_conversions.hpp"

using namespace bodyguards;

namespace {

// 4 x 3 cells of 0.5 m at origin (-1, 2): row 0 "..#?", row 1 "....", row 2 "????".
nav_msgs::OccupancyGrid tinyMap() {
  nav_msgs::OccupancyGrid m;
  m.header.frame_id = "map";
  m.header.seq = 7;
  m.info.width = 4;
  m.info.height = 3;
  m.info.resolution = 0.5f;
  m.info.origin.position.x = -1.0;
  m.info.origin.position.y = 2.0;
  m.info.origin.orientation.w = 1.0;
  m.data = {0, 0, 100, -1, 0, 0, 0, 0, -1, -1, -1, -1};
  return m;
}

geometry_msgs::Point point(double x, double y) {
  geometry_msgs::Point p;
  p.x = x;
  p.y = y;
  return p;
}

// The message of a ConversionError thrown by f, or "" when none is thrown.
template <typename F>
std::string conversionError(F&& f) {
  try {
    f();
  } catch (const ConversionError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(ValidateGrid, AcceptsAWellFormedMapAndAnAllZeroQuaternion) {
  nav_msgs::OccupancyGrid m = tinyMap();
  EXPECT_NO_THROW(validateGrid(m));
  m.info.origin.orientation.w = 0.0;  // many publishers leave the quaternion all zero
  EXPECT_NO_THROW(validateGrid(m));
}

TEST(ValidateGrid, NamesTheMalformedField) {
  nav_msgs::OccupancyGrid m = tinyMap();
  m.data.pop_back();
  EXPECT_NE(conversionError([&] { validateGrid(m); }).find("data: 11 cells, expected width*height = 4*3 = 12"),
            std::string::npos);

  m = tinyMap();
  m.info.resolution = 0.0f;
  EXPECT_NE(conversionError([&] { validateGrid(m); }).find("info.resolution"), std::string::npos);
  m.info.resolution = -0.5f;
  EXPECT_NE(conversionError([&] { validateGrid(m); }).find("info.resolution"), std::string::npos);
  m.info.resolution = std::numeric_limits<float>::quiet_NaN();
  EXPECT_NE(conversionError([&] { validateGrid(m); }).find("info.resolution"), std::string::npos);

  m = tinyMap();
  m.info.origin.position.y = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(conversionError([&] { validateGrid(m); }).find("info.origin.position"), std::string::npos);

  m = tinyMap();
  m.info.origin.orientation.z = std::sin(0.25);
  m.info.origin.orientation.w = std::cos(0.25);
  EXPECT_NE(conversionError([&] { validateGrid(m); }).find("info.origin.orientation"), std::string::npos);

  m = tinyMap();
  m.info.width = 0;
  m.data.clear();
  EXPECT_NE(conversionError([&] { validateGrid(m); }).find("info.width/height"), std::string::npos);
}

TEST(ToGridView, BorrowsTheMessageCellsWithItsGeometry) {
  const nav_msgs::OccupancyGrid m = tinyMap();
  const GridView v = toGridView(m);
  EXPECT_EQ(v.data(), m.data.data());  // no copy
  EXPECT_EQ(v.width(), 4);
  EXPECT_EQ(v.height(), 3);
  EXPECT_DOUBLE_EQ(v.resolution(), 0.5);
  EXPECT_DOUBLE_EQ(v.originX(), -1.0);
  EXPECT_DOUBLE_EQ(v.originY(), 2.0);
  EXPECT_TRUE(v.isOccupied(v.index(2, 0)));
  EXPECT_TRUE(v.isUnknown(v.index(3, 0)));
  EXPECT_TRUE(v.isFree(v.index(3, 1)));
}

TEST(DecimalResolution, RecoversTheDecimalAFloat32ResolutionWasWrittenAs) {
  EXPECT_EQ(decimalResolution(0.05f), 0.05);
  EXPECT_EQ(decimalResolution(0.2f), 0.2);
  EXPECT_EQ(decimalResolution(0.025f), 0.025);
  EXPECT_EQ(decimalResolution(1.0f), 1.0);
  EXPECT_NE(static_cast<double>(0.2f), 0.2);  // what plain widening would give
  nav_msgs::OccupancyGrid m = tinyMap();
  m.info.resolution = 0.2f;
  EXPECT_EQ(toGridView(m).resolution(), 0.2);
}

TEST(ToGridView, RejectsMalformedMapsAndThresholds) {
  nav_msgs::OccupancyGrid m = tinyMap();
  m.data.push_back(0);
  EXPECT_THROW(toGridView(m), ConversionError);
  EXPECT_THROW(toGridView(tinyMap(), 0), ConversionError);  // occupied_threshold 1..100
  const std::vector<std::int8_t> short_cells(5, 0);
  EXPECT_THROW(toGridView(tinyMap(), short_cells), ConversionError);
}

TEST(WorldToCell, FloorsIntoCellsAndRefusesPointsOffTheMap) {
  const nav_msgs::OccupancyGrid m = tinyMap();
  const GridView v = toGridView(m);
  EXPECT_EQ(worldToCell(v, point(-1.0, 2.0)), std::optional<Cell>(Cell{0, 0}));
  EXPECT_EQ(worldToCell(v, point(0.99, 3.49)), std::optional<Cell>(Cell{3, 2}));
  EXPECT_EQ(worldToCell(v, point(-0.26, 2.6)), std::optional<Cell>(Cell{1, 1}));
  EXPECT_FALSE(worldToCell(v, point(1.0, 2.5)));   // right edge is outside
  EXPECT_FALSE(worldToCell(v, point(-1.01, 2.5)));
  EXPECT_FALSE(worldToCell(v, point(0.0, 3.5)));   // top edge is outside
  EXPECT_FALSE(worldToCell(v, point(std::nan(""), 2.5)));
  EXPECT_FALSE(worldToCell(v, point(1e300, 2.5)));
  EXPECT_FALSE(worldToCell(v, point(0.0, -std::numeric_limits<double>::infinity())));
}

TEST(CellToWorld, GivesCellCentresAndRoundTrips) {
  const nav_msgs::OccupancyGrid m = tinyMap();
  const GridView v = toGridView(m);
  const geometry_msgs::Point c = cellToWorld(v, {3, 1});
  EXPECT_DOUBLE_EQ(c.x, 0.75);
  EXPECT_DOUBLE_EQ(c.y, 2.75);
  EXPECT_DOUBLE_EQ(c.z, 0.0);
  for (int y = 0; y < v.height(); ++y) {
    for (int x = 0; x < v.width(); ++x) {
      EXPECT_EQ(worldToCell(v, cellToWorld(v, {x, y})), std::optional<Cell>(Cell{x, y}));
    }
  }
}

TEST(ToAdversaryCells, PlacesAdversariesAndFallsBackToTheDefaultRange) {
  const nav_msgs::OccupancyGrid m = tinyMap();
  const GridView v = toGridView(m);
  AdversaryArray msg;
  Adversary a;
  a.id = "adv_0";
  a.position = point(0.6, 2.7);
  a.risk_range = 1.5;
  msg.adversaries.push_back(a);
  a.id = "adv_1";
  a.position = point(-0.9, 2.1);
  a.risk_range = 0.0;  // none given: the default applies
  msg.adversaries.push_back(a);
  a.id = "adv_2";
  a.risk_range = std::nan("");
  msg.adversaries.push_back(a);
  a.id = "far";
  a.position = point(5.0, 2.1);
  msg.adversaries.push_back(a);
  a.id = "";
  a.position = point(0.0, std::nan(""));
  msg.adversaries.push_back(a);

  std::vector<std::string> skipped;
  const std::vector<AdversaryCell> out = toAdversaryCells(v, msg, 3.0, &skipped);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[0].cell, (Cell{3, 1}));
  EXPECT_DOUBLE_EQ(out[0].risk_range, 1.5);
  EXPECT_EQ(out[1].cell, (Cell{0, 0}));
  EXPECT_DOUBLE_EQ(out[1].risk_range, 3.0);
  EXPECT_DOUBLE_EQ(out[2].risk_range, 3.0);
  EXPECT_EQ(skipped, (std::vector<std::string>{"far", "#4"}));
  EXPECT_EQ(toAdversaryCells(v, msg, 3.0).size(), 3u);  // skipped list is optional
}

TEST(ToFrontierArray, ConvertsCellCoordinatesToMetres) {
  const nav_msgs::OccupancyGrid m = tinyMap();
  const GridView v = toGridView(m);
  FrontierCluster f;
  f.cells = {4, 5, 6};
  f.centroid_x = 1.0;  // mean column [cells]
  f.centroid_y = 1.0;  // mean row [cells]
  f.representative = {1, 1};
  const FrontierArray msg = toFrontierArray(v, {f}, m.header);
  EXPECT_EQ(msg.header.frame_id, "map");
  EXPECT_EQ(msg.header.seq, 7u);
  ASSERT_EQ(msg.frontiers.size(), 1u);
  EXPECT_DOUBLE_EQ(msg.frontiers[0].centroid.x, -0.25);
  EXPECT_DOUBLE_EQ(msg.frontiers[0].centroid.y, 2.75);
  EXPECT_DOUBLE_EQ(msg.frontiers[0].representative.x, -0.25);
  EXPECT_DOUBLE_EQ(msg.frontiers[0].representative.y, 2.75);
  EXPECT_EQ(msg.frontiers[0].size, 3u);
}

TEST(ToFrontierMarkers, ClearsThenDrawsCellsAndGoalsPerCluster) {
  const nav_msgs::OccupancyGrid m = tinyMap();
  const GridView v = toGridView(m);
  FrontierCluster a;
  a.cells = {4, 5};
  a.representative = {0, 1};
  FrontierCluster b;
  b.cells = {7};
  b.representative = {3, 1};
  const visualization_msgs::MarkerArray out = toFrontierMarkers(v, {a, b}, m.header);
  ASSERT_EQ(out.markers.size(), 5u);
  EXPECT_EQ(out.markers[0].action, visualization_msgs::Marker::DELETEALL);
  EXPECT_EQ(out.markers[1].ns, "frontier_cells");
  EXPECT_EQ(out.markers[1].id, 0);
  ASSERT_EQ(out.markers[1].points.size(), 2u);
  EXPECT_DOUBLE_EQ(out.markers[1].points[1].x, -0.25);  // cell 5 = (1, 1)
  EXPECT_DOUBLE_EQ(out.markers[1].points[1].y, 2.75);
  EXPECT_DOUBLE_EQ(out.markers[1].scale.x, 0.5);
  EXPECT_EQ(out.markers[2].ns, "frontier_goals");
  EXPECT_DOUBLE_EQ(out.markers[2].pose.position.x, -0.75);
  EXPECT_EQ(out.markers[4].id, 1);
  EXPECT_DOUBLE_EQ(out.markers[4].pose.position.x, 0.75);
  for (const auto& mk : out.markers) EXPECT_EQ(mk.header.frame_id, "map");
}

TEST(MaskToOccupancyGrid, KeepsHeaderAndInfoAndMapsSetCells) {
  const nav_msgs::OccupancyGrid m = tinyMap();
  Mask mask(12, 0);
  mask[1] = 1;
  mask[11] = 1;
  const nav_msgs::OccupancyGrid out = maskToOccupancyGrid(m, mask);
  EXPECT_EQ(out.header.frame_id, "map");
  EXPECT_EQ(out.info.width, 4u);
  EXPECT_DOUBLE_EQ(out.info.origin.position.x, -1.0);
  ASSERT_EQ(out.data.size(), 12u);
  EXPECT_EQ(out.data[0], 0);
  EXPECT_EQ(out.data[1], 100);
  EXPECT_EQ(out.data[11], 100);
  const nav_msgs::OccupancyGrid unknowns = maskToOccupancyGrid(m, mask, -1, 0);
  EXPECT_EQ(unknowns.data[1], -1);
  EXPECT_THROW(maskToOccupancyGrid(m, Mask(5, 0)), ConversionError);
}

TEST(ToOccupancyGrid, WrapsCellsInTheMapsGeometry) {
  const nav_msgs::OccupancyGrid m = tinyMap();
  std::vector<std::int8_t> cells(12, -1);
  cells[0] = 100;
  const nav_msgs::OccupancyGrid out = toOccupancyGrid(m, cells);
  EXPECT_EQ(out.data, cells);
  EXPECT_EQ(out.info.height, 3u);
  EXPECT_THROW(toOccupancyGrid(m, {0, 0}), ConversionError);
}

TEST(ToPathMsg, PosesAtCellCentresFacingTheNextPoint) {
  const nav_msgs::OccupancyGrid m = tinyMap();
  const GridView v = toGridView(m);
  const nav_msgs::Path p = toPathMsg(v, {{0, 0}, {1, 1}, {1, 2}}, m.header);
  EXPECT_EQ(p.header.frame_id, "map");
  ASSERT_EQ(p.poses.size(), 3u);
  EXPECT_DOUBLE_EQ(p.poses[0].pose.position.x, -0.75);
  EXPECT_DOUBLE_EQ(p.poses[0].pose.position.y, 2.25);
  EXPECT_DOUBLE_EQ(p.poses[2].pose.position.y, 3.25);
  EXPECT_EQ(p.poses[1].header.frame_id, "map");
  // Heading 45 degrees, then 90 degrees (kept by the last pose).
  EXPECT_NEAR(p.poses[0].pose.orientation.z, std::sin(M_PI / 8), 1e-12);
  EXPECT_NEAR(p.poses[1].pose.orientation.z, std::sin(M_PI / 4), 1e-12);
  EXPECT_NEAR(p.poses[2].pose.orientation.w, std::cos(M_PI / 4), 1e-12);
  EXPECT_TRUE(toPathMsg(v, {}, m.header).poses.empty());
}
