#include "core/sensor.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace lakewatch {
namespace {

TEST(Sensor, AgentKnowledgeLinearInSd) {
  // k = 1 - 0.75 (SD - 0.005) / 0.495 (docs/implementation-notes.md §3): combination 1 gives
  // [0.997, 0.977, 0.923, 0.870].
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

TEST(Sensor, SdDrawsFollowTheirFormulas) {
  // The same u stream gives sd_min + 0.495 u (uniform) and 0.005 * 100^u (log-uniform).
  FleetConfig fleet;
  Rng stream(5);
  std::vector<double> u(3);
  for (double& x : u) x = stream.Uniform();
  Rng a(5), b(5);
  const std::vector<double> uniform = DrawSensorSds(3, fleet, a);
  fleet.sd_draw = SdDraw::kLogUniform;
  const std::vector<double> log_uniform = DrawSensorSds(3, fleet, b);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(uniform[i], 0.005 + 0.495 * u[i], 1e-15);
    EXPECT_NEAR(log_uniform[i], 0.005 * std::pow(100.0, u[i]), 1e-15);
  }
  // The mix spends its first draw on the coin: u0 < 1/2 picks log-uniform.
  fleet.sd_draw = SdDraw::kUniformOrLogUniform;
  Rng c(5);
  const std::vector<double> mixed = DrawSensorSds(2, fleet, c);
  for (int i = 0; i < 2; ++i) {
    const double expected =
        u[0] < 0.5 ? 0.005 * std::pow(100.0, u[i + 1]) : 0.005 + 0.495 * u[i + 1];
    EXPECT_NEAR(mixed[i], expected, 1e-15);
  }
  // A coin of share s picks log-uniform when u0 < s: a share of 0 and of 1 are the two draws.
  for (double share : {0.0, 1.0}) {
    fleet.sd_log_uniform_share = share;
    Rng d(5);
    const std::vector<double> coin = DrawSensorSds(2, fleet, d);
    for (int i = 0; i < 2; ++i) {
      const double expected =
          share == 1.0 ? 0.005 * std::pow(100.0, u[i + 1]) : 0.005 + 0.495 * u[i + 1];
      EXPECT_NEAR(coin[i], expected, 1e-15) << share;
    }
  }
}

TEST(Sensor, SdDrawsMakePreciseFleetsAsCommonAsTheyShouldBe) {
  // A fleet of four all below 0.1 (combination 1): uniform (0.095 / 0.495)^4 = 0.0014,
  // log-uniform (ln 20 / ln 100)^4 = 0.1791, the mix their mean 0.0902. Fleets all above 0.13
  // (combination 2): uniform (0.37 / 0.495)^4 = 0.3121, log-uniform (ln(50/13) / ln 100)^4 =
  // 0.0073, the mix 0.1597. A quarter log-uniform: 0.25 * 0.1791 + 0.75 * 0.0014 = 0.0458 and
  // 0.25 * 0.0073 + 0.75 * 0.3121 = 0.2359.
  struct Case {
    SdDraw draw;
    double share, all_precise, all_poor;
  };
  for (const Case& k :
       {Case{SdDraw::kUniform, 0.5, 0.0014, 0.3121}, Case{SdDraw::kLogUniform, 0.5, 0.1791, 0.0073},
        Case{SdDraw::kUniformOrLogUniform, 0.5, 0.0902, 0.1597},
        Case{SdDraw::kUniformOrLogUniform, 0.25, 0.0458, 0.2359}}) {
    FleetConfig fleet;
    fleet.sd_draw = k.draw;
    fleet.sd_log_uniform_share = k.share;
    Rng rng(21);
    const int n = 40000;
    int precise = 0, poor = 0;
    for (int e = 0; e < n; ++e) {
      const std::vector<double> sds = DrawSensorSds(4, fleet, rng);
      for (double sd : sds) {
        ASSERT_GE(sd, fleet.sd_min);
        ASSERT_LT(sd, fleet.sd_max);
      }
      precise += std::all_of(sds.begin(), sds.end(), [](double sd) { return sd < 0.1; });
      poor += std::all_of(sds.begin(), sds.end(), [](double sd) { return sd > 0.13; });
    }
    // 4 binomial SDs at n = 40 000 are at most 0.0093.
    EXPECT_NEAR(static_cast<double>(precise) / n, k.all_precise, 0.0093)
        << static_cast<int>(k.draw) << " share " << k.share;
    EXPECT_NEAR(static_cast<double>(poor) / n, k.all_poor, 0.0093)
        << static_cast<int>(k.draw) << " share " << k.share;
  }
}

}  // namespace
}  // namespace lakewatch
