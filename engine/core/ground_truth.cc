#include "core/ground_truth.h"

#include <algorithm>
#include <limits>

namespace lakewatch {

double ShekelValue(const std::vector<ShekelPeak>& peaks, int row, int col) {
  double f = 0.0;
  for (const ShekelPeak& p : peaks) {
    const double dx = col - p.x, dy = row - p.y;
    f += 1.0 / (p.c + dx * dx + dy * dy);
  }
  return f;
}

std::vector<ShekelPeak> DrawShekelPeaks(const GroundTruthConfig& config, int rows, int cols,
                                        Rng& rng) {
  const int n = 1 + static_cast<int>(rng.UniformInt(static_cast<uint64_t>(config.max_peaks)));
  std::vector<ShekelPeak> peaks(n);
  for (ShekelPeak& p : peaks) {
    p.x = rng.Uniform() * cols;
    p.y = rng.Uniform() * rows;
  }
  for (ShekelPeak& p : peaks) p.c = rng.Uniform(config.c_min, config.c_max);
  return peaks;
}

std::vector<double> NormalizedShekelField(const std::vector<ShekelPeak>& peaks,
                                          const GridMap& map) {
  std::vector<double> y(map.size(), 0.0);
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (int i : map.water_indices()) {
    const Cell c = map.cell(i);
    y[i] = ShekelValue(peaks, c.row, c.col);
    lo = std::min(lo, y[i]);
    hi = std::max(hi, y[i]);
  }
  const double span = hi - lo;
  for (int i : map.water_indices()) {
    // A constant field (one water cell) has no contrast: it normalizes to 0.
    const double v = span > 0.0 ? (y[i] - lo) / span : 0.0;
    y[i] = static_cast<double>(static_cast<float>(v));
  }
  return y;
}

}  // namespace lakewatch
