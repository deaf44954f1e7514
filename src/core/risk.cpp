#include "bodyguards/core/risk.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "bodyguards/core/frontiers.hpp"
#include "bodyguards/core/visibility.hpp"

namespace bodyguards {

namespace {

Mask knownFreeMask(const GridView& grid) {
  Mask out(grid.size(), 0);
  for (std::size_t i = 0; i < grid.size(); ++i) out[i] = grid.isFree(i) ? 1 : 0;
  return out;
}

}  // namespace

void RiskZoneConfig::validate() const {
  if (!(risk_range > 0.0) || !std::isfinite(risk_range)) {
    throw CoreError("risk_range: must be a positive finite distance [m]");
  }
  if (!(sample_step > 0.0) || !std::isfinite(sample_step)) {
    throw CoreError("sample_step: must be a positive finite distance [m]");
  }
  if (min_cluster_size < 1) {
    throw CoreError("min_cluster_size: must be >= 1 [cells], got " + std::to_string(min_cluster_size));
  }
}

void UpdateSafeConfig::validate() const {
  if (unsafe_value < 0 || unsafe_value > 100) {
    throw CoreError("unsafe_value: must lie in 0..100, got " + std::to_string(unsafe_value));
  }
}

Mask riskRegions(const GridView& grid, const std::vector<AdversaryCell>& adversaries) {
  Mask out(grid.size(), 0);
  for (std::size_t k = 0; k < adversaries.size(); ++k) {
    const AdversaryCell& a = adversaries[k];
    grid.requireInside(a.cell, "adversaries[" + std::to_string(k) + "]");
    addLosDisc(grid, a.cell, a.risk_range, out);
  }
  return out;
}

std::vector<Cell> sampleBoundary(const GridView& grid, const RiskZoneConfig& config) {
  config.validate();
  Mask boundary;
  if (config.min_cluster_size > 1) {  // the cells of clusters large enough
    FrontierConfig fc;
    fc.ignore_border = config.ignore_border;
    fc.min_cluster_size = config.min_cluster_size;
    boundary.assign(grid.size(), 0);
    for (const FrontierCluster& f : findFrontiers(grid, fc)) {
      for (int i : f.cells) boundary[i] = 1;
    }
  } else {
    boundary = frontierMask(grid, config.ignore_border);
  }
  // Clamped before rounding: a step beyond the grid just means one sample per grid.
  const double step_cells = std::min(config.sample_step / grid.resolution(), 1e6);
  const int block = std::max(1, static_cast<int>(std::lround(step_cells)));
  const int bw = (grid.width() + block - 1) / block;
  const int bh = (grid.height() + block - 1) / block;
  std::vector<std::uint8_t> taken(static_cast<std::size_t>(bw) * bh, 0);
  std::vector<Cell> samples;
  for (int y = 0; y < grid.height(); ++y) {
    for (int x = 0; x < grid.width(); ++x) {
      if (!boundary[grid.index(x, y)]) continue;
      std::uint8_t& t = taken[static_cast<std::size_t>(y / block) * bw + x / block];
      if (t) continue;
      t = 1;
      samples.push_back({x, y});
    }
  }
  return samples;
}

Mask potentialRiskZones(const GridView& grid, const RiskZoneConfig& config) {
  const std::vector<Cell> samples = sampleBoundary(grid, config);
  const Mask known_free = knownFreeMask(grid);
  Mask out(grid.size(), 0);
  addLosDiscs(grid, samples, config.risk_range, out, MaskView{known_free.data()});
  return out;
}

std::vector<std::int8_t> updateSafe(const GridView& grid, MaskView zones, MaskView risk,
                                    const UpdateSafeConfig& config) {
  config.validate();
  std::vector<std::int8_t> out(grid.data(), grid.data() + grid.size());
  const std::size_t n = out.size();
  const int occ = grid.occupiedThreshold();
  // Separate branch-free passes: zones first, then risk, which wins where both are set.
  if (!zones.empty()) {
    for (std::size_t i = 0; i < n; ++i) {
      const bool to_unknown = zones.data[i] != 0 && out[i] >= 0 && out[i] < occ;
      out[i] = to_unknown ? kUnknown : out[i];
    }
  }
  if (!risk.empty()) {
    const std::int8_t unsafe = config.unsafe_value;
    for (std::size_t i = 0; i < n; ++i) out[i] = risk.data[i] != 0 ? unsafe : out[i];
  }
  return out;
}

Mask pocketZones(const GridView& filled, const GridView& sight, double risk_range) {
  if (sight.width() != filled.width() || sight.height() != filled.height()) {
    throw CoreError("sight: " + std::to_string(sight.width()) + " x " + std::to_string(sight.height()) +
                    " cells, the filled map has " + std::to_string(filled.width()) + " x " +
                    std::to_string(filled.height()));
  }
  if (!(risk_range > 0.0) || !std::isfinite(risk_range)) {
    throw CoreError("risk_range: must be finite and > 0 [m], got " + std::to_string(risk_range));
  }
  std::vector<Cell> pockets;
  for (int y = 0; y < filled.height(); ++y) {
    for (int x = 0; x < filled.width(); ++x) {
      const std::size_t i = filled.index(x, y);
      if (sight.data()[i] < 0 && filled.data()[i] >= 0) pockets.push_back({x, y});
    }
  }
  Mask out(filled.size(), 0);
  if (pockets.empty()) return out;
  const Mask known_free = knownFreeMask(filled);  // Z_h is known free space
  addLosDiscs(sight, pockets, risk_range, out, MaskView{known_free.data()});  // the pockets' risk regions
  return out;
}

SafeMap computeSafeMap(const GridView& grid, const std::vector<AdversaryCell>& adversaries,
                       const RiskZoneConfig& zone_config,
                       const UpdateSafeConfig& update_config, const GridView* sight) {
  if (sight != nullptr && (sight->width() != grid.width() || sight->height() != grid.height())) {
    throw CoreError("sight: " + std::to_string(sight->width()) + " x " + std::to_string(sight->height()) +
                    " cells, the grid has " + std::to_string(grid.width()) + " x " +
                    std::to_string(grid.height()));
  }
  SafeMap m;
  m.zones = potentialRiskZones(grid, zone_config);
  if (sight != nullptr) {
    const Mask pockets = pocketZones(grid, *sight, zone_config.risk_range);
    for (std::size_t i = 0; i < m.zones.size(); ++i) m.zones[i] = m.zones[i] | pockets[i];
  }
  m.risk = riskRegions(sight != nullptr ? *sight : grid, adversaries);
  m.grid = updateSafe(grid, MaskView{m.zones.data()}, MaskView{m.risk.data()}, update_config);
  return m;
}

}  // namespace bodyguards
