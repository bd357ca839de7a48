#include "core/metrics.h"

#include <gtest/gtest.h>

namespace lakewatch {
namespace {

// Four water cells (flat indices 0..3) and one land cell (4), computed by hand:
//   Y = [1, 0.95, 0.5, 0], mu = [0.9, 0.95, 0.4, 0.1]: errors 0.1, 0, 0.1, -0.1.
const std::vector<double> kTruth = {1.0, 0.95, 0.5, 0.0, 0.0};
const std::vector<double> kMean = {0.9, 0.95, 0.4, 0.1, 0.7};
const std::vector<int> kWater = {0, 1, 2, 3};

TEST(Metrics, StepMetricsByHand) {
  const StepMetrics m = ComputeStepMetrics(kTruth, kMean, kWater, MetricsConfig{});
  EXPECT_NEAR(m.mse, 0.0075, 1e-15);  // 0.03 / 4
  EXPECT_NEAR(m.rmse, 0.08660254037844385, 1e-15);
  // Weighted peaks over Y >= 0.9: (1 x 0.01 + 0.95 x 0) / (1 + 0.95).
  EXPECT_NEAR(m.wmse_peaks, 0.01 / 1.95, 1e-15);
  EXPECT_NEAR(m.wrmse_peaks, 0.07161148740394327, 1e-14);
  // R^2 = 1 - 0.03 / sum (Y - 0.6125)^2 = 1 - 0.03 / 0.651875.
  EXPECT_NEAR(m.r2, 1.0 - 0.03 / 0.651875, 1e-14);
}

TEST(Metrics, PaperPeakErrorIsUnweightedAboveThreshold) {
  MetricsConfig paper;
  paper.peak_error = PeakError::kPaper;
  const StepMetrics m = ComputeStepMetrics(kTruth, kMean, kWater, paper);
  EXPECT_NEAR(m.wmse_peaks, 0.005, 1e-15);  // (0.01 + 0) / 2
  // A truth of exactly 0.9 counts for the reference (>=) and not for the paper (>).
  const std::vector<double> truth = {0.9, 1.0}, mean = {0.5, 1.0};
  EXPECT_NEAR(ComputeStepMetrics(truth, mean, {0, 1}, MetricsConfig{}).wmse_peaks, 0.9 * 0.16 / 1.9,
              1e-15);
  EXPECT_NEAR(ComputeStepMetrics(truth, mean, {0, 1}, paper).wmse_peaks, 0.0, 1e-15);
}

TEST(Metrics, PythonRoundTiesToEven) {
  EXPECT_EQ(PythonRound(0.5), 0);
  EXPECT_EQ(PythonRound(1.5), 2);
  EXPECT_EQ(PythonRound(2.5), 2);
  EXPECT_EQ(PythonRound(2.6), 3);
  EXPECT_EQ(PythonRound(16.83), 17);
}

TEST(Metrics, TableIndexRule) {
  // L = steps + 1 entries; round(L x 0.33), round(L x 0.66); 100% is the last entry.
  struct Case {
    int length, i33, i66;
  };
  for (const Case& c : {Case{52, 17, 34}, Case{51, 17, 34}, Case{50, 16, 33}, Case{38, 13, 25},
                        Case{2, 1, 1}, Case{1, 0, 0}}) {
    EXPECT_EQ(TableIndex(c.length, 0.33), c.i33) << c.length;
    EXPECT_EQ(TableIndex(c.length, 0.66), c.i66) << c.length;
    EXPECT_EQ(TableIndex(c.length, 1.0), c.length - 1);
  }
  const std::vector<double> series = {5, 4, 3, 2, 1};
  EXPECT_EQ(ValueAtFraction(series, 0.33), 3);  // round(1.65) = 2
  EXPECT_EQ(ValueAtFraction(series, 1.0), 1);
}

TEST(Metrics, ForwardFillAndCumulative) {
  EXPECT_EQ(ForwardFill({1, 2, 3}, 5), (std::vector<double>{1, 2, 3, 3, 3}));
  EXPECT_EQ(ForwardFill({1, 2, 3, 4, 5, 6}, 3), (std::vector<double>{1, 2, 3}));
  EXPECT_DOUBLE_EQ(CumulativeOver({1, 2, 3}, 5), 12.0);
  EXPECT_DOUBLE_EQ(CumulativeOver({1, 2, 3, 4}, 3), 6.0);  // the last step is cut
}

TEST(Metrics, MeanAndCi95WithPopulationStd) {
  // mean 2.5, population std sqrt(1.25): CI = 1.96 sqrt(1.25) / 2.
  const MeanCi m = MeanAndCi95({1, 2, 3, 4});
  EXPECT_DOUBLE_EQ(m.mean, 2.5);
  EXPECT_NEAR(m.ci95, 1.095673308974897, 1e-14);
  EXPECT_DOUBLE_EQ(MeanAndCi95({7}).ci95, 0.0);
}

}  // namespace
}  // namespace lakewatch
