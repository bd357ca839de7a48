#include "core/observation.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "test_maps.h"

namespace lakewatch {
namespace {

TEST(Observation, FiveChannelsByHand) {
  const GridMap map = testing::AsciiMap(R"(
    #~~~
    ~~~~
    ~~~#)");
  std::vector<double> mean(12, 0.0), ch2(12, 0.0);
  mean[1] = 1.7;  // clipped to 1
  mean[5] = 0.3;
  ch2[6] = 0.25;
  FleetView fleet;
  fleet.positions = {{1, 1}, {0, 2}, {2, 0}, {1, 1}};
  fleet.knowledge_values = {0.9, 0.8, 0.7, 0.6};
  fleet.sds = {0.01, 0.02, 0.03, 0.04};
  fleet.active = {true, true, false, true};
  Observation o;
  BuildObservation(map, mean, ch2, fleet, 0, o);
  ASSERT_EQ(o.data.size(), 5u * 12u);
  EXPECT_EQ(o.at(0, 0, 0), 0.0f);  // land
  EXPECT_EQ(o.at(0, 0, 1), 1.0f);
  EXPECT_EQ(o.at(1, 0, 1), 1.0f);
  EXPECT_FLOAT_EQ(o.at(1, 1, 1), 0.3f);
  EXPECT_FLOAT_EQ(o.at(2, 1, 2), 0.25f);
  // ch3: only the observer's cell, with its k.
  EXPECT_FLOAT_EQ(o.at(3, 1, 1), 0.9f);
  float ch3_sum = 0, ch4_sum = 0;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) ch3_sum += o.at(3, r, c), ch4_sum += o.at(4, r, c);
  EXPECT_FLOAT_EQ(ch3_sum, 0.9f);
  // ch4: agent 1 only; agent 2 is inactive and agent 3 shares the observer's cell (zeroed).
  EXPECT_FLOAT_EQ(o.at(4, 0, 2), 0.8f);
  EXPECT_FLOAT_EQ(ch4_sum, 0.8f);
  EXPECT_DOUBLE_EQ(o.sd, 0.01);
  EXPECT_EQ(o.channels, 5);

  // With the uncertainty map: a sixth plane holding it, the first five unchanged.
  std::vector<double> uncertainty(12, 0.0);
  uncertainty[3] = 0.4, uncertainty[11] = 1.0;
  Observation six;
  BuildObservation(map, mean, ch2, fleet, 0, six, &uncertainty);
  ASSERT_EQ(six.channels, 6);
  ASSERT_EQ(six.data.size(), 6u * 12u);
  EXPECT_TRUE(std::equal(o.data.begin(), o.data.end(), six.data.begin()));
  EXPECT_FLOAT_EQ(six.at(5, 0, 3), 0.4f);
  EXPECT_FLOAT_EQ(six.at(5, 2, 3), 1.0f);
  EXPECT_FLOAT_EQ(six.at(5, 1, 1), 0.0f);
}

}  // namespace
}  // namespace lakewatch
