// Shared by the binding sources of bodyguards._core: numpy arguments borrowed and checked,
// C++ results adopted by numpy arrays without copies.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <utility>
#include <vector>

#include "bodyguards/core/grid.hpp"
#include "bodyguards/core/risk.hpp"

namespace bodyguards::bindings {

namespace py = pybind11;

/// A grid view that keeps its numpy array alive.
struct PyGrid {
  py::array array;
  GridView view;
};

/// @brief The argument @p obj as a numpy array (CoreError naming @p name otherwise).
py::array checkedArray(const py::handle& obj, const char* name);

/// @brief Borrows an int8 (rows, columns) C-contiguous array as a grid.
PyGrid makeGrid(const py::handle& data, double resolution, double origin_x, double origin_y,
                int occupied_threshold);

/// @brief Borrows an optional (rows, columns) bool/uint8 mask matching @p grid.
MaskView maskArg(const PyGrid& grid, const py::object& obj, const char* name);

/// Moves a C++ vector into a numpy array that owns it (no copy).
template <typename T>
py::array adopt(std::vector<T>&& v, std::vector<py::ssize_t> shape, py::dtype dtype) {
  auto* heap = new std::vector<T>(std::move(v));
  py::capsule owner(heap, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  std::vector<py::ssize_t> strides(shape.size());
  py::ssize_t step = static_cast<py::ssize_t>(sizeof(T));
  for (std::size_t k = shape.size(); k-- > 0;) {
    strides[k] = step;
    step *= shape[k];
  }
  return py::array(dtype, std::move(shape), std::move(strides), heap->data(), owner);
}

/// @brief A mask of @p g's shape as a numpy bool array that owns it.
py::array adoptMask(Mask&& m, const GridView& g);

/// @brief Cells as an (N, 2) int32 array of [x, y].
py::array cellsArray(const std::vector<Cell>& cells);

/// @brief World points as an (N, 2) float64 array of [x, y] [m].
py::array pointsArray(const std::vector<Point2>& points);

/// @brief Reads an (N, 2) array of [x, y] world points [m], as float64.
std::vector<Point2> pointsArg(const py::handle& obj, const char* name);

/// @brief Reads an (N, 2) integer array of [x, y] cells.
std::vector<Cell> cellsArg(const py::handle& obj, const char* name);

/// @brief Adversaries from an (N, 2) array of cells and N risk ranges [m].
std::vector<AdversaryCell> adversariesArg(const py::handle& cells_obj, const py::handle& ranges_obj);

/// @brief Defines the risk functions (line of sight, D_h, Z_h, UpdateSafe, safe map) on @p m.
void bindRisk(py::module_& m);

}  // namespace bodyguards::bindings
