#include "bodyguards/core/distance.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <queue>
#include <string>
#include <utility>

namespace bodyguards {

namespace {

constexpr double kSqrt2 = 1.4142135623730951;

struct Step {
  int dx;
  int dy;
  bool diagonal;
};
constexpr Step kSteps[8] = {{1, 0, false},  {-1, 0, false}, {0, 1, false},  {0, -1, false},
                            {1, 1, true},   {1, -1, true},  {-1, 1, true},  {-1, -1, true}};

/// Calls visit(neighbour_index, is_diagonal) for every legal move out of cell (x, y).
template <typename Visit>
inline void forEachMove(const GridView& grid, int x, int y, Traversal t, MaskView blocked,
                        Visit&& visit) {
  for (const Step& s : kSteps) {
    const int nx = x + s.dx;
    const int ny = y + s.dy;
    if (!grid.contains(nx, ny)) continue;
    const std::size_t n = grid.index(nx, ny);
    if (!passable(grid, n, t, blocked)) continue;
    if (s.diagonal && (!passable(grid, grid.index(nx, y), t, blocked) ||
                       !passable(grid, grid.index(x, ny), t, blocked))) {
      continue;
    }
    visit(n, s.diagonal);
  }
}

using Entry = std::pair<double, int>;

}  // namespace

void PathConfig::validate() const {
  if (!(max_distance > 0.0)) {
    throw CoreError("max_distance: must be > 0 [m] (inf for no limit)");
  }
}

std::vector<double> distanceField(const GridView& grid, Cell source, const PathConfig& config,
                                  MaskView blocked) {
  config.validate();
  grid.requireInside(source, "source");
  const double inf = std::numeric_limits<double>::infinity();
  const double straight = grid.resolution();
  const double diagonal = grid.resolution() * kSqrt2;
  std::vector<double> dist(grid.size(), inf);
  // Entries pushed through one kind of step arrive in non-decreasing order, so each
  // FIFO stays sorted and the smaller front is always the global minimum.
  std::deque<Entry> straight_queue;
  std::deque<Entry> diagonal_queue;
  const int s = static_cast<int>(grid.index(source));
  dist[s] = 0.0;
  straight_queue.emplace_back(0.0, s);
  while (!straight_queue.empty() || !diagonal_queue.empty()) {
    std::deque<Entry>* q;
    if (diagonal_queue.empty()) {
      q = &straight_queue;
    } else if (straight_queue.empty()) {
      q = &diagonal_queue;
    } else {
      q = straight_queue.front().first <= diagonal_queue.front().first ? &straight_queue
                                                                        : &diagonal_queue;
    }
    const auto [d, i] = q->front();
    q->pop_front();
    if (d > dist[i]) continue;  // stale entry
    const Cell c = grid.cell(i);
    forEachMove(grid, c.x, c.y, config.traversal, blocked, [&](std::size_t n, bool diag) {
      const double nd = d + (diag ? diagonal : straight);
      if (nd < dist[n] && nd <= config.max_distance) {
        dist[n] = nd;
        (diag ? diagonal_queue : straight_queue).emplace_back(nd, static_cast<int>(n));
      }
    });
  }
  return dist;
}

GridPath astar(const GridView& grid, Cell start, Cell goal, const PathConfig& config,
               MaskView blocked) {
  config.validate();
  grid.requireInside(start, "start");
  grid.requireInside(goal, "goal");
  GridPath result;
  const int s = static_cast<int>(grid.index(start));
  const int g = static_cast<int>(grid.index(goal));
  if (s == g) {
    result.cells.push_back(start);
    result.length = 0.0;
    return result;
  }
  if (!passable(grid, g, config.traversal, blocked)) return result;

  const double inf = std::numeric_limits<double>::infinity();
  const double res = grid.resolution();
  const double straight = res;
  const double diagonal = res * kSqrt2;
  auto heuristic = [&](std::size_t i) {
    const Cell c = grid.cell(i);
    const int dx = std::abs(c.x - goal.x);
    const int dy = std::abs(c.y - goal.y);
    const int lo = std::min(dx, dy);
    const int hi = std::max(dx, dy);
    // Slightly shrunk so float rounding never makes it inadmissible.
    return ((hi - lo) * straight + lo * diagonal) * (1.0 - 1e-12);
  };
  std::vector<double> cost(grid.size(), inf);
  std::vector<int> parent(grid.size(), -1);
  std::vector<std::uint8_t> closed(grid.size(), 0);
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> open;
  cost[s] = 0.0;
  open.emplace(heuristic(s), s);
  while (!open.empty()) {
    const int i = open.top().second;
    open.pop();
    if (closed[i]) continue;
    closed[i] = 1;
    if (i == g) break;
    const Cell c = grid.cell(i);
    const double ci = cost[i];
    forEachMove(grid, c.x, c.y, config.traversal, blocked, [&](std::size_t n, bool diag) {
      if (closed[n]) return;
      const double nc = ci + (diag ? diagonal : straight);
      if (nc < cost[n]) {
        cost[n] = nc;
        parent[n] = i;
        open.emplace(nc + heuristic(n), static_cast<int>(n));
      }
    });
  }
  if (!closed[g]) return result;
  for (int i = g; i != -1; i = parent[i]) result.cells.push_back(grid.cell(i));
  std::reverse(result.cells.begin(), result.cells.end());
  result.length = cost[g];
  return result;
}

}  // namespace bodyguards
