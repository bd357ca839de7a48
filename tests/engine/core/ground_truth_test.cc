#include "core/ground_truth.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "test_maps.h"

namespace lakewatch {
namespace {

TEST(GroundTruth, ShekelValueByHand) {
  // One peak at (x=2, y=1), c=5: at (row 1, col 2) f = 1/5; at (row 3, col 3) f = 1/(5+1+4) = 0.1.
  const std::vector<ShekelPeak> one = {{2.0, 1.0, 5.0}};
  EXPECT_DOUBLE_EQ(ShekelValue(one, 1, 2), 0.2);
  EXPECT_DOUBLE_EQ(ShekelValue(one, 3, 3), 0.1);
  // Two peaks add: the second at (x=0, y=0), c=1: at (row 1, col 2) adds 1/(1+4+1) = 1/6.
  const std::vector<ShekelPeak> two = {{2.0, 1.0, 5.0}, {0.0, 0.0, 1.0}};
  EXPECT_DOUBLE_EQ(ShekelValue(two, 1, 2), 0.2 + 1.0 / 6.0);
}

TEST(GroundTruth, NormalizationOverWaterByHand) {
  // Water cells of a 1x4 strip, land at col 0: with one peak at (x=1, y=0), c=1:
  //   f(col 1) = 1, f(col 2) = 1/2, f(col 3) = 1/5; land col 0 is ignored.
  //   Y = (f - 1/5) / (1 - 1/5): 1, 0.375, 0; land 0.
  const GridMap map = testing::AsciiMap("#~~~");
  const std::vector<double> y = NormalizedShekelField({{1.0, 0.0, 1.0}}, map);
  EXPECT_DOUBLE_EQ(y[0], 0.0);
  EXPECT_DOUBLE_EQ(y[1], 1.0);
  EXPECT_NEAR(y[2], 0.375, 1e-7);  // stored through float32
  EXPECT_DOUBLE_EQ(y[3], 0.0);
}

TEST(GroundTruth, DrawsStayInTheirRanges) {
  GroundTruthConfig config;
  Rng rng(5);
  int counts[5] = {0, 0, 0, 0, 0};
  for (int i = 0; i < 2000; ++i) {
    const std::vector<ShekelPeak> peaks = DrawShekelPeaks(config, 58, 38, rng);
    ASSERT_GE(peaks.size(), 1u);
    ASSERT_LE(peaks.size(), 4u);
    ++counts[peaks.size()];
    for (const ShekelPeak& p : peaks) {
      EXPECT_GE(p.x, 0.0);
      EXPECT_LT(p.x, 38.0);
      EXPECT_GE(p.y, 0.0);
      EXPECT_LT(p.y, 58.0);
      EXPECT_GE(p.c, 5.0);
      EXPECT_LT(p.c, 15.0);
    }
  }
  for (int n = 1; n <= 4; ++n) EXPECT_NEAR(counts[n], 500, 80);
}

TEST(GroundTruth, FieldOnALakeSpansZeroToOne) {
  const GridMap map = testing::OpenLake(20, 16);
  Rng rng(3);
  for (int i = 0; i < 20; ++i) {
    const std::vector<double> y = NormalizedShekelField(DrawShekelPeaks({}, 20, 16, rng), map);
    double lo = 1, hi = 0;
    for (int w : map.water_indices()) lo = std::min(lo, y[w]), hi = std::max(hi, y[w]);
    EXPECT_DOUBLE_EQ(lo, 0.0);
    EXPECT_DOUBLE_EQ(hi, 1.0);
    for (int i2 = 0; i2 < map.size(); ++i2)
      if (!map.water()[i2]) {
        EXPECT_EQ(y[i2], 0.0);
      }
  }
}

}  // namespace
}  // namespace lakewatch
