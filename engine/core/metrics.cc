#include "core/metrics.h"

#include <algorithm>
#include <cmath>

#include "core/status.h"

namespace lakewatch {

StepMetrics ComputeStepMetrics(const std::vector<double>& truth, const std::vector<double>& mean,
                               const std::vector<int>& water, const MetricsConfig& config) {
  LW_CHECK(!water.empty());
  double sse = 0.0, sum_y = 0.0;
  double peak_num = 0.0, peak_den = 0.0;
  for (int i : water) {
    const double y = truth[i];
    const double e = y - mean[i];
    sse += e * e;
    sum_y += y;
    if (config.peak_error == PeakError::kWeighted) {
      if (y >= config.peak_threshold) peak_num += y * e * e, peak_den += y;
    } else if (y > config.peak_threshold) {
      peak_num += e * e, peak_den += 1.0;
    }
  }
  const double n = static_cast<double>(water.size());
  const double y_bar = sum_y / n;
  double sst = 0.0;
  for (int i : water) sst += (truth[i] - y_bar) * (truth[i] - y_bar);
  StepMetrics m;
  m.mse = sse / n;
  m.rmse = std::sqrt(m.mse);
  m.wmse_peaks = peak_den > 0.0 ? peak_num / peak_den : 0.0;
  m.wrmse_peaks = std::sqrt(m.wmse_peaks);
  // sklearn: a constant truth gives 1 for a perfect fit, else 0.
  m.r2 = sst > 0.0 ? 1.0 - sse / sst : (sse == 0.0 ? 1.0 : 0.0);
  return m;
}

long long PythonRound(double x) {
  const double f = std::floor(x);
  const double diff = x - f;
  if (diff < 0.5) return static_cast<long long>(f);
  if (diff > 0.5) return static_cast<long long>(f) + 1;
  const long long fi = static_cast<long long>(f);
  return (fi % 2 == 0) ? fi : fi + 1;
}

int TableIndex(int length, double fraction) {
  LW_CHECK(length > 0);
  if (fraction >= 1.0) return length - 1;
  const long long i = PythonRound(length * fraction);
  return static_cast<int>(std::min<long long>(i, length - 1));
}

double ValueAtFraction(const std::vector<double>& series, double fraction) {
  LW_CHECK(!series.empty());
  return series[TableIndex(static_cast<int>(series.size()), fraction)];
}

std::vector<double> ForwardFill(const std::vector<double>& series, int length) {
  LW_CHECK(!series.empty() && length > 0);
  std::vector<double> out(length);
  for (int i = 0; i < length; ++i)
    out[i] = series[std::min<size_t>(static_cast<size_t>(i), series.size() - 1)];
  return out;
}

double CumulativeOver(const std::vector<double>& series, int length) {
  double sum = 0.0;
  for (double v : ForwardFill(series, length)) sum += v;
  return sum;
}

MeanCi MeanAndCi95(const std::vector<double>& values) {
  MeanCi out;
  if (values.empty()) return out;
  const double n = static_cast<double>(values.size());
  for (double v : values) out.mean += v;
  out.mean /= n;
  double var = 0.0;
  for (double v : values) var += (v - out.mean) * (v - out.mean);
  var /= n;  // population variance, as numpy's default
  out.ci95 = 1.96 * std::sqrt(var) / std::sqrt(n);
  return out;
}

}  // namespace lakewatch
