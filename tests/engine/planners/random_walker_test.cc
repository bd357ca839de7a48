#include "planners/random_walker.h"

#include <gtest/gtest.h>

#include "test_maps.h"

namespace lakewatch {
namespace {

TEST(RandomWalker, KeepsItsDirectionWhileFree) {
  const GridMap map = testing::OpenLake(20, 20);
  Rng rng(1);
  EXPECT_EQ(RandomWalker::Decide(map, {10, 10}, 2, 2, rng), 2);
  EXPECT_EQ(RandomWalker::Decide(map, {10, 10}, 5, 2, rng), 5);
}

TEST(RandomWalker, TurnsAtAWallButNotBack) {
  // Heading east at the east shore: E, NE and SE are land; W (the reverse) is excluded.
  const GridMap map = testing::OpenLake(20, 20);
  for (uint64_t seed = 0; seed < 200; ++seed) {
    Rng rng(seed);
    const int a = RandomWalker::Decide(map, {10, 17}, 2, 2, rng);
    EXPECT_TRUE(a == 0 || a == 4 || a == 5 || a == 7) << a;  // S, N, NW, SW
  }
}

TEST(RandomWalker, DeadEndGoesBack) {
  const GridMap map = testing::AsciiMap(R"(
    #####
    #####
    ##~##
    ##~##
    ##~##
    #####
    #####)");
  Rng rng(2);
  // At the north end heading north: only S (the reverse) is free.
  EXPECT_EQ(RandomWalker::Decide(map, {2, 2}, 4, 2, rng), 0);
  // Boxed in completely: keeps its direction (and will collide).
  const GridMap pond = testing::AsciiMap(R"(
    #####
    #####
    ##~##
    #####
    #####)");
  EXPECT_EQ(RandomWalker::Decide(pond, {2, 2}, 3, 2, rng), 3);
}

TEST(RandomWalker, FirstActionIsAnySafeOneUniformly) {
  const GridMap map = testing::OpenLake(20, 20);
  Rng rng(3);
  int counts[kActionCount] = {};
  for (int i = 0; i < 8000; ++i) ++counts[RandomWalker::Decide(map, {10, 10}, -1, 2, rng)];
  for (int c : counts) EXPECT_NEAR(c, 1000, 150);
  // In a corner only the safe ones: at (2,2) S, SE, E.
  for (int i = 0; i < 100; ++i) {
    const int a = RandomWalker::Decide(map, {2, 2}, -1, 2, rng);
    EXPECT_TRUE(a == 0 || a == 1 || a == 2) << a;
  }
}

}  // namespace
}  // namespace lakewatch
