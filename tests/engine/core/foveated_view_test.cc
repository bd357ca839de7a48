#include "core/foveated_view.h"

#include <gtest/gtest.h>

#include <vector>

#include "test_maps.h"

namespace lakewatch {
namespace {

constexpr int kN = kFoveatedWindow;

float At(const std::vector<float>& v, int level, int channel, int i, int j) {
  return v[((level * kObservationChannels + channel) * kN + i) * kN + j];
}

// A 4 x 5 observation with distinct values, the observer at (1, 2).
Observation SmallObservation() {
  Observation o;
  o.rows = 4, o.cols = 5;
  o.data.assign(5 * 20, 0.0f);
  for (int k = 0; k < 20; ++k) {
    o.data[k] = 1.0f;            // all water
    o.data[20 + k] = 0.01f * k;  // mean: 0.01 * flat index
    o.data[40 + k] = 0.5f;       // knowledge
  }
  o.observer = {1, 2};
  o.data[60 + 1 * 5 + 2] = 0.9f;  // the observer's k
  o.data[80 + 3 * 5 + 4] = 0.6f;  // another vehicle at (3, 4)
  o.data[80 + 0 * 5 + 0] = 0.3f;  // and one at (0, 0)
  return o;
}

TEST(FoveatedView, ScaleOneIsTheCellsAroundTheObserverWithLandBeyondTheMap) {
  const Observation o = SmallObservation();
  std::vector<float> v(kFoveatedSize);
  BuildFoveatedView(o, v.data());
  // Block (7 + dr, 7 + dc) is the cell (1 + dr, 2 + dc).
  EXPECT_FLOAT_EQ(At(v, 0, 1, 7, 7), 0.07f);  // cell (1, 2): index 7
  EXPECT_FLOAT_EQ(At(v, 0, 1, 9, 9), 0.19f);  // cell (3, 4)
  EXPECT_FLOAT_EQ(At(v, 0, 0, 7, 7), 1.0f);
  EXPECT_FLOAT_EQ(At(v, 0, 0, 5, 7), 0.0f);   // row -1: off the map reads as land
  EXPECT_FLOAT_EQ(At(v, 0, 0, 10, 7), 0.0f);  // row 4
  EXPECT_FLOAT_EQ(At(v, 0, 3, 7, 7), 0.9f);   // the observer
  EXPECT_FLOAT_EQ(At(v, 0, 4, 9, 9), 0.6f);   // the vehicle at (3, 4)
  EXPECT_FLOAT_EQ(At(v, 0, 4, 6, 5), 0.3f);   // the vehicle at (0, 0)
}

TEST(FoveatedView, CoarseScalesAverageTheirBlocksByHand) {
  const Observation o = SmallObservation();
  std::vector<float> v(kFoveatedSize);
  BuildFoveatedView(o, v.data());
  // Scale 2, block (7, 7): rows 0..1, cols 1..2 -> indices 1, 2, 6, 7.
  EXPECT_FLOAT_EQ(At(v, 1, 1, 7, 7), 0.01f * (1 + 2 + 6 + 7) / 4);
  EXPECT_FLOAT_EQ(At(v, 1, 0, 7, 7), 1.0f);
  // Block (8, 8): rows 2..3, cols 3..4 -> indices 13, 14, 18, 19.
  EXPECT_FLOAT_EQ(At(v, 1, 1, 8, 8), 0.01f * (13 + 14 + 18 + 19) / 4);
  // Scale 4, block (7, 7): rows -1..2, cols 0..3: 12 of its 16 cells on the map.
  EXPECT_FLOAT_EQ(At(v, 2, 0, 7, 7), 12.0f / 16.0f);
  // Max pooling keeps a vehicle at full value in a coarse block: (3, 4) is offset (2, 2).
  EXPECT_FLOAT_EQ(At(v, 1, 4, 8, 8), 0.6f);
  // Scale 8: both vehicles fall in the centre block, which keeps the larger, not the mean.
  EXPECT_FLOAT_EQ(At(v, 3, 4, 7, 7), 0.6f);
}

TEST(FoveatedView, GlobalSummaryCoversTheWholeMap) {
  const Observation o = SmallObservation();
  std::vector<float> v(kFoveatedSize);
  BuildFoveatedView(o, v.data());
  double water = 0, mean = 0;
  for (int i = 0; i < kN; ++i)
    for (int j = 0; j < kN; ++j)
      water += At(v, 4, 0, i, j), mean = std::max<double>(mean, At(v, 4, 1, i, j));
  EXPECT_DOUBLE_EQ(water, kN * kN);                  // every block of an all-water map is water
  EXPECT_FLOAT_EQ(static_cast<float>(mean), 0.19f);  // the largest cell value is some block's
  float observer = 0, others = 0;
  for (int i = 0; i < kN; ++i)
    for (int j = 0; j < kN; ++j) observer += At(v, 4, 3, i, j), others += At(v, 4, 4, i, j);
  EXPECT_FLOAT_EQ(observer, 0.9f);
  EXPECT_FLOAT_EQ(others, 0.9f);  // 0.6 and 0.3, each in one block
}

TEST(FoveatedView, TheUncertaintyPlaneIsAveragedLikeTheMeanAndTheOthersKeepTheirPlaces) {
  const Observation five = SmallObservation();
  Observation six = five;
  six.channels = kObservationChannelsWithUncertainty;
  six.data.resize(6 * 20);
  for (int k = 0; k < 20; ++k) six.data[100 + k] = 0.05f * (k % 5);  // uncertainty: 0.05 * col
  std::vector<float> v5(kFoveatedSize), v6(FoveatedSize(6), -1.0f);
  ASSERT_EQ(v6.size(), 30u * kN * kN);
  BuildFoveatedView(five, v5.data());
  BuildFoveatedView(six, v6.data());
  auto at6 = [&](int level, int channel, int i, int j) {
    return v6[((level * 6 + channel) * kN + i) * kN + j];
  };
  for (int level = 0; level < kFoveatedLevels; ++level)
    for (int ch = 0; ch < kObservationChannels; ++ch)
      for (int i = 0; i < kN; ++i)
        for (int j = 0; j < kN; ++j)
          ASSERT_EQ(at6(level, ch, i, j), At(v5, level, ch, i, j)) << level << " " << ch;
  EXPECT_FLOAT_EQ(at6(0, 5, 7, 7), 0.10f);  // cell (1, 2)
  EXPECT_FLOAT_EQ(at6(0, 5, 7, 9), 0.20f);  // cell (1, 4)
  EXPECT_FLOAT_EQ(at6(0, 5, 7, 10), 0.0f);  // col 5: off the map
  // Scale 2, block (7, 7): cols 1..2 on rows 0..1 -> (0.05 + 0.10) / 2.
  EXPECT_FLOAT_EQ(at6(1, 5, 7, 7), 0.075f);
  // Global summary: 15 blocks over 5 columns, so each block is within one column.
  EXPECT_FLOAT_EQ(at6(4, 5, 0, 14), 0.20f);
}

TEST(FoveatedView, BlockIndexContainsItsOffsetAtEveryScale) {
  for (int s : kFoveatedScales)
    for (int d = -80; d <= 80; ++d) {
      const int i = FoveatedBlock(d, s);
      const int start = (i - kN / 2) * s - s / 2;  // the block's first offset (header)
      EXPECT_GE(d, start) << "scale " << s << " offset " << d;
      EXPECT_LT(d, start + s) << "scale " << s << " offset " << d;
    }
}

TEST(FoveatedView, SameSizeOnAPondAndOnAReservoir) {
  for (int side : {8, 200}) {
    Observation o;
    o.rows = o.cols = side;
    o.data.assign(5 * side * side, 1.0f);
    o.observer = {side / 2, side / 3};
    std::vector<float> v(kFoveatedSize, -1.0f);
    BuildFoveatedView(o, v.data());
    for (float x : v) {
      ASSERT_GE(x, 0.0f);
      ASSERT_LE(x, 1.0f);
    }
  }
}

}  // namespace
}  // namespace lakewatch
