#include "bodyguards/core/distance.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "padded_grid.hpp"

namespace bodyguards {

namespace {

constexpr double kSqrt2 = 1.4142135623730951;

struct Entry {
  double d;
  int i;
};

/// Calls visit(neighbour, dx, dy) for every legal move out of padded index i.
/// A diagonal move needs both cells it cuts past to be passable.
template <typename Visit>
inline void forEachMove(const std::uint8_t* pass, int w, int i, Visit&& visit) {
  const int e = i + 1, west = i - 1, n = i + w, s = i - w;
  const bool pe = pass[e], pw = pass[west], pn = pass[n], ps = pass[s];
  if (pe) visit(e, 1, 0);
  if (pw) visit(west, -1, 0);
  if (pn) visit(n, 0, 1);
  if (ps) visit(s, 0, -1);
  if (pe && pn && pass[n + 1]) visit(n + 1, 1, 1);
  if (pw && pn && pass[n - 1]) visit(n - 1, -1, 1);
  if (pe && ps && pass[s + 1]) visit(s + 1, 1, -1);
  if (pw && ps && pass[s - 1]) visit(s - 1, -1, -1);
}

/// A growable buffer whose push has an inline fast path (std::vector's does not inline
/// well here), reused across calls.
template <typename T>
class Buffer {
 public:
  void clear() { size_ = 0; }
  std::size_t size() const { return size_; }
  T& operator[](std::size_t k) { return data_[k]; }
  void push(const T& v) {
    if (size_ == data_.size()) data_.resize(std::max<std::size_t>(1024, 2 * data_.size()));
    data_[size_++] = v;
  }

 private:
  std::vector<T> data_;
  std::size_t size_ = 0;
};

/// A FIFO over a reused buffer sized for the worst case: the head just advances.
/// Each directed move relaxes at most once (only a cell's final pop relaxes), so one kind
/// of step pushes at most 4 entries per cell.
class Fifo {
 public:
  Fifo() = default;
  Fifo(std::vector<Entry>& buffer, std::size_t cells) {
    if (buffer.size() < 4 * cells + 1) buffer.resize(4 * cells + 1);
    items_ = buffer.data();
  }
  bool empty() const { return head_ == tail_; }
  const Entry& front() const { return items_[head_]; }
  void pop() { ++head_; }
  void push(double d, int i) { items_[tail_++] = Entry{d, i}; }
  std::size_t tail() const { return tail_; }

