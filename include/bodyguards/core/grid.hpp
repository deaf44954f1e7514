#pragma once
/// @file grid.hpp
/// @brief Non-owning occupancy-grid view with nav_msgs/OccupancyGrid semantics.

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace bodyguards {

/// @brief Error raised for invalid arguments to any core algorithm.
class CoreError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// @brief Value of an unknown cell, as in nav_msgs/OccupancyGrid.
constexpr std::int8_t kUnknown = -1;
/// @brief Value of a certainly occupied cell.
constexpr std::int8_t kOccupied = 100;
/// @brief Value of a certainly free cell.
constexpr std::int8_t kFree = 0;

/// @brief What a cell is, after thresholding its occupancy.
enum class CellState : std::uint8_t { Free, Occupied, Unknown };

/// @brief An integer cell coordinate: column @c x, row @c y (row 0 at the map origin).
struct Cell {
  int x = 0;  ///< column [cells]
  int y = 0;  ///< row [cells]
  bool operator==(const Cell& o) const { return x == o.x && y == o.y; }
  bool operator!=(const Cell& o) const { return !(*this == o); }
};

/// @brief A point in the world frame [m].
struct Point2 {
  double x = 0.0;  ///< [m]
  double y = 0.0;  ///< [m]
};

/// @brief A read-only view of a row-major int8 occupancy grid (no copy, no ownership).
///
/// Values: -1 unknown, 0..100 occupancy probability [%]. A known value at or above
/// @c occupied_threshold is occupied, below it free.
class GridView {
 public:
  /// @param data row-major cells, @p width * @p height of them, outliving the view
  /// @param width columns [cells], > 0
  /// @param height rows [cells], > 0
  /// @param resolution cell edge [m/cell], > 0
  /// @param origin_x world x of the lower-left corner of cell (0,0) [m]
  /// @param origin_y world y of the lower-left corner of cell (0,0) [m]
  /// @param occupied_threshold occupancy [0..100] from which a known cell is occupied
  GridView(const std::int8_t* data, int width, int height, double resolution = 1.0,
           double origin_x = 0.0, double origin_y = 0.0, int occupied_threshold = 50);

  int width() const { return width_; }
  int height() const { return height_; }
  std::size_t size() const { return static_cast<std::size_t>(width_) * height_; }
  double resolution() const { return resolution_; }
  double originX() const { return origin_x_; }
  double originY() const { return origin_y_; }
  int occupiedThreshold() const { return occupied_threshold_; }
  const std::int8_t* data() const { return data_; }

  bool contains(int x, int y) const { return x >= 0 && y >= 0 && x < width_ && y < height_; }
  bool contains(const Cell& c) const { return contains(c.x, c.y); }
  std::size_t index(int x, int y) const { return static_cast<std::size_t>(y) * width_ + x; }
  std::size_t index(const Cell& c) const { return index(c.x, c.y); }
  Cell cell(std::size_t index) const {
    return {static_cast<int>(index % width_), static_cast<int>(index / width_)};
  }
  /// @brief World coordinates of the centre of cell @p c [m].
  Point2 center(const Cell& c) const {
    return {origin_x_ + (c.x + 0.5) * resolution_, origin_y_ + (c.y + 0.5) * resolution_};
  }
  /// @brief The cell containing world point @p p (may lie outside the grid).
  Cell cellAt(const Point2& p) const;
  /// @brief True for cells on the outermost row or column (the workspace boundary).
  bool onBorder(int x, int y) const {
    return x == 0 || y == 0 || x == width_ - 1 || y == height_ - 1;
  }

  CellState state(std::size_t i) const {
    const std::int8_t v = data_[i];
    if (v < 0) return CellState::Unknown;
    return v >= occupied_threshold_ ? CellState::Occupied : CellState::Free;
  }
  bool isFree(std::size_t i) const { return state(i) == CellState::Free; }
  bool isOccupied(std::size_t i) const { return state(i) == CellState::Occupied; }
  bool isUnknown(std::size_t i) const { return data_[i] < 0; }

  /// @brief Throws CoreError naming @p what unless @p c lies in the grid.
  void requireInside(const Cell& c, const std::string& what) const;

 private:
  const std::int8_t* data_;
  int width_;
  int height_;
  double resolution_;
  double origin_x_;
  double origin_y_;
  int occupied_threshold_;
};

/// @brief An optional per-cell mask (non-zero = set), same shape as a grid, or empty.
struct MaskView {
  const std::uint8_t* data = nullptr;  ///< row-major, grid.size() entries, or nullptr
  bool empty() const { return data == nullptr; }
  bool operator[](std::size_t i) const { return data != nullptr && data[i] != 0; }
};

/// @brief An owning mask: one byte per cell, 1 = set.
using Mask = std::vector<std::uint8_t>;

}  // namespace bodyguards
