#include "core/rng.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

namespace lakewatch {
namespace {

TEST(Rng, SameStreamSameNumbers) {
  Rng a = Rng::ForStream(3, 7, Stream::kGroundTruth);
  Rng b = Rng::ForStream(3, 7, Stream::kGroundTruth);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(a.NextU64(), b.NextU64());
}

TEST(Rng, StreamsDifferBySeedEpisodeConcernAndSub) {
  const uint64_t base = Rng::ForStream(3, 0, Stream::kSensorNoise).NextU64();
  EXPECT_NE(base, Rng::ForStream(4, 0, Stream::kSensorNoise).NextU64());
  EXPECT_NE(base, Rng::ForStream(3, 1, Stream::kSensorNoise).NextU64());
  EXPECT_NE(base, Rng::ForStream(3, 0, Stream::kDeployment).NextU64());
  EXPECT_NE(base, Rng::ForStream(3, 0, Stream::kSensorNoise, 1).NextU64());
}

TEST(Rng, UniformMomentsAndRange) {
  Rng rng(42);
  const int n = 200000;
  double sum = 0, sum2 = 0;
  for (int i = 0; i < n; ++i) {
    const double u = rng.Uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u, sum2 += u * u;
  }
  EXPECT_NEAR(sum / n, 0.5, 0.005);
  EXPECT_NEAR(sum2 / n - (sum / n) * (sum / n), 1.0 / 12, 0.002);
}

TEST(Rng, NormalMoments) {
  Rng rng(7);
  const int n = 200000;
  double sum = 0, sum2 = 0;
  for (int i = 0; i < n; ++i) {
    const double x = rng.Normal();
    sum += x, sum2 += x * x;
  }
  EXPECT_NEAR(sum / n, 0.0, 0.01);
  EXPECT_NEAR(sum2 / n, 1.0, 0.015);
}

TEST(Rng, UniformIntCoversRangeEvenly) {
  Rng rng(1);
  int counts[5] = {0, 0, 0, 0, 0};
  for (int i = 0; i < 50000; ++i) ++counts[rng.UniformInt(5)];
  for (int c : counts) EXPECT_NEAR(c, 10000, 400);
}

TEST(Rng, PermutationIsAPermutation) {
  Rng rng(9);
  std::vector<int> p = rng.Permutation(10);
  std::vector<int> sorted = p;
  std::sort(sorted.begin(), sorted.end());
  for (int i = 0; i < 10; ++i) EXPECT_EQ(sorted[i], i);
  std::set<std::vector<int>> seen;
  for (int i = 0; i < 50; ++i) seen.insert(rng.Permutation(4));
  EXPECT_GT(seen.size(), 15u);  // 24 permutations exist; 50 draws find most of them
}

}  // namespace
}  // namespace lakewatch
