#include "planners/lawn_mower.h"

#include <gtest/gtest.h>

#include "test_maps.h"

namespace lakewatch {
namespace {

// A 6x6 pond (water rows and cols 2..7) in a 10x10 grid.
const char* kPond = R"(
  ##########
  ##########
  ##~~~~~~##
  ##~~~~~~##
  ##~~~~~~##
  ##~~~~~~##
  ##~~~~~~##
  ##~~~~~~##
  ##########
  ##########)";

TEST(LawnMower, SweepsALaneTurnsTwiceAndComesBack) {
  const GridMap map = testing::AsciiMap(kPond);
  LawnMower::Agent agent;
  agent.direction = 2;  // E
  Cell at{2, 2};
  // E, E to the lane end; S, S (two perpendicular moves, lanes 4 cells apart); W, W back.
  const int expected[] = {2, 2, 0, 0, 6, 6};
  for (int want : expected) {
    const int a = LawnMower::Decide(map, at, 2, agent);
    ASSERT_EQ(a, want);
    at = ActionDestination(at, a, 2);
  }
  EXPECT_EQ(at, (Cell{6, 2}));
  EXPECT_EQ(agent.state, LawnMower::State::kReverse);
}

TEST(LawnMower, AtTheLastLaneItRecedesThenDrivesIntoLand) {
  const GridMap map = testing::AsciiMap(kPond);
  LawnMower::Agent agent;
  agent.direction = 2;
  agent.state = LawnMower::State::kReverse;
  Cell at{6, 2};
  // West is blocked and so is the perpendicular (south): RECEED2 goes east along a.
  EXPECT_EQ(LawnMower::Decide(map, at, 2, agent), 2);
  EXPECT_EQ(agent.state, LawnMower::State::kReceed2);
  at = {6, 4};
  EXPECT_EQ(LawnMower::Decide(map, at, 2, agent), 2);
  at = {6, 6};
  // East now blocked too: the final check turns a to perp (south) and returns it
  // unchecked, into land -- the reference's collision at map corners.
  EXPECT_EQ(LawnMower::Decide(map, at, 2, agent), 0);
  EXPECT_EQ(agent.direction, 0);
  EXPECT_EQ(agent.state, LawnMower::State::kForward);
  EXPECT_FALSE(map.IsWater(ActionDestination(at, 0, 2)));
}

TEST(LawnMower, DeadEndRecedesUntilThePerpendicularOpens) {
  // A corridor going north with a side opening to the east at its bottom.
  const GridMap map = testing::AsciiMap(R"(
    #######
    #######
    ##~####
    ##~####
    ##~~~##
    #######
    #######)");
  LawnMower::Agent agent;
  agent.direction = 4;  // N; perp(N) = NE
  Cell at{2, 2};
  // N blocked, NE blocked: RECEED backs up south.
  EXPECT_EQ(LawnMower::Decide(map, at, 1, agent), 0);
  EXPECT_EQ(agent.state, LawnMower::State::kReceed);
}

}  // namespace
}  // namespace lakewatch
