// Argument checks and result adoption shared by the binding sources (py_arrays.hpp).

#include "py_arrays.hpp"

#include <string>

namespace bodyguards::bindings {

py::array checkedArray(const py::handle& obj, const char* name) {
  if (!py::isinstance<py::array>(obj)) {
    throw CoreError(std::string(name) + ": expected a numpy array, got " +
                    std::string(py::str(obj.get_type().attr("__name__"))));
  }
  return py::reinterpret_borrow<py::array>(obj);
}

void requireLayout(const py::array& a, const char* name) {
  if (a.ndim() != 2) {
    throw CoreError(std::string(name) + ": expected a 2-D array (rows, columns), got " +
                    std::to_string(a.ndim()) + "-D");
  }
  if (!(a.flags() & py::array::c_style)) {
    throw CoreError(std::string(name) + ": expected a C-contiguous array (use numpy.ascontiguousarray)");
  }
}

PyGrid makeGrid(const py::handle& data, double resolution, double origin_x, double origin_y,
                int occupied_threshold) {
  py::array a = checkedArray(data, "data");
  // equal(), not is(): an unpickled array's dtype equals int8 without being numpy's instance.
  if (!a.dtype().equal(py::dtype::of<std::int8_t>())) {
    throw CoreError("data: expected dtype int8 (nav_msgs/OccupancyGrid), got " +
                    std::string(py::str(a.dtype())));
  }
  requireLayout(a, "data");
  if (a.shape(0) == 0 || a.shape(1) == 0) throw CoreError("data: the grid is empty");
  const auto* ptr = static_cast<const std::int8_t*>(a.data());
  GridView view(ptr, static_cast<int>(a.shape(1)), static_cast<int>(a.shape(0)), resolution,
                origin_x, origin_y, occupied_threshold);
  return PyGrid{std::move(a), view};
}

MaskView maskArg(const PyGrid& grid, const py::object& obj, const char* name) {
  if (obj.is_none()) return {};
  py::array a = checkedArray(obj, name);
  const bool ok_dtype = a.dtype().equal(py::dtype::of<bool>()) || a.dtype().equal(py::dtype::of<std::uint8_t>());
  if (!ok_dtype) {
    throw CoreError(std::string(name) + ": expected dtype bool or uint8, got " +
                    std::string(py::str(a.dtype())));
  }
  requireLayout(a, name);
  if (a.shape(0) != grid.view.height() || a.shape(1) != grid.view.width()) {
    throw CoreError(std::string(name) + ": shape (" + std::to_string(a.shape(0)) + ", " +
                    std::to_string(a.shape(1)) + ") differs from the grid's (" +
                    std::to_string(grid.view.height()) + ", " + std::to_string(grid.view.width()) + ")");
  }
  return MaskView{static_cast<const std::uint8_t*>(a.data())};
}

py::array adoptMask(Mask&& m, const GridView& g) {
  return adopt(std::move(m), {g.height(), g.width()}, py::dtype::of<bool>());
}

py::array cellsArray(const std::vector<Cell>& cells) {
  std::vector<std::int32_t> flat;
  flat.reserve(cells.size() * 2);
  for (const Cell& c : cells) {
    flat.push_back(c.x);
    flat.push_back(c.y);
  }
  return adopt(std::move(flat), {static_cast<py::ssize_t>(cells.size()), 2},
               py::dtype::of<std::int32_t>());
}

py::array pointsArray(const std::vector<Point2>& points) {
  std::vector<double> flat;
  flat.reserve(points.size() * 2);
  for (const Point2& q : points) {
    flat.push_back(q.x);
    flat.push_back(q.y);
  }
  return adopt(std::move(flat), {static_cast<py::ssize_t>(points.size()), 2}, py::dtype::of<double>());
}

std::vector<Point2> pointsArg(const py::handle& obj, const char* name) {
  py::array a = checkedArray(obj, name);
  auto arr = a.cast<py::array_t<double, py::array::c_style | py::array::forcecast>>();
  if (arr.ndim() != 2 || arr.shape(1) != 2) {
    throw CoreError(std::string(name) + ": expected shape (N, 2) of [x, y] points [m]");
  }
  std::vector<Point2> points;
  points.reserve(static_cast<std::size_t>(arr.shape(0)));
  for (py::ssize_t i = 0; i < arr.shape(0); ++i) points.push_back({arr.at(i, 0), arr.at(i, 1)});
  return points;
}

std::vector<Cell> cellsArg(const py::handle& obj, const char* name) {
  py::array a = checkedArray(obj, name);
  if (a.dtype().kind() != 'i' && a.dtype().kind() != 'u') {
    throw CoreError(std::string(name) + ": expected an integer array of [x, y] cells, got " +
                    std::string(py::str(a.dtype())));
  }
  if (a.ndim() != 2 || a.shape(1) != 2) {
    throw CoreError(std::string(name) + ": expected shape (N, 2) of [x, y] cells");
  }
  auto c = a.cast<py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>>();
  auto r = c.unchecked<2>();
  std::vector<Cell> cells;
  cells.reserve(static_cast<std::size_t>(r.shape(0)));
  for (py::ssize_t i = 0; i < r.shape(0); ++i) {
    cells.push_back({static_cast<int>(r(i, 0)), static_cast<int>(r(i, 1))});
  }
  return cells;
}

std::vector<AdversaryCell> adversariesArg(const py::handle& cells_obj, const py::handle& ranges_obj) {
  const std::vector<Cell> cells = cellsArg(cells_obj, "adversary_cells");
  py::array r = checkedArray(ranges_obj, "risk_ranges");
  auto ranges = r.cast<py::array_t<double, py::array::c_style | py::array::forcecast>>();
  if (ranges.ndim() != 1 || static_cast<std::size_t>(ranges.shape(0)) != cells.size()) {
    throw CoreError("risk_ranges: expected one range [m] per adversary cell");
  }
  std::vector<AdversaryCell> out;
  for (std::size_t k = 0; k < cells.size(); ++k) out.push_back({cells[k], ranges.at(k)});
  return out;
}

}  // namespace bodyguards::bindings
