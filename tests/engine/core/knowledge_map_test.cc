#include "core/knowledge_map.h"

#include <gtest/gtest.h>

#include "test_maps.h"

namespace lakewatch {
namespace {

TEST(KnowledgeMap, RecordKeepsTheBest) {
  const GridMap map = testing::OpenLake(8, 8);
  KnowledgeMap k(map);
  k.Record({3, 3}, 0.5);
  k.Record({3, 3}, 0.9);
  k.Record({3, 3}, 0.7);
  EXPECT_DOUBLE_EQ(k.at({3, 3}), 0.9);
  EXPECT_DOUBLE_EQ(k.at({4, 4}), 0.0);
  k.Clear();
  EXPECT_DOUBLE_EQ(k.at({3, 3}), 0.0);
}

TEST(KnowledgeMap, LocalKnowledgeOfEq13) {
  const GridMap map = testing::OpenLake(8, 8);
  KnowledgeMap k(map);
  // Visited: its own value.
  k.Record({2, 2}, 0.4);
  EXPECT_DOUBLE_EQ(k.Local({2, 2}), 0.4);
  // Unvisited with four known neighbours: mean of the 3 largest.
  k.Clear();
  k.Record({3, 3}, 0.9);
  k.Record({3, 4}, 0.5);
  k.Record({5, 5}, 0.3);
  k.Record({4, 3}, 0.2);
  EXPECT_NEAR(k.Local({4, 4}), (0.9 + 0.5 + 0.3) / 3.0, 1e-15);
  // One neighbour: the two other largest are 0.
  k.Clear();
  k.Record({3, 3}, 0.6);
  EXPECT_NEAR(k.Local({4, 4}), 0.2, 1e-15);
  // Nothing around: 0.
  EXPECT_DOUBLE_EQ(k.Local({6, 6}), 0.0);
  // At the grid's corner the missing cells count as 0.
  EXPECT_DOUBLE_EQ(k.Local({0, 0}), 0.0);
}

}  // namespace
}  // namespace lakewatch
