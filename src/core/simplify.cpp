#include "bodyguards/core/simplify.hpp"

#include <cmath>
#include <limits>
#include <memory>
#include <mutex>
#include <string>

#include <ompl/base/MotionValidator.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/util/Console.h>

namespace bodyguards {

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace {

constexpr double kCornerEps = 1e-9;

/// Supercover walk of segment a-b; calls ok(index) for every touched cell, stops at false.
template <typename Ok>
bool walkSegment(const GridView& grid, Point2 a, Point2 b, Ok&& ok) {
  const double res = grid.resolution();
  const double px = (a.x - grid.originX()) / res;
  const double py = (a.y - grid.originY()) / res;
  const double qx = (b.x - grid.originX()) / res;
  const double qy = (b.y - grid.originY()) / res;
  int cx = static_cast<int>(std::floor(px));
  int cy = static_cast<int>(std::floor(py));
  const int ex = static_cast<int>(std::floor(qx));
  const int ey = static_cast<int>(std::floor(qy));
  auto check = [&](int x, int y) { return grid.contains(x, y) && ok(grid.index(x, y)); };
  if (!check(cx, cy)) return false;
  const double dx = qx - px;
  const double dy = qy - py;
  const double inf = std::numeric_limits<double>::infinity();
  const int sx = dx > 0 ? 1 : -1;
  const int sy = dy > 0 ? 1 : -1;
  const double tdx = dx != 0.0 ? std::abs(1.0 / dx) : inf;
  const double tdy = dy != 0.0 ? std::abs(1.0 / dy) : inf;
  double tx = dx > 0 ? (cx + 1 - px) * tdx : (dx < 0 ? (px - cx) * tdx : inf);
  double ty = dy > 0 ? (cy + 1 - py) * tdy : (dy < 0 ? (py - cy) * tdy : inf);
  const int max_steps = std::abs(ex - cx) + std::abs(ey - cy) + 2;
  for (int step = 0; step < max_steps && (cx != ex || cy != ey); ++step) {
    if (std::min(tx, ty) > 1.0) break;
    if (std::abs(tx - ty) <= kCornerEps) {
      // Through a corner: the segment touches both side cells.
      if (!check(cx + sx, cy) || !check(cx, cy + sy)) return false;
      cx += sx;
      cy += sy;
      tx += tdx;
      ty += tdy;
    } else if (tx < ty) {
      cx += sx;
      tx += tdx;
    } else {
      cy += sy;
      ty += tdy;
    }
    if (!check(cx, cy)) return false;
  }
  return true;
}

struct Passability {
  const GridView* grid;
  Traversal traversal;
  MaskView blocked;
  std::size_t exempt;  // the start cell, passable like a search source
  bool operator()(std::size_t i) const {
    return i == exempt || passable(*grid, i, traversal, blocked);
  }
};

class GridMotionValidator : public ob::MotionValidator {
 public:
  GridMotionValidator(const ob::SpaceInformationPtr& si, Passability pass)
      : ob::MotionValidator(si), pass_(pass) {}
  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    const bool ok = walkSegment(*pass_.grid, toPoint(s1), toPoint(s2), pass_);
    ok ? ++valid_ : ++invalid_;
    return ok;
  }
  bool checkMotion(const ob::State* s1, const ob::State* s2,
                   std::pair<ob::State*, double>& last_valid) const override {
    // Only the yes/no answer is used by the simplifier routines we call.
    const bool ok = checkMotion(s1, s2);
    if (!ok) {
      si_->copyState(last_valid.first, s1);
      last_valid.second = 0.0;
    }
    return ok;
  }
  static Point2 toPoint(const ob::State* s) {
    const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
    return {v->values[0], v->values[1]};
  }

 private:
  Passability pass_;
};

/// OMPL's simplifier with its random generator seeded per call, for reproducible output.
class SeededSimplifier : public og::PathSimplifier {
 public:
  SeededSimplifier(const ob::SpaceInformationPtr& si, std::uint32_t seed) : og::PathSimplifier(si) {
    rng_.setLocalSeed(seed);
  }
};

double polylineLength(const std::vector<Point2>& pts) {
  double len = 0.0;
  for (std::size_t i = 1; i < pts.size(); ++i) {
    len += std::hypot(pts[i].x - pts[i - 1].x, pts[i].y - pts[i - 1].y);
  }
  return len;
}

/// Drops cells in the middle of straight runs: the polyline is unchanged.
std::vector<Cell> dropCollinear(const std::vector<Cell>& cells) {
  if (cells.size() <= 2) return cells;
  std::vector<Cell> out{cells.front()};
  for (std::size_t i = 1; i + 1 < cells.size(); ++i) {
    const Cell& p = out.back();
    const Cell& c = cells[i];
    const Cell& n = cells[i + 1];
    const long long cross = static_cast<long long>(c.x - p.x) * (n.y - c.y) -
                            static_cast<long long>(c.y - p.y) * (n.x - c.x);
    const long long dot = static_cast<long long>(c.x - p.x) * (n.x - c.x) +
                          static_cast<long long>(c.y - p.y) * (n.y - c.y);
    if (cross != 0 || dot <= 0) out.push_back(c);
  }
  out.push_back(cells.back());
  return out;
}

/// Greedy string pulling: from each kept vertex jump to the farthest later vertex in sight
/// (scanning forward until sight fails). Never longer, by the triangle inequality.
template <typename Pass>
std::vector<Point2> pullString(const GridView& grid, const std::vector<Point2>& v, const Pass& pass) {
  std::vector<Point2> out{v.front()};
  std::size_t i = 0;
  while (i + 1 < v.size()) {
    std::size_t j = i + 1;
    while (j + 1 < v.size() && walkSegment(grid, v[i], v[j + 1], pass)) ++j;
    out.push_back(v[j]);
    i = j;
  }
  return out;
}

void silenceOmpl() {
  static std::once_flag once;
  std::call_once(once, [] { ompl::msg::setLogLevel(ompl::msg::LOG_NONE); });
}

}  // namespace

