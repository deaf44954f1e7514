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
#include "bodyguards/core/simplify.hpp"
#include "bodyguards/core/visibility.hpp"
#include "py_arrays.hpp"

using namespace bodyguards;
using namespace bodyguards::bindings;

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

  bindRisk(m);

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
                             const py::object& blocked, double unknown_cost) {
    PathConfig cfg;
    cfg.traversal = t;
    cfg.max_distance = max_distance;
    cfg.unknown_cost = unknown_cost;
    const MaskView b = maskArg(g, blocked, "blocked");
    std::vector<double> d;
    {
      py::gil_scoped_release release;
      d = distanceField(g.view, {sx, sy}, cfg, b);
    }
    return adopt(std::move(d), {g.view.height(), g.view.width()}, py::dtype::of<double>());
  }, py::arg("grid"), py::arg("x"), py::arg("y"), py::arg("traversal") = Traversal::KnownFree,
     py::arg("max_distance") = std::numeric_limits<double>::infinity(),
     py::arg("blocked") = py::none(), py::arg("unknown_cost") = 1.0);

  m.def("distances_to", [](const PyGrid& g, int sx, int sy, const py::handle& targets_obj, Traversal t,
                           double max_distance, const py::object& blocked, double unknown_cost) {
    PathConfig cfg;
    cfg.traversal = t;
    cfg.max_distance = max_distance;
    cfg.unknown_cost = unknown_cost;
    const MaskView b = maskArg(g, blocked, "blocked");
    const std::vector<Cell> targets = cellsArg(targets_obj, "targets");
    std::vector<double> d;
    {
      py::gil_scoped_release release;
      d = distancesTo(g.view, {sx, sy}, targets, cfg, b);
    }
    const py::ssize_t n = static_cast<py::ssize_t>(d.size());
    return adopt(std::move(d), {n}, py::dtype::of<double>());
  }, py::arg("grid"), py::arg("x"), py::arg("y"), py::arg("targets"),
     py::arg("traversal") = Traversal::KnownFree,
     py::arg("max_distance") = std::numeric_limits<double>::infinity(),
     py::arg("blocked") = py::none(), py::arg("unknown_cost") = 1.0,
     "distance_field at (N, 2) [x, y] target cells only, bit for bit, stopping once all are settled.");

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

  m.def("count_visible_unknown", [](const PyGrid& g, int cx, int cy, double range) {
    py::gil_scoped_release release;
    return countVisibleUnknown(g.view, {cx, cy}, range);
  }, py::arg("grid"), py::arg("x"), py::arg("y"), py::arg("range"),
     "Unknown cells in sight within range [m]: count of reveal & unknown, without the mask.");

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
    return py::make_tuple(pointsArray(p.points), p.length);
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

  m.def("grow_tree", [](const PyGrid& g, double rx, double ry, const py::handle& samples_obj, int max_nodes,
                        double step, Traversal t, const py::object& blocked) {
    const std::vector<Point2> samples = pointsArg(samples_obj, "samples");
    const MaskView b = maskArg(g, blocked, "blocked");
    std::vector<Point2> nodes;
    {
      py::gil_scoped_release release;
      nodes = growTree(g.view, {rx, ry}, samples, max_nodes, step, t, b);
    }
    return pointsArray(nodes);
  }, py::arg("grid"), py::arg("root_x"), py::arg("root_y"), py::arg("samples"), py::arg("max_nodes"),
     py::arg("step"), py::arg("traversal") = Traversal::KnownFree, py::arg("blocked") = py::none(),
     "Tree nodes (M, 2) [m] grown from the root through the samples, without the root.");

  m.def("segment_passable", [](const PyGrid& g, double ax, double ay, double bx, double by,
                               Traversal t, const py::object& blocked) {
    const MaskView b = maskArg(g, blocked, "blocked");
    return segmentPassable(g.view, {ax, ay}, {bx, by}, t, b);
  }, py::arg("grid"), py::arg("ax"), py::arg("ay"), py::arg("bx"), py::arg("by"),
     py::arg("traversal") = Traversal::KnownFree, py::arg("blocked") = py::none());
}
