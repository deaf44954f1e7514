// bodyguards._core's risk functions: line-of-sight discs, known risk regions D_h, potential
// risk zones Z_h (def:TEZ), pocket zones (E6), UpdateSafe and the safe map (eq:map-update).

#include <pybind11/pybind11.h>

#include <string>
#include <utility>
#include <vector>

#include "bodyguards/core/risk.hpp"
#include "bodyguards/core/visibility.hpp"
#include "py_arrays.hpp"

namespace bodyguards::bindings {

void bindRisk(py::module_& m) {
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
}

}  // namespace bodyguards::bindings
