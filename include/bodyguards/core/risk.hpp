#pragma once
/// @file risk.hpp
/// @brief Known risk regions D_h, potential risk zones Z_h (def:TEZ) and UpdateSafe (eq:map-update).

#include <cstdint>
#include <vector>

#include "bodyguards/core/grid.hpp"

namespace bodyguards {

/// @brief A known adversary: its cell and risk range.
/// (Not `Adversary`: that is the generated message type bodyguards::Adversary.)
struct AdversaryCell {
  Cell cell;
  double risk_range = 3.0;  ///< [m], > 0
};

/// @brief Parameters of the potential risk zones (eq:TEZ).
struct RiskZoneConfig {
  double risk_range = 3.0;   ///< radius of each sampled line-of-sight disc [m], > 0
  /// @brief Boundary points are sampled one per square block of this edge [m], > 0.
  /// Every frontier cell lies within sqrt(2) * sample_step of a sample; at or below the
  /// resolution every frontier cell is a sample.
  double sample_step = 0.4;
  /// @brief Skip boundary points on the grid's outermost cells (the workspace boundary).
  bool ignore_border = true;
  /// @brief Frontier clusters smaller than this give no boundary points [cells], >= 1:
  /// lets callers ignore single unseen wall corners, which would otherwise stay frontiers.
  int min_cluster_size = 1;
  void validate() const;
};

/// @brief Parameters of UpdateSafe.
struct UpdateSafeConfig {
  std::int8_t unsafe_value = kOccupied;  ///< value written into known risk cells [0..100]
  void validate() const;
};

/// @brief Union of the line-of-sight discs of @p adversaries: the known risk regions D_h.
Mask riskRegions(const GridView& grid, const std::vector<AdversaryCell>& adversaries);

/// @brief Boundary points sampled from the frontier cells of @p grid (see RiskZoneConfig).
std::vector<Cell> sampleBoundary(const GridView& grid, const RiskZoneConfig& config = {});

/// @brief Potential risk zones Z_h: union of line-of-sight discs around the sampled
/// boundary of the known region, restricted to known-free cells (Z_h is a subset of M_h).
Mask potentialRiskZones(const GridView& grid, const RiskZoneConfig& config = {});

/// @brief UpdateSafe: a copy of @p grid with free cells of @p zones marked unknown (-1) and
/// every cell of @p risk marked unsafe (config.unsafe_value).
/// @param zones potential risk zones, or empty
/// @param risk known risk regions, or empty
std::vector<std::int8_t> updateSafe(const GridView& grid, MaskView zones, MaskView risk,
                                    const UpdateSafeConfig& config = {});

/// @brief Everything eq:map-update produces at once.
struct SafeMap {
  Mask zones;                      ///< Z_h
  Mask risk;                       ///< D_h
  std::vector<std::int8_t> grid;   ///< the safe map, same shape as the input
};

/// @brief Where an adversary hidden in a filled pocket could see (E6 in the README).
/// @param filled the map with small unknown pockets filled as obstacles.
/// @param sight the same map before filling, on the same cells.
/// @return the known free cells of @p filled in the line-of-sight discs on @p sight, of
///   @p risk_range [m], of every cell unknown in @p sight and known in @p filled: a one-cell
///   pocket can hold a point adversary.
Mask pocketZones(const GridView& filled, const GridView& sight, double risk_range);

/// @brief Z_h, D_h and UpdateSafe of @p grid in one call.
/// @param sight the map whose obstacles block the adversaries' sight for D_h, on the same
///   cells as @p grid (nullptr: @p grid itself). A map whose small unknown pockets were filled
///   as obstacles to walk gives them here unfilled: a pocket may be free, and an adversary sees
///   through it; and one may hide in it, so Z_h also holds pocketZones(@p grid, @p sight).
SafeMap computeSafeMap(const GridView& grid, const std::vector<AdversaryCell>& adversaries,
                       const RiskZoneConfig& zone_config = {},
                       const UpdateSafeConfig& update_config = {},
                       const GridView* sight = nullptr);

}  // namespace bodyguards
