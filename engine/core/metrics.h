// Model-error metrics (paper §V-A; docs/implementation-notes.md §11), all over the water cells,
// with the clipped GP mean mu against the ground truth Y:
//   MSE          = mean (Y - mu)^2                   RMSE = sqrt(MSE)
//   peak MSE     = sum_{Y >= 0.9} Y (Y - mu)^2 / sum_{Y >= 0.9} Y   (weighted, reference)
//                = mean_{Y > 0.9} (Y - mu)^2                       (paper option)
//   R^2          = 1 - sum (Y - mu)^2 / sum (Y - mean Y)^2          (sklearn r2_score)
// The paper's printed "MSE", "MSE_peaks" and "CMSE" columns are RMSE, weighted
// peak RMSE and cumulative RMSE (docs/implementation-notes.md §11); Lakewatch calls RMSE RMSE.
#pragma once

#include <vector>

#include "core/config.h"

namespace lakewatch {

struct StepMetrics {
  double mse = 0.0;
  double rmse = 0.0;
  double wmse_peaks = 0.0;   // peak MSE (weighted or not per config)
  double wrmse_peaks = 0.0;  // its square root
  double r2 = 0.0;

  friend bool operator==(const StepMetrics& a, const StepMetrics& b) {
    return a.mse == b.mse && a.rmse == b.rmse && a.wmse_peaks == b.wmse_peaks &&
           a.wrmse_peaks == b.wrmse_peaks && a.r2 == b.r2;
  }
};

// `truth` and `mean` are full-grid maps; `water` the flat indices of the water cells.
StepMetrics ComputeStepMetrics(const std::vector<double>& truth, const std::vector<double>& mean,
                               const std::vector<int>& water, const MetricsConfig& config);

// Python 3's round(): nearest integer, ties to even.
long long PythonRound(double x);

// Index of the "fraction" column in a series of `length` entries (steps + 1):
// round(length * fraction); 100% is the last entry (docs/implementation-notes.md §11).
int TableIndex(int length, double fraction);

// The value of a per-step series at a table fraction (0.33, 0.66 or 1.0).
double ValueAtFraction(const std::vector<double>& series, double fraction);

// The series forward-filled (or cut) to exactly `length` entries.
std::vector<double> ForwardFill(const std::vector<double>& series, int length);

// CMSE-style sum over the first `length` entries of the forward-filled series
// (51 for the defaults: steps 0..50; a 51-step episode loses its step 51).
double CumulativeOver(const std::vector<double>& series, int length);

struct MeanCi {
  double mean = 0.0;
  double ci95 = 0.0;  // 1.96 * population std / sqrt(n)
};
MeanCi MeanAndCi95(const std::vector<double>& values);

}  // namespace lakewatch
