#include <gtest/gtest.h>

#include <optional>

#include "api/job_types.h"

namespace lakewatch {
namespace {

TEST(JobPace, RateAndEtaOfTheWorkSinceTheStart) {
  // 200 of 1 000 episodes 20 s after the start at t = 100 s: 10 a second, 800 left.
  std::optional<JobPace> pace = PaceOf(200, 1000, 100.0, 120.0);
  ASSERT_TRUE(pace);
  EXPECT_DOUBLE_EQ(pace->rate_per_s, 10.0);
  EXPECT_DOUBLE_EQ(pace->eta_s, 80.0);
}

TEST(JobPace, NoneBeforeAnyWorkIsDone) {
  // Not a rate of 0 and an endless (or, read as null, zero) ETA.
  EXPECT_FALSE(PaceOf(0, 10, 100.0, 130.0));
  EXPECT_FALSE(PaceOf(5, 10, 100.0, 100.0));  // no time has passed
}

TEST(JobPace, FinishedWorkHasNoEta) {
  std::optional<JobPace> pace = PaceOf(10, 10, 0.0, 4.0);
  ASSERT_TRUE(pace);
  EXPECT_DOUBLE_EQ(pace->rate_per_s, 2.5);
  EXPECT_DOUBLE_EQ(pace->eta_s, 0.0);
}

}  // namespace
}  // namespace lakewatch
