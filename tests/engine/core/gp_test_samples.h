// Shared by the GP backends' tests: every cell of a grid, and random readings.
#pragma once

#include <vector>

#include "core/cell.h"
#include "core/gp_model.h"
#include "core/rng.h"

namespace lakewatch::testing {

inline std::vector<Cell> AllCells(int rows, int cols) {
  std::vector<Cell> cells;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) cells.push_back({r, c});
  return cells;
}

// Random readings at random cells of a rows x cols grid, in batches of 4.
inline std::vector<std::vector<GpSample>> RandomBatches(int batches, int rows, int cols,
                                                        uint64_t seed) {
  Rng rng(seed);
  std::vector<std::vector<GpSample>> out(batches);
  for (auto& batch : out)
    for (int k = 0; k < 4; ++k) {
      const Cell cell{static_cast<int>(rng.UniformInt(rows)),
                      static_cast<int>(rng.UniformInt(cols))};
      const double sd = rng.Uniform(0.005, 0.5);
      batch.push_back({cell, rng.Uniform(), sd * sd});
    }
  return out;
}

}  // namespace lakewatch::testing
