// Ground truth Y: a Shekel field normalized to [0, 1] over the water cells
// (paper §III-B; docs/implementation-notes.md §2).
//
//   f(x, y) = sum_i 1 / (c_i + (x - a_i1)^2 + (y - a_i2)^2)      (DEAP form: c_i not squared)
//
// evaluated at integer cell centres with x = col, y = row. Peaks a_i are drawn
// anywhere in the bounding box (they may fall on land). Normalization: the
// reference z-scores over water, sets land to the water minimum and min-maxes
// the grid to [0, 1]; an affine z-score does not change a min-max, so this is
//   Y = (f - min_water f) / (max_water f - min_water f) on water, 0 on land,
// stored through float32 as the reference stores it.
#pragma once

#include <vector>

#include "core/config.h"
#include "core/grid_map.h"
#include "core/rng.h"

namespace lakewatch {

struct ShekelPeak {
  double x = 0.0;  // column coordinate a_i1
  double y = 0.0;  // row coordinate a_i2
  double c = 1.0;  // width c_i
};

// The raw field f at cell (row, col).
double ShekelValue(const std::vector<ShekelPeak>& peaks, int row, int col);

// Draws n in {1..max_peaks}, then the n positions, then the n widths, in that order.
std::vector<ShekelPeak> DrawShekelPeaks(const GroundTruthConfig& config, int rows, int cols,
                                        Rng& rng);

// The normalized field over the whole grid (row-major); land cells are 0.
std::vector<double> NormalizedShekelField(const std::vector<ShekelPeak>& peaks, const GridMap& map);

}  // namespace lakewatch
