#include "core/action_mask.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "test_maps.h"

namespace lakewatch {
namespace {

QValues Prefer(int action, double value = 1.0) {
  QValues q{};
  q.fill(0.0);
  q[action] = value;
  return q;
}

TEST(ActionMask, SafeActionsSeeLandAndTheEdge) {
  const GridMap map = testing::AsciiMap(R"(
    ~~~~~
    ~~~~~
    ~~~~#
    ~~~~~
    ~~~~~)");
  const ActionSet safe = SafeActions(map, {2, 2}, 2);
  // S (4,2) ok, SE (4,4) ok, E (2,4) land, NE (0,4) ok, N (0,2) ok, NW (0,0), W (2,0), SW (4,0).
  const ActionSet expected = {true, true, false, true, true, true, true, true};
  EXPECT_EQ(safe, expected);
  const ActionSet corner = SafeActions(map, {0, 0}, 2);
  EXPECT_TRUE(corner[0]);   // S
  EXPECT_FALSE(corner[4]);  // N leaves the grid
}

TEST(ActionMask, OptimistDecidesFirst) {
  const GridMap map = testing::OpenLake(12, 12);
  // Agents at (5,5) and (5,9): agent 0 going E and agent 1 going W both land on (5,7).
  std::vector<QValues> q = {Prefer(2, 0.5), Prefer(6, 0.9)};
  q[0][0] = 0.3;  // agent 0's second choice: S
  const std::vector<int> a = ConsensusActions(map, {{5, 5}, {5, 9}}, {true, true}, q, 2);
  EXPECT_EQ(a[1], 6);  // higher max Q keeps its move
  EXPECT_EQ(a[0], 0);  // the other falls back to its next best
  EXPECT_TRUE(std::isinf(q[0][2]));
}

TEST(ActionMask, TiesGoToTheLargerId) {
  const GridMap map = testing::OpenLake(12, 12);
  std::vector<QValues> q = {Prefer(2), Prefer(6)};
  const std::vector<int> a = ConsensusActions(map, {{5, 5}, {5, 9}}, {true, true}, q, 2);
  EXPECT_EQ(a[1], 6);
  EXPECT_NE(a[0], 2);
}

TEST(ActionMask, LandIsMaskedAndAllBlockedGivesZero) {
  const GridMap map = testing::AsciiMap(R"(
    #####
    #####
    ##~##
    #####
    #####)");
  std::vector<QValues> q = {Prefer(3)};
  const std::vector<int> a = ConsensusActions(map, {{2, 2}}, {true}, q, 2);
  EXPECT_EQ(a[0], 0);  // numpy argmax of all -inf
  for (double v : q[0]) EXPECT_EQ(v, -std::numeric_limits<double>::infinity());
}

TEST(ActionMask, InactiveAgentsNeitherActNorBlock) {
  const GridMap map = testing::OpenLake(12, 12);
  std::vector<QValues> q = {Prefer(2), Prefer(6, 5.0)};
  const std::vector<int> a = ConsensusActions(map, {{5, 5}, {5, 9}}, {true, false}, q, 2);
  EXPECT_EQ(a[0], 2);
  EXPECT_EQ(a[1], -1);
}

TEST(ActionMask, NoGoBackIsALastResort) {
  std::vector<QValues> q = {Prefer(4, 2.0), Prefer(1)};
  ApplyNoGoBack(q, {0, -1});
  EXPECT_EQ(q[0][4], kNoGoBackQ);  // reverse of S is N
  EXPECT_EQ(q[1][1], 1.0);         // first step: no mask
  // Where everything else is land, the reverse still wins over -inf.
  const GridMap corridor = testing::AsciiMap(R"(
    #####
    #####
    ##~##
    ##~##
    ##~##
    #####
    #####)");
  std::vector<QValues> q2 = {Prefer(4, 2.0)};
  ApplyNoGoBack(q2, {0});
  EXPECT_EQ(ConsensusActions(corridor, {{4, 2}}, {true}, q2, 2)[0], 4);
}

TEST(ActionMask, RevisitMaskMakesRecentCellsALastResortAboveTurningBack) {
  // At (5, 5), moves of 2 cells: S leads to (7, 5), W to (5, 3), N to (3, 5).
  std::vector<QValues> q = {Prefer(0, 3.0)};
  q[0][6] = 2.0;
  q[0][4] = 1.0;
  ApplyRevisitMask(q, {{5, 5}}, {{{7, 5}, {5, 3}}}, 2);
  EXPECT_EQ(q[0][0], kRevisitQ);
  EXPECT_EQ(q[0][6], kRevisitQ);
  EXPECT_EQ(q[0][4], 1.0);
  EXPECT_EQ(q[0][2], 0.0);
  EXPECT_EQ(ArgMax(q[0]), 4);
  // Came from (5, 3) by E: no-go-back then marks W lower still.
  ApplyNoGoBack(q, {2});
  EXPECT_EQ(q[0][6], kNoGoBackQ);
  EXPECT_GT(kRevisitQ, kNoGoBackQ);
  // No cells, no mask.
  std::vector<QValues> same = {Prefer(0, 3.0)};
  ApplyRevisitMask(same, {{5, 5}}, {{}}, 2);
  EXPECT_EQ(same[0][0], 3.0);
}

TEST(ActionMask, ArgMaxLikeNumpy) {
  QValues q{};
  q.fill(1.0);
  EXPECT_EQ(ArgMax(q), 0);
  q[3] = 2.0;
  EXPECT_EQ(ArgMax(q), 3);
  q[5] = std::nan("");
  EXPECT_EQ(ArgMax(q), 5);
}

}  // namespace
}  // namespace lakewatch
