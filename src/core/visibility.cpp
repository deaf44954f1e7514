#include "bodyguards/core/visibility.hpp"

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <utility>

namespace bodyguards {

namespace {

/// Offsets of every cell of a disc and, per offset, the cells its sight line crosses
/// strictly between the centre and the offset. Built once per radius and grid width, and
/// shared: the crossed cells are kept as offsets of the flat cell index in a grid of that width.
struct DiscTemplate {
  std::vector<int> dx;
  std::vector<int> dy;
  // Rows of the disc: offsets of row dy are k = row_first[dy + r] + (dx + row_half[dy + r]),
  // dx from -row_half to +row_half (offsets are built row by row, dx increasing).
  int r = 0;
  std::vector<int> row_first;
  std::vector<int> row_half;
  std::vector<int> ray_begin;  // the line of offset k is ray_off[ray_begin[k] .. ray_begin[k+1])
  std::vector<std::ptrdiff_t> ray_off;
  // Exact corner crossings of offset k: cell pairs corner_off/corner_off2[corner_begin[k] ..
  // corner_begin[k+1])
  std::vector<int> corner_begin;
  std::vector<std::ptrdiff_t> corner_off;
  std::vector<std::ptrdiff_t> corner_off2;
};

/// Cells crossed by the segment between the centres of (0,0) and (dx,dy), exclusive of both,
/// appended to @p t's line as flat-index offsets (@p flat maps an (x, y) offset to one).
/// Exact grid traversal in integer arithmetic. An exact corner crossing steps diagonally and
/// records the two cells beside the corner in @p t's corner arrays: sight passes a corner
/// unless both are occupied (a solid diagonal wall drawn as a staircase).
template <typename Flat>
void traceRay(int dx, int dy, Flat flat, DiscTemplate& t) {
  const int ax = std::abs(dx);
  const int ay = std::abs(dy);
  const int sx = dx > 0 ? 1 : -1;
  const int sy = dy > 0 ? 1 : -1;
  int x = 0;
  int y = 0;
  int kx = 1;
  int ky = 1;
  while (x != dx || y != dy) {
    // The k-th vertical cell edge is crossed at t = (2k - 1) / (2 ax); compare the two.
    const long long tx = static_cast<long long>(2 * kx - 1) * ay;
    const long long ty = static_cast<long long>(2 * ky - 1) * ax;
    const bool step_x = kx <= ax && (ky > ay || tx <= ty);
    const bool step_y = ky <= ay && (kx > ax || ty <= tx);
    if (step_x && step_y) {
      t.corner_off.push_back(flat(x + sx, y));
      t.corner_off2.push_back(flat(x, y + sy));
    }
    if (step_x) {
      x += sx;
      ++kx;
    }
    if (step_y) {
      y += sy;
      ++ky;
    }
    if (x != dx || y != dy) t.ray_off.push_back(flat(x, y));
  }
}

std::shared_ptr<const DiscTemplate> buildTemplate(double radius_cells, int width) {
  auto t = std::make_shared<DiscTemplate>();
  const int r = static_cast<int>(std::floor(radius_cells));
  const double r2 = radius_cells * radius_cells;
  const auto flat = [width](int x, int y) { return static_cast<std::ptrdiff_t>(y) * width + x; };
  t->r = r;
  for (int dy = -r; dy <= r; ++dy) {
    t->row_first.push_back(static_cast<int>(t->dx.size()));
    for (int dx = -r; dx <= r; ++dx) {
      if (static_cast<double>(dx) * dx + static_cast<double>(dy) * dy > r2) continue;
      t->dx.push_back(dx);
      t->dy.push_back(dy);
      t->ray_begin.push_back(static_cast<int>(t->ray_off.size()));
      t->corner_begin.push_back(static_cast<int>(t->corner_off.size()));
      traceRay(dx, dy, flat, *t);
    }
  }
  t->ray_begin.push_back(static_cast<int>(t->ray_off.size()));
  t->corner_begin.push_back(static_cast<int>(t->corner_off.size()));
  for (int row = 0; row <= 2 * r; ++row) {
    const int end = row < 2 * r ? t->row_first[row + 1] : static_cast<int>(t->dx.size());
    t->row_half.push_back((end - t->row_first[row] - 1) / 2);  // dx = -half .. half
  }
  return t;
}

/// The template of @p radius_cells (positive and finite) for grids @p width cells wide, built
/// once per radius and width and shared.
/// Keyed by the exact radius: a template depends on every bit of it (its floor, and r^2
/// against each offset), so radii rounded to one key would all get whichever template was
/// built first. 6.0 cells asked as 0.3 m at 0.05 m is 5.999999999999999 cells, a disc
/// without the four cells at 6: keyed as 6 cells, it stood for 3 m at 0.5 m in later calls.
std::shared_ptr<const DiscTemplate> discTemplate(double radius_cells, int width) {
  static std::mutex mutex;
  static std::map<std::pair<double, int>, std::shared_ptr<const DiscTemplate>> cache;
  std::lock_guard<std::mutex> lock(mutex);
  const auto key = std::make_pair(radius_cells, width);
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  if (cache.size() >= 32) cache.clear();  // bounded: radii and widths come from a few configs
  auto t = buildTemplate(radius_cells, width);
  cache.emplace(key, t);
  return t;
}

constexpr double kMaxRadiusCells = 4096.0;

double radiusInCells(const GridView& grid, double radius, const char* what) {
  if (!(radius > 0.0) || !std::isfinite(radius)) {
    throw CoreError(std::string(what) + ": must be a positive finite distance [m]");
  }
  const double cells = radius / grid.resolution();
  if (cells > kMaxRadiusCells) {
    throw CoreError(std::string(what) + ": " + std::to_string(radius) + " m is over " +
                    std::to_string(static_cast<int>(kMaxRadiusCells)) + " cells");
  }
  return cells;
}

/// True when offset @p k of @p t is in sight of @p center: no occupied cell on its sight
/// line, and no corner it passes between two occupied cells.
inline bool inSight(const GridView& grid, const DiscTemplate& t, std::size_t k, Cell center) {
  // Intermediate cells lie between two in-grid cells, hence inside the grid.
  const std::int8_t* at = grid.data() + grid.index(center);
  const int occ = grid.occupiedThreshold();
  for (int r = t.ray_begin[k]; r < t.ray_begin[k + 1]; ++r) {
    if (at[t.ray_off[r]] >= occ) return false;
  }
  for (int c = t.corner_begin[k]; c < t.corner_begin[k + 1]; ++c) {
    if (at[t.corner_off[c]] >= occ && at[t.corner_off2[c]] >= occ) return false;
  }
  return true;
}

}  // namespace

void LosConfig::validate() const {
  if (!(radius > 0.0) || !std::isfinite(radius)) {
    throw CoreError("radius: must be a positive finite distance [m]");
  }
}

void ScanConfig::validate() const {
  if (!(max_range > 0.0) || !std::isfinite(max_range)) {
    throw CoreError("max_range: must be a positive finite distance [m]");
  }
}

void addLosDisc(const GridView& grid, Cell center, double radius, Mask& out,
                MaskView restrict_to) {
  grid.requireInside(center, "center");
  if (out.size() != grid.size()) throw CoreError("out: mask size differs from the grid");
  const auto t = discTemplate(radiusInCells(grid, radius, "radius"), grid.width());
  const std::size_t n = t->dx.size();
  for (std::size_t k = 0; k < n; ++k) {
    const int x = center.x + t->dx[k];
    const int y = center.y + t->dy[k];
    if (!grid.contains(x, y)) continue;
    const std::size_t target = grid.index(x, y);
    if (out[target]) continue;
    if (!restrict_to.empty() && !restrict_to[target]) continue;
    if (inSight(grid, *t, k, center)) out[target] = 1;
  }
}

void addLosDiscs(const GridView& grid, const std::vector<Cell>& centers, double radius, Mask& out,
                 MaskView restrict_to) {
  if (out.size() != grid.size()) throw CoreError("out: mask size differs from the grid");
  for (const Cell& c : centers) grid.requireInside(c, "center");
  const auto t = discTemplate(radiusInCells(grid, radius, "radius"), grid.width());
  // Cells still to be decided: in restrict_to and not yet in out. A cell out of sight of one
  // centre stays a candidate for the next.
  std::vector<std::uint8_t> open(grid.size());
  for (std::size_t i = 0; i < open.size(); ++i) open[i] = ((restrict_to.empty() || restrict_to[i]) && !out[i]) ? 1 : 0;
  const int w = grid.width();
  for (const Cell& center : centers) {
    for (int row = 0; row <= 2 * t->r; ++row) {
      const int y = center.y + row - t->r;
      if (y < 0 || y >= grid.height()) continue;
      const int half = t->row_half[row];
      const int x_lo = std::max(0, center.x - half);
      const int x_hi = std::min(w - 1, center.x + half);
      const std::uint8_t* line = open.data() + static_cast<std::size_t>(y) * w;
      for (int x = x_lo; x <= x_hi; ++x) {
        if (x + 8 <= x_hi + 1) {
          std::uint64_t chunk;
          std::memcpy(&chunk, line + x, sizeof chunk);
          if (chunk == 0) {
            x += 7;
            continue;
          }
        }
        if (!line[x]) continue;
        const std::size_t k = static_cast<std::size_t>(t->row_first[row] + (x - center.x) + half);
        if (inSight(grid, *t, k, center)) {
          const std::size_t i = static_cast<std::size_t>(y) * w + x;
          out[i] = 1;
          open[i] = 0;
        }
      }
    }
  }
}

std::size_t countVisibleUnknown(const GridView& grid, Cell center, double range) {
  grid.requireInside(center, "center");
  const auto t = discTemplate(radiusInCells(grid, range, "range"), grid.width());
  const std::int8_t* data = grid.data();
  std::size_t count = 0;
  for (std::size_t k = 0; k < t->dx.size(); ++k) {
    const int x = center.x + t->dx[k];
    const int y = center.y + t->dy[k];
    if (!grid.contains(x, y) || data[grid.index(x, y)] >= 0) continue;
    count += inSight(grid, *t, k, center) ? 1 : 0;
  }
  return count;
}

Mask losDisc(const GridView& grid, Cell center, const LosConfig& config) {
  config.validate();
  Mask out(grid.size(), 0);
  addLosDisc(grid, center, config.radius, out);
  return out;
}

Mask reveal(const GridView& grid, Cell center, double range) {
  Mask out(grid.size(), 0);
  addLosDisc(grid, center, range, out);
  // Wall faces: an occupied cell in range next to a free cell in sight is seen too. The ray to
  // its centre may cross its neighbours (a long wall at a grazing angle), yet a beam reaching the
  // free cell beside it sees the face between them; cells behind the wall stay unseen.
  const auto t = discTemplate(radiusInCells(grid, range, "range"), grid.width());
  const std::int8_t* data = grid.data();
  const int occ = grid.occupiedThreshold();
  const auto seenFree = [&](int x, int y) {
    if (!grid.contains(x, y)) return false;
    const std::size_t i = grid.index(x, y);
    return out[i] == 1 && data[i] < occ;
  };
  // Marking a face at once is safe: faces are occupied, and only free cells make a face.
  for (std::size_t k = 0; k < t->dx.size(); ++k) {
    const int x = center.x + t->dx[k];
    const int y = center.y + t->dy[k];
    if (!grid.contains(x, y)) continue;
    const std::size_t i = grid.index(x, y);
    if (out[i] || data[i] < occ) continue;
    if (seenFree(x + 1, y) || seenFree(x - 1, y) || seenFree(x, y + 1) || seenFree(x, y - 1)) out[i] = 1;
  }
  return out;
}

std::vector<double> scan(const GridView& grid, double x, double y,
                         const std::vector<double>& angles, const ScanConfig& config) {
  config.validate();
  if (!std::isfinite(x) || !std::isfinite(y)) throw CoreError("pose: must be finite [m]");
  const double res = grid.resolution();
  // Continuous position in cell units.
  const double px = (x - grid.originX()) / res;
  const double py = (y - grid.originY()) / res;
  const Cell start{static_cast<int>(std::floor(px)), static_cast<int>(std::floor(py))};
  grid.requireInside(start, "pose");
  const double max_cells = config.max_range / res;
  std::vector<double> ranges(angles.size(), config.max_range);
  for (std::size_t b = 0; b < angles.size(); ++b) {
    const double a = angles[b];
    if (!std::isfinite(a)) throw CoreError("angles: beam " + std::to_string(b) + " is not finite");
    const double vx = std::cos(a);
    const double vy = std::sin(a);
    int cx = start.x;
    int cy = start.y;
    if (grid.isOccupied(grid.index(cx, cy))) {
      ranges[b] = 0.0;
      continue;
    }
    // Amanatides-Woo traversal: distance along the beam to the next vertical/horizontal edge.
    const int step_x = vx > 0 ? 1 : -1;
    const int step_y = vy > 0 ? 1 : -1;
    const double inf = std::numeric_limits<double>::infinity();
    const double dtx = vx != 0.0 ? std::abs(1.0 / vx) : inf;
    const double dty = vy != 0.0 ? std::abs(1.0 / vy) : inf;
    double tx = vx > 0 ? (cx + 1 - px) * dtx : (vx < 0 ? (px - cx) * dtx : inf);
    double ty = vy > 0 ? (cy + 1 - py) * dty : (vy < 0 ? (py - cy) * dty : inf);
    while (true) {
      double t;
      if (tx < ty) {
        t = tx;
        tx += dtx;
        cx += step_x;
      } else {
        t = ty;
        ty += dty;
        cy += step_y;
      }
      if (t > max_cells || !grid.contains(cx, cy)) break;
      if (grid.isOccupied(grid.index(cx, cy))) {
        ranges[b] = t * res;
        break;
      }
    }
  }
  return ranges;
}

}  // namespace bodyguards