 private:
  Entry* items_ = nullptr;
  std::size_t head_ = 0;
  std::size_t tail_ = 0;
};

/// Per-thread buffers reused across calls: planning calls these many times a second, and
/// fresh multi-megabyte allocations would be paid again in page faults on every call.
/// An A* queue entry: f = g + h [m] and the padded cell.
struct OpenEntry {
  double f;
  int i;
};

/// Number of distinct reduced step costs c + h(next) - h(here) under the octile heuristic.
constexpr int kReducedCosts = 6;

struct Scratch {
  std::vector<double> dist;
  // dist is all infinity again (distancesTo() resets the cells its search pushed, listed in
  // the first pushed[q] entries of steps[q]), so the next search needs no full reset.
  bool dist_clean = false;
  std::size_t pushed[4] = {};
  Buffer<OpenEntry> open[kReducedCosts];
  std::vector<Entry> steps[4];  // runDijkstra()'s FIFOs, one per kind of step
  std::vector<int> parent;
  std::vector<std::uint8_t> closed;
};
thread_local Scratch scratch;

}  // namespace

void PathConfig::validate() const {
  if (!(max_distance > 0.0)) {
    throw CoreError("max_distance: must be > 0 [m] (inf for no limit)");
  }
  if (!(unknown_cost >= 1.0 && std::isfinite(unknown_cost))) {
    throw CoreError("unknown_cost: must be a finite number >= 1");
  }
}

namespace {

/// The Dijkstra of distanceField() over the padded grid, into scratch.dist; with kSettle, it
/// stops once @p remaining of the padded cells marked 1 in @p settle have been settled (a
/// template, so that the whole field pays no check in its inner loop). With kWeighted, a
/// step into an unknown cell (passability 2) costs PathConfig::unknown_cost times its length.
///
/// Entries pushed through one kind of step (straight or diagonal, into a free or a weighted
/// cell) arrive in non-decreasing order, so each kind's FIFO stays sorted and the smallest
/// front is the global minimum: exact Dijkstra in O(n). Ties go to the lower kind.
template <bool kSettle, bool kWeighted>
void runDijkstra(const GridView& grid, const detail::PaddedPassability& pad, Cell source,
                 const PathConfig& config, std::uint8_t* settle, std::size_t remaining) {
  constexpr int kKinds = kWeighted ? 4 : 2;
  const double inf = std::numeric_limits<double>::infinity();
  const double k = kWeighted ? config.unknown_cost : 1.0;
  const double res = grid.resolution();
  const double cost[4] = {res, res * kSqrt2, res * k, res * kSqrt2 * k};
  const std::uint8_t* pass = pad.data();
  const int w = pad.width();
  Scratch& sc = scratch;  // one thread-local lookup, not one per access
  std::vector<double>& dist = sc.dist;
  if (!sc.dist_clean || dist.size() != pad.size()) dist.assign(pad.size(), inf);
  sc.dist_clean = false;
  Fifo queues[kKinds];
  for (int q = 0; q < kKinds; ++q) queues[q] = Fifo(sc.steps[q], pad.size());
  const auto done = [&]() {  // what the search wrote into dist, for resetDist()
    for (int q = 0; q < 4; ++q) sc.pushed[q] = q < kKinds ? queues[q].tail() : 0;
  };
  const int s = static_cast<int>(pad.padded(source.x, source.y));
  dist[s] = 0.0;
  queues[0].push(0.0, s);
  const double max_d = config.max_distance;
  for (;;) {
    Fifo* best = nullptr;
    for (Fifo& q : queues) {
      if (!q.empty() && (best == nullptr || q.front().d < best->front().d)) best = &q;
    }
    if (best == nullptr) return done();  // every FIFO is empty
    const Entry e = best->front();
    best->pop();
    if (e.d > dist[e.i]) continue;  // stale
    if constexpr (kSettle) {
      if (settle[e.i]) {
        settle[e.i] = 0;  // popped unstale: its distance is final
        if (--remaining == 0) return done();
      }
    }
    forEachMove(pass, w, e.i, [&](int n, int dx, int dy) {
      int kind = (dx != 0 && dy != 0) ? 1 : 0;
      if constexpr (kWeighted) kind += pass[n] == 2 ? 2 : 0;
      const double nd = e.d + cost[kind];
      if (nd < dist[n] && nd <= max_d) {
        dist[n] = nd;
        queues[kind].push(nd, n);
      }
    });
  }
}

/// Sets the cells of scratch.dist that the last search wrote (each write pushed an entry)
/// back to infinity, which costs that search's share of the grid instead of all of it.
void resetDist() {
  Scratch& sc = scratch;
  const double inf = std::numeric_limits<double>::infinity();
  for (int q = 0; q < 4; ++q) {
    const Entry* items = sc.steps[q].data();
    for (std::size_t j = 0; j < sc.pushed[q]; ++j) sc.dist[items[j].i] = inf;
  }
  sc.dist_clean = true;
}

/// The Dijkstra of @p config: two kinds of step when unknown cells cost as much as free ones.
template <bool kSettle>
void dijkstra(const GridView& grid, const detail::PaddedPassability& pad, Cell source,
              const PathConfig& config, std::uint8_t* settle, std::size_t remaining) {
  if (config.unknown_cost == 1.0 || config.traversal != Traversal::UnknownFree) {
    runDijkstra<kSettle, false>(grid, pad, source, config, settle, remaining);
  } else {
    runDijkstra<kSettle, true>(grid, pad, source, config, settle, remaining);
  }
}

}  // namespace

std::vector<double> distanceField(const GridView& grid, Cell source, const PathConfig& config,
                                  MaskView blocked) {
  config.validate();
  grid.requireInside(source, "source");
  const detail::PaddedPassability pad(grid, config.traversal, blocked);
  dijkstra<false>(grid, pad, source, config, nullptr, 0);
  const std::vector<double>& dist = scratch.dist;
  std::vector<double> out(grid.size());
  for (int y = 0; y < grid.height(); ++y) {
    std::copy_n(dist.begin() + static_cast<std::ptrdiff_t>(pad.padded(0, y)), grid.width(),
                out.begin() + static_cast<std::ptrdiff_t>(grid.index(0, y)));
  }
  return out;
}

std::vector<double> distancesTo(const GridView& grid, Cell source, const std::vector<Cell>& targets,
                                const PathConfig& config, MaskView blocked) {
  config.validate();
  grid.requireInside(source, "source");
  for (const Cell& c : targets) grid.requireInside(c, "targets");
  const detail::PaddedPassability pad(grid, config.traversal, blocked);
  std::vector<std::uint8_t> settle(pad.size(), 0);
  std::size_t remaining = 0;
  for (const Cell& c : targets) {
    std::uint8_t& mark = settle[pad.padded(c.x, c.y)];
    remaining += mark == 0;
    mark = 1;
  }
  std::vector<double> out(targets.size(), std::numeric_limits<double>::infinity());
  if (remaining == 0) return out;
  dijkstra<true>(grid, pad, source, config, settle.data(), remaining);
  const std::vector<double>& dist = scratch.dist;
  for (std::size_t k = 0; k < targets.size(); ++k) out[k] = dist[pad.padded(targets[k].x, targets[k].y)];
  resetDist();
  return out;
}

/// Which of the kReducedCosts FIFOs a move belongs to. With h = (max - min) + sqrt2 * min
/// in cells (max/min of |dx|, |dy| to the goal), every move's reduced cost c + h' - h is
/// a + b*sqrt2 for one of six integer pairs (a, b), so A* runs as Dijkstra on reduced
/// costs with one FIFO per pair: each FIFO is sorted by f, as in distanceField().
inline int reducedCostClass(int ax, int ay, int bx, int by, bool diagonal) {
  const int a_here = std::max(ax, ay) - std::min(ax, ay);
  const int b_here = std::min(ax, ay);
  const int a_next = std::max(bx, by) - std::min(bx, by);
  const int b_next = std::min(bx, by);
  const int ra = (diagonal ? 0 : 1) + a_next - a_here;
  const int rb = (diagonal ? 1 : 0) + b_next - b_here;
  // (0,0) (2,-1) (-2,2) (0,1) (2,0) (0,2): indices 0..5
  if (ra == 0) return rb == 0 ? 0 : (rb == 1 ? 3 : 5);
  if (ra == 2) return rb == -1 ? 1 : 4;
  return 2;
}

GridPath astar(const GridView& grid, Cell start, Cell goal, const PathConfig& config,
               MaskView blocked) {
  config.validate();
  grid.requireInside(start, "start");
  grid.requireInside(goal, "goal");
  if (config.unknown_cost != 1.0) throw CoreError("unknown_cost: astar() takes only 1");
  GridPath result;
  if (start == goal) {
    result.cells.push_back(start);
    result.length = 0.0;
    return result;
  }
  if (!passable(grid, grid.index(goal), config.traversal, blocked)) return result;

  const detail::PaddedPassability pad(grid, config.traversal, blocked);
  const std::uint8_t* pass = pad.data();
  const int w = pad.width();
  const double inf = std::numeric_limits<double>::infinity();
  const double res = grid.resolution();
  const double straight = res;
  const double diagonal = res * kSqrt2;
  const int s = static_cast<int>(pad.padded(start.x, start.y));
  const int g = static_cast<int>(pad.padded(goal.x, goal.y));
  const int gx = g % w;
  const int gy = g / w;
  auto heuristic = [&](int ax, int ay) {
    const int lo = std::min(ax, ay);
    return ((std::max(ax, ay) - lo) + lo * kSqrt2) * res;
  };

  Scratch& sc = scratch;  // one thread-local lookup, not one per access
  Buffer<OpenEntry>* queues = sc.open;
  std::size_t heads[kReducedCosts] = {};
  for (int k = 0; k < kReducedCosts; ++k) queues[k].clear();
  std::vector<double>& cost = sc.dist;
  sc.dist_clean = false;
  std::vector<int>& parent = sc.parent;
  std::vector<std::uint8_t>& closed = sc.closed;
  cost.assign(pad.size(), inf);
  parent.assign(pad.size(), -1);
  closed.assign(pad.size(), 0);
  cost[s] = 0.0;
  queues[0].push({heuristic(std::abs(s % w - gx), std::abs(s / w - gy)), s});
  while (true) {
    // The smallest front among the sorted FIFOs is the global minimum of f.
    int best = -1;
    double best_f = inf;
    for (int k = 0; k < kReducedCosts; ++k) {
      if (heads[k] < queues[k].size() && queues[k][heads[k]].f < best_f) {
        best_f = queues[k][heads[k]].f;
        best = k;
      }
    }
    if (best < 0) break;
    const int i = queues[best][heads[best]++].i;
    if (closed[i]) continue;
    closed[i] = 1;
    if (i == g) break;
    const int x = i % w;
    const int y = i / w;
    const int ax = std::abs(x - gx);
    const int ay = std::abs(y - gy);
    const double ci = cost[i];
    forEachMove(pass, w, i, [&](int n, int dx, int dy) {
      if (closed[n]) return;
      const bool diag = dx != 0 && dy != 0;
      const double nc = ci + (diag ? diagonal : straight);
      if (nc < cost[n]) {
        cost[n] = nc;
        parent[n] = i;
        const int bx = std::abs(x + dx - gx);
        const int by = std::abs(y + dy - gy);
        queues[reducedCostClass(ax, ay, bx, by, diag)].push({nc + heuristic(bx, by), n});
      }
    });
  }
  if (!closed[g]) return result;
  for (int i = g; i != -1; i = parent[i]) result.cells.push_back({i % w - 1, i / w - 1});
  std::reverse(result.cells.begin(), result.cells.end());
  result.length = cost[g];
  return result;
}

}  // namespace bodyguards
