#pragma once
/// @file visibility.hpp
/// @brief Line of sight on a grid: risk discs (def:dangerous-region), 360° sensing and laser scans.

#include <vector>

#include "bodyguards/core/grid.hpp"

namespace bodyguards {

/// @brief Parameters of a line-of-sight disc.
///
/// A cell c is in the disc around p when |c - p| <= radius (cell centres) and the
/// straight segment between the two centres passes through no occupied cell other than c
/// itself. Unknown cells never block sight: for risk that is the conservative choice.
/// Where the segment passes exactly through a cell corner it slips between the two cells
/// beside it, unless both are occupied: a solid diagonal wall, drawn as a staircase of
/// cells, blocks sight.
struct LosConfig {
  double radius = 3.0;  ///< [m], > 0
  void validate() const;
};

/// @brief Parameters of a laser scan.
struct ScanConfig {
  double max_range = 8.0;  ///< [m], > 0; a beam that hits nothing reports this
  void validate() const;
};

/// @brief Cells in sight of @p center within the configured radius.
/// @return one byte per cell, 1 for a visible cell (the centre included)
Mask losDisc(const GridView& grid, Cell center, const LosConfig& config = {});

/// @brief Adds the line-of-sight disc around @p center to @p out (which has grid.size() bytes).
/// Cells already set in @p out are skipped, which makes unions of many discs cheap.
/// @param restrict_to when not empty, only cells set in it are added
void addLosDisc(const GridView& grid, Cell center, double radius, Mask& out,
                MaskView restrict_to = {});

/// @brief addLosDisc() for each of @p centers in turn: the union of many overlapping discs of
/// one radius, as potential risk zones are. The same cells as the calls one by one; runs of
/// cells already added or outside @p restrict_to (when not empty) are skipped eight at a time.
void addLosDiscs(const GridView& grid, const std::vector<Cell>& centers, double radius, Mask& out,
                 MaskView restrict_to = {});

/// @brief The cells visible from @p center within @p range [m]: the simulator's sensor footprint.
/// The line-of-sight disc plus the wall faces beside it: an occupied cell in range that is a
/// 4-neighbour of a free cell in sight (a wall seen at a grazing angle).
Mask reveal(const GridView& grid, Cell center, double range);

/// @brief Unknown cells in sight of @p center within @p range [m] [cells]: the count of
/// reveal(grid, center, range) & unknown, without the mask; only unknown cells' sight lines
/// are traced (unknown cells never block sight and are never wall faces).
std::size_t countVisibleUnknown(const GridView& grid, Cell center, double range);

/// @brief Ranges [m] from world point (@p x, @p y) [m] along each beam angle [rad, world frame]
/// to the boundary of the first occupied cell; max_range where nothing is hit within range
/// or the beam leaves the grid.
std::vector<double> scan(const GridView& grid, double x, double y,
                         const std::vector<double>& angles, const ScanConfig& config = {});

}  // namespace bodyguards
