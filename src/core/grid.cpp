#include "bodyguards/core/grid.hpp"

#include <cmath>

namespace bodyguards {

GridView::GridView(const std::int8_t* data, int width, int height, double resolution,
                   double origin_x, double origin_y, int occupied_threshold)
    : data_(data),
      width_(width),
      height_(height),
      resolution_(resolution),
      origin_x_(origin_x),
      origin_y_(origin_y),
      occupied_threshold_(occupied_threshold) {
  if (data == nullptr) throw CoreError("grid: data is null");
  if (width <= 0 || height <= 0) {
    throw CoreError("grid: width and height must be positive, got " + std::to_string(width) +
                    "x" + std::to_string(height));
  }
  if (!(resolution > 0.0) || !std::isfinite(resolution)) {
    throw CoreError("resolution: must be a positive finite number [m/cell]");
  }
  if (!std::isfinite(origin_x) || !std::isfinite(origin_y)) {
    throw CoreError("origin: must be finite [m]");
  }
  if (occupied_threshold < 1 || occupied_threshold > 100) {
    throw CoreError("occupied_threshold: must lie in 1..100, got " +
                    std::to_string(occupied_threshold));
  }
}

Cell GridView::cellAt(const Point2& p) const {
  return {static_cast<int>(std::floor((p.x - origin_x_) / resolution_)),
          static_cast<int>(std::floor((p.y - origin_y_) / resolution_))};
}

void GridView::requireInside(const Cell& c, const std::string& what) const {
  if (!contains(c)) {
    throw CoreError(what + ": cell (" + std::to_string(c.x) + ", " + std::to_string(c.y) +
                    ") is outside the " + std::to_string(width_) + "x" +
                    std::to_string(height_) + " grid");
  }
}

}  // namespace bodyguards
