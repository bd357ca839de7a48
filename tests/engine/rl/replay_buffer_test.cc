#include "rl/replay_buffer.h"

#include <gtest/gtest.h>

#include <cmath>

#include "test_maps.h"

namespace lakewatch {
namespace {

TEST(SumMinTree, SumsMinimaAndPrefixSearch) {
  SumMinTree tree(5);  // rounded up to 8 leaves
  const double values[5] = {1.0, 3.0, 0.5, 2.0, 4.0};
  for (int i = 0; i < 5; ++i) tree.Set(i, values[i]);
  EXPECT_DOUBLE_EQ(tree.Total(), 10.5);
  EXPECT_DOUBLE_EQ(tree.Min(), 0.5);
  EXPECT_EQ(tree.Find(0.0), 0);
  EXPECT_EQ(tree.Find(0.99), 0);
  EXPECT_EQ(tree.Find(1.0), 1);
  EXPECT_EQ(tree.Find(4.2), 2);
  EXPECT_EQ(tree.Find(4.5), 3);
  EXPECT_EQ(tree.Find(10.4), 4);
  tree.Set(2, 7.0);
  EXPECT_DOUBLE_EQ(tree.Total(), 17.0);
  EXPECT_DOUBLE_EQ(tree.Min(), 1.0);
}

Transition Dummy(int action) {
  Transition t;
  t.action = action;
  for (CompactObservation* o : {&t.observation, &t.next_observation}) {
    o->mean = {static_cast<uint16_t>(action)};
    o->channel2 = {0};
  }
  return t;
}

TEST(ReplayBuffer, SamplingIsProportionalToPriority) {
  ReplayConfig config;
  config.capacity = 4;
  config.alpha = 1.0;  // stored priority = p, so probabilities are p / sum p
  config.epsilon = 0.0;
  config.priority = PriorityForm::kAbsoluteError;
  ReplayBuffer buffer(config, 1, 1);
  for (int a = 0; a < 4; ++a) buffer.Add(Dummy(a));
  buffer.UpdatePriorities({0, 1, 2, 3}, {1.0, 2.0, 3.0, 4.0});
  Rng rng(42);
  int counts[4] = {0, 0, 0, 0};
  const int batches = 5000, batch = 8;
  for (int b = 0; b < batches; ++b)
    for (int i : buffer.Sample(batch, 0.4, rng).indices) ++counts[i];
  const double n = batches * batch;
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(counts[i] / n, (i + 1) / 10.0, 0.01) << i;
}

TEST(ReplayBuffer, ImportanceWeightsByHand) {
  ReplayConfig config;
  config.capacity = 2;
  config.alpha = 1.0;
  config.epsilon = 0.0;
  config.priority = PriorityForm::kAbsoluteError;
  ReplayBuffer buffer(config, 1, 1);
  buffer.Add(Dummy(0));
  buffer.Add(Dummy(1));
  buffer.UpdatePriorities({0, 1}, {1.0, 3.0});
  // P = [0.25, 0.75], N = 2: w = (N P)^-beta / max = (0.5^-b, 1.5^-b) / 0.5^-b.
  Rng rng(1);
  const double beta = 0.5;
  for (int k = 0; k < 20; ++k) {
    const SampledBatch s = buffer.Sample(2, beta, rng);
    EXPECT_EQ(s.indices[1], 1);  // the upper half of the mass lies in transition 1
    for (size_t j = 0; j < 2; ++j)
      EXPECT_NEAR(s.weights[j], s.indices[j] == 0 ? 1.0 : std::pow(3.0, -beta), 1e-12);
  }
}

TEST(ReplayBuffer, ReferencePrioritiesAndNewTransitions) {
  ReplayConfig config;  // alpha 0.2, squared error + 1e-6
  config.capacity = 3;
  ReplayBuffer buffer(config, 1, 1);
  buffer.Add(Dummy(0));
  EXPECT_NEAR(buffer.priority(0), 1.0, 1e-15);  // max priority 1 ^ alpha
  buffer.UpdatePriorities({0}, {2.0});
  EXPECT_NEAR(buffer.priority(0), std::pow(4.0 + 1e-6, 0.2), 1e-12);
  EXPECT_NEAR(buffer.max_priority(), 4.0 + 1e-6, 1e-12);
  buffer.Add(Dummy(1));  // gets the largest priority seen
  EXPECT_NEAR(buffer.priority(1), std::pow(4.0 + 1e-6, 0.2), 1e-12);
  // A ring: the 4th transition overwrites the 1st.
  buffer.Add(Dummy(2));
  buffer.Add(Dummy(3));
  EXPECT_EQ(buffer.size(), 3);
  EXPECT_EQ(buffer.at(0).action, 3);
}

TEST(ReplayBuffer, CompactObservationRoundTrips) {
  const GridMap map = testing::OpenLake(12, 10);
  std::vector<double> mean(map.size(), 0.0), ch2(map.size(), 0.0);
  Rng rng(3);
  for (int i : map.water_indices()) mean[i] = rng.Uniform(), ch2[i] = rng.Uniform();
  FleetView fleet;
  fleet.positions = {{3, 3}, {5, 6}, {8, 4}};
  fleet.knowledge_values = {0.9, 0.5, 0.3};
  fleet.sds = {0.01, 0.2, 0.4};
  fleet.active = {true, true, false};
  Observation o;
  BuildObservation(map, mean, ch2, fleet, 1, o);
  const CompactObservation c = Compress(map, o);
  EXPECT_EQ(c.positions.size(), 2u);  // the observer and one other active agent
  std::vector<float> back(5 * map.size());
  Decompress(map, c, back.data());
  for (size_t i = 0; i < back.size(); ++i) EXPECT_NEAR(back[i], o.data[i], 1.0 / 65535) << i;
  EXPECT_FLOAT_EQ(c.sd, 0.2f);
}

TEST(ReplayBuffer, StoresAndLoadsWholeTransitions) {
  const GridMap map = testing::OpenLake(10, 10);
  ReplayConfig config;
  config.capacity = 2;
  ReplayBuffer buffer(config, static_cast<int>(map.water_cells().size()), 3);
  Transition t;
  t.observation.mean.assign(map.water_cells().size(), 7);
  t.observation.channel2.assign(map.water_cells().size(), 9);
  t.observation.positions = {{2, 3}, {4, 5}};
  t.observation.knowledge = {0.5f, 0.25f};
  t.observation.sd = 0.3f;
  t.next_observation = t.observation;
  t.next_observation.positions = {{2, 5}};
  t.next_observation.knowledge = {0.5f};
  t.observation.budget_left = 0.75f;
  t.next_observation.budget_left = 0.5f;
  t.action = 2;
  t.reward = -1.0f;
  t.done = true;
  buffer.Add(t);
  const Transition back = buffer.at(0);
  EXPECT_EQ(back.observation.mean, t.observation.mean);
  EXPECT_EQ(back.observation.channel2, t.observation.channel2);
  EXPECT_EQ(back.observation.positions, t.observation.positions);
  EXPECT_EQ(back.next_observation.positions, t.next_observation.positions);
  EXPECT_EQ(back.observation.knowledge, t.observation.knowledge);
  EXPECT_FLOAT_EQ(back.observation.sd, 0.3f);
  EXPECT_FLOAT_EQ(back.observation.budget_left, 0.75f);
  EXPECT_FLOAT_EQ(back.next_observation.budget_left, 0.5f);
  EXPECT_EQ(back.action, 2);
  EXPECT_FLOAT_EQ(back.reward, -1.0f);
  EXPECT_TRUE(back.done);
}

TEST(ReplayBuffer, MillionTransitionsFitInEightGigabytes) {
  const double bytes = ReplayBuffer::BytesPerTransition(827, 4);
  // Per slot: SD, reward and the two budgets left (4 floats), action and done, two tree nodes.
  EXPECT_NEAR(bytes, 2 * (2 * 827 * 2 + 4 * 8 + 1) + 18 + 32, 1e-9);  // 6732 bytes
  EXPECT_LT(bytes * 1e6, 8e9);
}

}  // namespace
}  // namespace lakewatch
