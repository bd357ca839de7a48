#include "core/sensor.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace lakewatch {
namespace {

TEST(Sensor, AgentKnowledgeLinearInSd) {
  // k = 1 - 0.75 (SD - 0.005) / 0.495 (spec §3): combination 1 gives [0.997, 0.977, 0.923, 0.870].
  const FleetConfig fleet;
  struct Case {
    double sd, k;
  };
  for (const Case& c : {Case{0.005, 1.0}, Case{0.5, 0.25}, Case{0.007, 0.996969696969697},
                        Case{0.020, 0.9772727272727273}, Case{0.056, 0.9227272727272727},
                        Case{0.091, 0.8696969696969697}}) {
    EXPECT_NEAR(AgentKnowledgeValue(c.sd, fleet, AgentKnowledge::kLinear), c.k, 1e-12) << c.sd;
  }
}

TEST(Sensor, AgentKnowledgeInverseOption) {
  // k = 0.25 + 0.75 (1/SD - 2) / (200 - 2).
  const FleetConfig fleet;
  EXPECT_NEAR(AgentKnowledgeValue(0.005, fleet, AgentKnowledge::kInverse), 1.0, 1e-12);
  EXPECT_NEAR(AgentKnowledgeValue(0.5, fleet, AgentKnowledge::kInverse), 0.25, 1e-12);
  EXPECT_NEAR(AgentKnowledgeValue(0.01, fleet, AgentKnowledge::kInverse),
              0.25 + 0.75 * 98.0 / 198.0, 1e-12);
}

TEST(Sensor, ReadingsAreClippedAndUnbiasedInside) {
  Rng rng(11);
  double sum = 0.0;
  const int n = 50000;
  for (int i = 0; i < n; ++i) {
    const double y = SensorReading(0.5, 0.1, rng);
    EXPECT_GE(y, 0.0);
    EXPECT_LE(y, 1.0);
    sum += y;
    const double high = SensorReading(0.99, 0.5, rng);
    EXPECT_LE(high, 1.0);
    EXPECT_GE(high, 0.0);
  }
  EXPECT_NEAR(sum / n, 0.5, 0.003);
  Rng exact(1);
  EXPECT_EQ(SensorReading(1.0, 0.0, exact), 1.0);
}

TEST(Sensor, UniformNoiseHasTheSameSd) {
  Rng rng(12);
  const int n = 100000;
  double sum = 0, sum2 = 0, lo = 1, hi = 0;
  for (int i = 0; i < n; ++i) {
    const double e = SensorReading(0.5, 0.1, rng, SensorNoise::kUniform) - 0.5;
    sum += e, sum2 += e * e;
    lo = std::min(lo, e), hi = std::max(hi, e);
  }
  EXPECT_NEAR(sum / n, 0.0, 0.002);
  EXPECT_NEAR(std::sqrt(sum2 / n), 0.1, 0.002);
  EXPECT_GE(lo, -0.1 * std::sqrt(3.0));
  EXPECT_LE(hi, 0.1 * std::sqrt(3.0));
  EXPECT_LT(lo, -0.17);  // spans (nearly) the whole interval
}

}  // namespace
}  // namespace lakewatch
