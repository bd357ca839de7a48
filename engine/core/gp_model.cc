#include "core/gp_model.h"

#include "core/gp_surrogate.h"
#include "core/sparse_gp.h"
#include "core/status.h"

namespace lakewatch {

bool FoldReading(SampleRule rule, bool kept_from_this_batch, GpSample& kept,
                 const GpSample& reading) {
  if (rule == SampleRule::kLowestVariance) {
    if (!kept_from_this_batch && !(reading.noise_variance < kept.noise_variance)) return false;
    kept = reading;
    return true;
  }
  const double v1 = kept.noise_variance, v2 = reading.noise_variance;
  double v = 0.0, y = 0.5 * (kept.y + reading.y);  // two exact readings: their mean
  if (v1 > 0.0 && v2 > 0.0) {
    v = 1.0 / (1.0 / v1 + 1.0 / v2);
    y = v * (kept.y / v1 + reading.y / v2);
  } else if (v1 > 0.0 || v2 > 0.0) {
    y = v1 > 0.0 ? reading.y : kept.y;  // the exact one
  }
  kept.y = y;
  kept.noise_variance = v;
  return true;
}

std::unique_ptr<GpModel> MakeGpModel(const GpConfig& config, int rows, int cols,
                                     std::vector<Cell> prediction_cells, int capacity) {
  LW_CHECK(config.backend != GpBackend::kAuto);
  if (config.backend == GpBackend::kSparse)
    return std::make_unique<SparseGp>(config, rows, cols, std::move(prediction_cells), capacity);
  return std::make_unique<GpSurrogate>(config, rows, cols, std::move(prediction_cells), capacity);
}

size_t ExactGpMemoryBytes(const GpConfig& config, size_t cells, size_t capacity) {
  // gp_surrogate.h: five capacity^2 float64 matrices, the variance solve's cells x
  // capacity matrix, and in float32 three more capacity^2 copies.
  const bool f32 = config.precision == Precision::kFloat32;
  const size_t square = capacity * capacity;
  return 5 * square * sizeof(double) + cells * capacity * (f32 ? sizeof(float) : sizeof(double)) +
         (f32 ? 3 * square * sizeof(float) : 0);
}

}  // namespace lakewatch
