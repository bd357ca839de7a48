#include "core/action.h"

#include <gtest/gtest.h>

#include <cmath>

namespace lakewatch {
namespace {

TEST(Action, UnitStepsFollowTheAngleConvention) {
  // (round(cos(k pi/4)), round(sin(k pi/4))) in (row, col): S, SE, E, NE, N, NW, W, SW.
  const Cell expected[kActionCount] = {{1, 0},  {1, 1},   {0, 1},  {-1, 1},
                                       {-1, 0}, {-1, -1}, {0, -1}, {1, -1}};
  for (int a = 0; a < kActionCount; ++a) {
    EXPECT_EQ(ActionUnitStep(a), expected[a]) << "action " << a;
    const double angle = a * M_PI / 4;
    EXPECT_EQ(ActionUnitStep(a).row, static_cast<int>(std::lround(std::cos(angle))));
    EXPECT_EQ(ActionUnitStep(a).col, static_cast<int>(std::lround(std::sin(angle))));
  }
  EXPECT_EQ(ActionName(0), "S");
  EXPECT_EQ(ActionName(5), "NW");
}

TEST(Action, DestinationDistanceCostAndReverse) {
  EXPECT_EQ(ActionDestination({10, 10}, 1, 2), (Cell{12, 12}));
  EXPECT_EQ(ActionDestination({10, 10}, 6, 2), (Cell{10, 8}));
  EXPECT_DOUBLE_EQ(ActionDistance(0, 2), 2.0);
  EXPECT_NEAR(ActionDistance(3, 2), 2.8284271247461903, 1e-15);
  EXPECT_DOUBLE_EQ(ActionCost(2), 1.0);
  EXPECT_NEAR(ActionCost(7), 1.4142135623730951, 1e-15);
  EXPECT_EQ(ReverseAction(0), 4);
  EXPECT_EQ(ReverseAction(5), 1);
  EXPECT_EQ(ReverseAction(7), 3);
}

TEST(Action, TowardsIsTheNearestDirection) {
  const Cell c{10, 10};
  for (int a = 0; a < kActionCount; ++a) EXPECT_EQ(ActionTowards(c, ActionDestination(c, a, 2)), a);
  EXPECT_EQ(ActionTowards(c, {13, 11}), 0);  // mostly south: atan2(1, 3) = 18 deg -> S
  EXPECT_EQ(ActionTowards(c, {12, 13}), 1);  // atan2(3, 2) = 56 deg -> SE (45)
  EXPECT_EQ(ActionTowards(c, {9, 7}), 6);    // atan2(-3, -1) = -108 deg -> W (-90)
  EXPECT_EQ(ActionTowards(c, c), 0);
}

}  // namespace
}  // namespace lakewatch
