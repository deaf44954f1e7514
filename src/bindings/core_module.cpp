// pybind11 module bodyguards._core: the C++ grid core over numpy arrays, without copies.
//
// Grids and masks are borrowed from numpy (checked for dtype, shape and layout, never
// converted); results are handed back as numpy arrays that own the C++ buffers.
// CoreError derives from std::invalid_argument, which pybind11 raises as ValueError.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "bodyguards/core/distance.hpp"
#include "bodyguards/core/frontiers.hpp"
#include "bodyguards/core/grid.hpp"
#include "bodyguards/core/holes.hpp"
#include "bodyguards/core/risk.hpp"
#include "bodyguards/core/simplify.hpp"
#include "bodyguards/core/visibility.hpp"

namespace py = pybind11;
using namespace bodyguards;

namespace {

/// A grid view that keeps its numpy array alive.
struct PyGrid {
  py::array array;
  GridView view;
};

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
  if (!a.dtype().is(py::dtype::of<std::int8_t>())) {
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

/// Borrows an optional (rows, columns) bool/uint8 mask matching @p grid.
MaskView maskArg(const PyGrid& grid, const py::object& obj, const char* name) {
  if (obj.is_none()) return {};
  py::array a = checkedArray(obj, name);
  const bool ok_dtype = a.dtype().is(py::dtype::of<bool>()) || a.dtype().is(py::dtype::of<std::uint8_t>());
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

/// Reads an (N, 2) integer array of [x, y] cells.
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

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "BodyGuards C++ grid core (frontiers, distance fields, A*, line of sight, risk).";

  py::enum_<Traversal>(m, "Traversal")
      .value("KNOWN_FREE", Traversal::KnownFree)
      .value("UNKNOWN_FREE", Traversal::UnknownFree);

  py::class_<PyGrid>(m, "Grid")
      .def(py::init(&makeGrid), py::arg("data"), py::arg("resolution") = 1.0,
           py::arg("origin_x") = 0.0, py::arg("origin_y") = 0.0,
           py::arg("occupied_threshold") = 50)
      .def_property_readonly("data", [](const PyGrid& g) { return g.array; })
      .def_property_readonly("width", [](const PyGrid& g) { return g.view.width(); })
      .def_property_readonly("height", [](const PyGrid& g) { return g.view.height(); })
      .def_property_readonly("resolution", [](const PyGrid& g) { return g.view.resolution(); })
      .def_property_readonly("origin_x", [](const PyGrid& g) { return g.view.originX(); })
      .def_property_readonly("origin_y", [](const PyGrid& g) { return g.view.originY(); })
      .def_property_readonly("occupied_threshold",
                             [](const PyGrid& g) { return g.view.occupiedThreshold(); });

  m.def("frontier_mask", [](const PyGrid& g, bool ignore_border) {
    Mask mask;
    {
      py::gil_scoped_release release;
      mask = frontierMask(g.view, ignore_border);
    }
    return adoptMask(std::move(mask), g.view);
  }, py::arg("grid"), py::arg("ignore_border") = false);

  m.def("find_frontiers", [](const PyGrid& g, int min_cluster_size, bool ignore_border) {
    FrontierConfig cfg;
    cfg.min_cluster_size = min_cluster_size;
    cfg.ignore_border = ignore_border;
    std::vector<FrontierCluster> fs;
    {
      py::gil_scoped_release release;
      fs = findFrontiers(g.view, cfg);
    }
    py::list out;
    for (FrontierCluster& f : fs) {
      const auto n = static_cast<py::ssize_t>(f.cells.size());
      std::vector<std::int32_t> cells(f.cells.begin(), f.cells.end());
      out.append(py::make_tuple(adopt(std::move(cells), {n}, py::dtype::of<std::int32_t>()),
                                f.centroid_x, f.centroid_y, f.representative.x,
                                f.representative.y));
    }
    return out;
  }, py::arg("grid"), py::arg("min_cluster_size") = 1, py::arg("ignore_border") = false,
     "List of (cell_indices, centroid_x, centroid_y, rep_x, rep_y) per cluster [cells].");

  m.def("distance_field", [](const PyGrid& g, int sx, int sy, Traversal t, double max_distance,
                             const py::object& blocked) {
    PathConfig cfg;
    cfg.traversal = t;
    cfg.max_distance = max_distance;
    const MaskView b = maskArg(g, blocked, "blocked");
    std::vector<double> d;
    {
      py::gil_scoped_release release;
      d = distanceField(g.view, {sx, sy}, cfg, b);
    }
    return adopt(std::move(d), {g.view.height(), g.view.width()}, py::dtype::of<double>());
  }, py::arg("grid"), py::arg("x"), py::arg("y"), py::arg("traversal") = Traversal::KnownFree,
     py::arg("max_distance") = std::numeric_limits<double>::infinity(),
     py::arg("blocked") = py::none());

  m.def("astar", [](const PyGrid& g, int sx, int sy, int gx, int gy, Traversal t,
                    const py::object& blocked) {
    PathConfig cfg;
    cfg.traversal = t;
    const MaskView b = maskArg(g, blocked, "blocked");
    GridPath p;
    {
      py::gil_scoped_release release;
      p = astar(g.view, {sx, sy}, {gx, gy}, cfg, b);
    }
    return py::make_tuple(cellsArray(p.cells), p.length);
  }, py::arg("grid"), py::arg("start_x"), py::arg("start_y"), py::arg("goal_x"),
     py::arg("goal_y"), py::arg("traversal") = Traversal::KnownFree,
     py::arg("blocked") = py::none(), "(cells (N, 2) [x, y], length [m]); length inf when unreachable.");

  m.def("los_disc", [](const PyGrid& g, int cx, int cy, double radius) {
    LosConfig cfg;
    cfg.radius = radius;
    Mask mask;
    {
      py::gil_scoped_release release;
      mask = losDisc(g.view, {cx, cy}, cfg);
    }
    return adoptMask(std::move(mask), g.view);
  }, py::arg("grid"), py::arg("x"), py::arg("y"), py::arg("radius"));

  m.def("reveal", [](const PyGrid& g, int cx, int cy, double range) {
    Mask mask;
    {
      py::gil_scoped_release release;
      mask = reveal(g.view, {cx, cy}, range);
    }
    return adoptMask(std::move(mask), g.view);
  }, py::arg("grid"), py::arg("x"), py::arg("y"), py::arg("range"));

  m.def("scan", [](const PyGrid& g, double x, double y, const py::handle& angles_obj,
                   double max_range) {
    py::array a = checkedArray(angles_obj, "angles");
    auto arr = a.cast<py::array_t<double, py::array::c_style | py::array::forcecast>>();
    if (arr.ndim() != 1) throw CoreError("angles: expected a 1-D array [rad]");
    std::vector<double> angles(arr.data(), arr.data() + arr.shape(0));
    ScanConfig cfg;
    cfg.max_range = max_range;
    std::vector<double> r;
    {
      py::gil_scoped_release release;
      r = scan(g.view, x, y, angles, cfg);
    }
    const auto n = static_cast<py::ssize_t>(r.size());
    return adopt(std::move(r), {n}, py::dtype::of<double>());
  }, py::arg("grid"), py::arg("x"), py::arg("y"), py::arg("angles"), py::arg("max_range"));

  m.def("risk_regions", [](const PyGrid& g, const py::handle& cells, const py::handle& ranges) {
    const std::vector<AdversaryCell> adv = adversariesArg(cells, ranges);
    Mask mask;
    {
      py::gil_scoped_release release;
      mask = riskRegions(g.view, adv);
    }
    return adoptMask(std::move(mask), g.view);
  }, py::arg("grid"), py::arg("adversary_cells"), py::arg("risk_ranges"));

  m.def("pocket_zones", [](const PyGrid& filled, const PyGrid& sight, double risk_range) {
    Mask mask;
    {
      py::gil_scoped_release release;
      mask = pocketZones(filled.view, sight.view, risk_range);
    }
    return adoptMask(std::move(mask), filled.view);
  }, py::arg("filled"), py::arg("sight"), py::arg("risk_range"));

  auto zoneConfig = [](double risk_range, double sample_step, bool ignore_border, int min_cluster_size) {
    RiskZoneConfig cfg;
    cfg.risk_range = risk_range;
    cfg.sample_step = sample_step;
    cfg.ignore_border = ignore_border;
    cfg.min_cluster_size = min_cluster_size;
    return cfg;
  };

  m.def("sample_boundary", [zoneConfig](const PyGrid& g, double risk_range, double sample_step,
                                        bool ignore_border, int min_cluster_size) {
    const RiskZoneConfig cfg = zoneConfig(risk_range, sample_step, ignore_border, min_cluster_size);
    std::vector<Cell> cells;
    {
      py::gil_scoped_release release;
      cells = sampleBoundary(g.view, cfg);
    }
    return cellsArray(cells);
  }, py::arg("grid"), py::arg("risk_range") = 3.0, py::arg("sample_step") = 0.4,
     py::arg("ignore_border") = true, py::arg("min_cluster_size") = 1);

  m.def("potential_risk_zones", [zoneConfig](const PyGrid& g, double risk_range,
                                             double sample_step, bool ignore_border,
                                             int min_cluster_size) {
    const RiskZoneConfig cfg = zoneConfig(risk_range, sample_step, ignore_border, min_cluster_size);
    Mask mask;
    {
      py::gil_scoped_release release;
      mask = potentialRiskZones(g.view, cfg);
    }
    return adoptMask(std::move(mask), g.view);
  }, py::arg("grid"), py::arg("risk_range") = 3.0, py::arg("sample_step") = 0.4,
     py::arg("ignore_border") = true, py::arg("min_cluster_size") = 1);

  m.def("update_safe", [](const PyGrid& g, const py::object& zones, const py::object& risk,
                          int unsafe_value) {
    UpdateSafeConfig cfg;
    if (unsafe_value < 0 || unsafe_value > 100) {
      throw CoreError("unsafe_value: must lie in 0..100, got " + std::to_string(unsafe_value));
    }
    cfg.unsafe_value = static_cast<std::int8_t>(unsafe_value);
    const MaskView z = maskArg(g, zones, "zones");
    const MaskView r = maskArg(g, risk, "risk");
    std::vector<std::int8_t> out;
    {
      py::gil_scoped_release release;
      out = updateSafe(g.view, z, r, cfg);
    }
    return adopt(std::move(out), {g.view.height(), g.view.width()}, py::dtype::of<std::int8_t>());
  }, py::arg("grid"), py::arg("zones") = py::none(), py::arg("risk") = py::none(),
     py::arg("unsafe_value") = 100);

  m.def("safe_map", [zoneConfig](const PyGrid& g, const py::handle& cells, const py::handle& ranges,
                                 double risk_range, double sample_step, bool ignore_border,
                                 int min_cluster_size, const py::object& sight) {
    const std::vector<AdversaryCell> adv = adversariesArg(cells, ranges);
    const RiskZoneConfig cfg = zoneConfig(risk_range, sample_step, ignore_border, min_cluster_size);
    const PyGrid* sight_grid = sight.is_none() ? nullptr : &sight.cast<const PyGrid&>();
    SafeMap sm;
    {
      py::gil_scoped_release release;
      sm = computeSafeMap(g.view, adv, cfg, UpdateSafeConfig{}, sight_grid ? &sight_grid->view : nullptr);
    }
    py::array safe = adopt(std::move(sm.grid), {g.view.height(), g.view.width()},
                           py::dtype::of<std::int8_t>());
    return py::make_tuple(adoptMask(std::move(sm.zones), g.view),
                          adoptMask(std::move(sm.risk), g.view), safe);
  }, py::arg("grid"), py::arg("adversary_cells"), py::arg("risk_ranges"),
     py::arg("risk_range") = 3.0, py::arg("sample_step") = 0.4, py::arg("ignore_border") = true,
     py::arg("min_cluster_size") = 1, py::arg("sight") = py::none(),
     "(zones, risk, safe_grid) of eq:map-update; risk regions by sight on `sight` if given.");

  m.def("simplify_path", [](const PyGrid& g, const py::handle& cells_obj, Traversal t,
                            int shortcut_attempts, std::uint32_t seed, const py::object& blocked) {
    const std::vector<Cell> cells = cellsArg(cells_obj, "cells");
    SimplifyConfig cfg;
    cfg.traversal = t;
    cfg.shortcut_attempts = shortcut_attempts;
    cfg.seed = seed;
    const MaskView b = maskArg(g, blocked, "blocked");
    WorldPath p;
    {
      py::gil_scoped_release release;
      p = simplifyPath(g.view, cells, cfg, b);
    }
    std::vector<double> flat;
    for (const Point2& q : p.points) {
      flat.push_back(q.x);
      flat.push_back(q.y);
    }
    const auto n = static_cast<py::ssize_t>(p.points.size());
    return py::make_tuple(adopt(std::move(flat), {n, 2}, py::dtype::of<double>()), p.length);
  }, py::arg("grid"), py::arg("cells"), py::arg("traversal") = Traversal::KnownFree,
     py::arg("shortcut_attempts") = 32, py::arg("seed") = 1, py::arg("blocked") = py::none(),
     "(points (M, 2) [m], length [m]).");

  m.def("fill_unknown_holes", [](const PyGrid& g, double max_area) {
    HoleConfig cfg;
    cfg.max_area = max_area;
    std::vector<std::int8_t> out;
    std::size_t filled = 0;
    {
      py::gil_scoped_release release;
      out = fillUnknownHoles(g.view, cfg, &filled);
    }
    return py::make_tuple(
        adopt(std::move(out), {g.view.height(), g.view.width()}, py::dtype::of<std::int8_t>()), filled);
  }, py::arg("grid"), py::arg("max_area") = 0.3, "(grid with holes occupied, filled cells).");

  m.def("segment_passable", [](const PyGrid& g, double ax, double ay, double bx, double by,
                               Traversal t, const py::object& blocked) {
    const MaskView b = maskArg(g, blocked, "blocked");
    return segmentPassable(g.view, {ax, ay}, {bx, by}, t, b);
  }, py::arg("grid"), py::arg("ax"), py::arg("ay"), py::arg("bx"), py::arg("by"),
     py::arg("traversal") = Traversal::KnownFree, py::arg("blocked") = py::none());
}