void SimplifyConfig::validate() const {
  if (shortcut_attempts < 0) {
    throw CoreError("shortcut_attempts: must be >= 0, got " + std::to_string(shortcut_attempts));
  }
}

bool segmentPassable(const GridView& grid, Point2 a, Point2 b, Traversal traversal,
                     MaskView blocked) {
  if (!std::isfinite(a.x) || !std::isfinite(a.y) || !std::isfinite(b.x) || !std::isfinite(b.y)) {
    throw CoreError("segment: end points must be finite [m]");
  }
  const Passability pass{&grid, traversal, blocked, grid.size()};
  return walkSegment(grid, a, b, pass);
}

std::vector<Point2> growTree(const GridView& grid, Point2 root, const std::vector<Point2>& samples,
                             int max_nodes, double step, Traversal traversal, MaskView blocked) {
  if (!(std::isfinite(step) && step > 0.0)) throw CoreError("step: must be a finite number > 0 [m]");
  if (max_nodes < 0) throw CoreError("max_nodes: must be >= 0, got " + std::to_string(max_nodes));
  const auto finite = [](Point2 p) { return std::isfinite(p.x) && std::isfinite(p.y); };
  if (!finite(root)) throw CoreError("root: must be finite [m]");
  const Passability pass{&grid, traversal, blocked, grid.size()};
  const double too_close = 0.5 * grid.resolution();
  std::vector<Point2> tree{root};
  tree.reserve(static_cast<std::size_t>(max_nodes) + 1);
  for (const Point2& s : samples) {
    if (tree.size() > static_cast<std::size_t>(max_nodes)) break;
    if (!finite(s)) throw CoreError("samples: must be finite [m]");
    std::size_t k = 0;
    double gap = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < tree.size(); ++j) {
      const double d = std::hypot(tree[j].x - s.x, tree[j].y - s.y);
      if (d < gap) {
        gap = d;
        k = j;
      }
    }
    if (gap < too_close) continue;  // already in the tree
    const Point2 p = tree[k];
    const Point2 next = gap <= step ? s : Point2{p.x + (s.x - p.x) / gap * step, p.y + (s.y - p.y) / gap * step};
    if (walkSegment(grid, p, next, pass)) tree.push_back(next);
  }
  return {tree.begin() + 1, tree.end()};
}

WorldPath simplifyPath(const GridView& grid, const std::vector<Cell>& cells,
                       const SimplifyConfig& config, MaskView blocked) {
  config.validate();
  WorldPath out;
  for (std::size_t k = 0; k < cells.size(); ++k) {
    grid.requireInside(cells[k], "cells[" + std::to_string(k) + "]");
  }
  if (cells.empty()) return out;
  const Passability pass{&grid, config.traversal, blocked, grid.index(cells.front())};
  std::vector<Point2> input;
  input.reserve(cells.size());
  for (const Cell& c : cells) input.push_back(grid.center(c));
  for (std::size_t k = 1; k < input.size(); ++k) {
    if (!walkSegment(grid, input[k - 1], input[k], pass)) {
      throw CoreError("cells: the step from cells[" + std::to_string(k - 1) + "] to cells[" +
                      std::to_string(k) + "] is not passable");
    }
  }
  if (cells.size() <= 2) {
    out.points = input;
    out.length = polylineLength(input);
    return out;
  }

  std::vector<Point2> v;
  for (const Cell& c : dropCollinear(cells)) v.push_back(grid.center(c));
  const std::vector<Point2> greedy = pullString(grid, v, pass);
  out.points = greedy;
  out.length = polylineLength(greedy);
  if (config.shortcut_attempts == 0 || greedy.size() <= 2) return out;

  silenceOmpl();
  auto space = std::make_shared<ob::RealVectorStateSpace>(2);
  ob::RealVectorBounds bounds(2);
  bounds.setLow(0, grid.originX());
  bounds.setLow(1, grid.originY());
  bounds.setHigh(0, grid.originX() + grid.width() * grid.resolution());
  bounds.setHigh(1, grid.originY() + grid.height() * grid.resolution());
  space->setBounds(bounds);
  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker([&grid, pass](const ob::State* s) {
    const Cell c = grid.cellAt(GridMotionValidator::toPoint(s));
    return grid.contains(c) && pass(grid.index(c));
  });
  si->setMotionValidator(std::make_shared<GridMotionValidator>(si, pass));
  si->setup();

  og::PathGeometric path(si);
  for (const Point2& p : greedy) {
    ob::State* s = si->allocState();
    auto* rv = s->as<ob::RealVectorStateSpace::StateType>();
    rv->values[0] = p.x;
    rv->values[1] = p.y;
    path.append(s);
    si->freeState(s);
  }
  SeededSimplifier simplifier(si, config.seed);
  const auto attempts = static_cast<unsigned>(config.shortcut_attempts);
  simplifier.shortcutPath(path, attempts, attempts, 0.33, 0.005);
  std::vector<Point2> refined;
  for (std::size_t k = 0; k < path.getStateCount(); ++k) {
    refined.push_back(GridMotionValidator::toPoint(path.getState(k)));
  }
  // OMPL's shortcuts insert interpolated vertices; pull the string once more to drop them.
  refined = pullString(grid, refined, pass);
  const double refined_length = polylineLength(refined);
  if (refined_length <= out.length) {
    out.points = std::move(refined);
    out.length = refined_length;
  }
  return out;
}

}  // namespace bodyguards
