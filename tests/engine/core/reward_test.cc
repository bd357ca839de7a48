#include "core/reward.h"

#include <gtest/gtest.h>

#include <cmath>

#include "test_maps.h"

namespace lakewatch {
namespace {

TEST(Reward, KnowledgeWeightBothBranches) {
  struct Case {
    double k_agent, k_local, reference, paper;
  };
  const Case cases[] = {
      // better agent, known area: clip(0.25 + 0.9 - 0.5) = 0.65 ; paper: 1 - 0.5
      {0.9, 0.5, 0.65, 0.5},
      // unvisited: 1 - 0 in both
      {0.9, 0.0, 1.0, 1.0},
      // worse agent: 1 - 0.9 ; paper: 0.25 + (0.5 - 0.9) = -0.15
      {0.5, 0.9, 0.1, -0.15},
      // better by a lot: 0.25 + 1 - 0.25 = 1.0, clipped at 1
      {1.0, 0.25, 1.0, 0.75},
      // equal: not better, 1 - k_local
      {0.7, 0.7, 0.3, 0.3},
  };
  for (const Case& c : cases) {
    EXPECT_NEAR(KnowledgeWeightValue(c.k_agent, c.k_local, KnowledgeWeight::kReference),
                c.reference, 1e-15)
        << c.k_agent << " " << c.k_local;
    EXPECT_NEAR(KnowledgeWeightValue(c.k_agent, c.k_local, KnowledgeWeight::kPaperEq13), c.paper,
                1e-15)
        << c.k_agent << " " << c.k_local;
  }
}

TEST(Reward, ShareWeightsByHand) {
  const std::vector<double> two = {0.1, 0.2};
  // inverse SD: (1/0.1) / (10 + 5) = 2/3 and 5/15 = 1/3.
  EXPECT_NEAR(ShareWeight(0.1, two, ShareWeights::kInverseSd), 2.0 / 3.0, 1e-15);
  EXPECT_NEAR(ShareWeight(0.2, two, ShareWeights::kInverseSd), 1.0 / 3.0, 1e-15);
  // paper Eq. 10: 1 - 0.1/0.3 = 2/3 and 1 - 0.2/0.3 = 1/3; a lone agent gets 0.
  EXPECT_NEAR(ShareWeight(0.1, two, ShareWeights::kPaperEq10), 2.0 / 3.0, 1e-15);
  EXPECT_NEAR(ShareWeight(0.2, two, ShareWeights::kPaperEq10), 1.0 / 3.0, 1e-15);
  EXPECT_NEAR(ShareWeight(0.2, {0.2}, ShareWeights::kPaperEq10), 0.0, 1e-15);
  EXPECT_NEAR(ShareWeight(0.2, {0.2}, ShareWeights::kInverseSd), 1.0, 1e-15);
  EXPECT_NEAR(ShareWeight(0.1, {0.1, 0.2, 0.3}, ShareWeights::kCount), 1.0 / 3.0, 1e-15);
}

TEST(Reward, InfluenceDiscHas113CellsInside) {
  const GridMap map = testing::OpenLake(30, 30);
  EXPECT_EQ(InfluenceDisc(map, {15, 15}, 6).size(), 113u);
  EXPECT_EQ(InfluenceDisc(map, {15, 15}, 1).size(), 5u);
  EXPECT_EQ(InfluenceDisc(map, {0, 0}, 1).size(), 3u);  // clipped to the grid
}

// A 9x9 open water grid, radius 1 discs (5 cells), dmu = 0.1 everywhere.
struct TinyWorld {
  GridMap map = testing::AsciiMap(R"(
    ~~~~~~~~~
    ~~~~~~~~~
    ~~~~~~~~~
    ~~~~~~~~~
    ~~~~~~~~~
    ~~~~~~~~~
    ~~~~~~~~~
    ~~~~~~~~~
    ~~~~~~~~~)");
  std::vector<double> mean_before = std::vector<double>(81, 0.0);
  std::vector<double> mean_after = std::vector<double>(81, 0.1);
  std::vector<double> u_before = std::vector<double>(81, 1.0);
  std::vector<double> u_after = std::vector<double>(81, 0.8);
  KnowledgeMap knowledge{map};

  RewardInputs Inputs(std::vector<Cell> positions, std::vector<double> sds) {
    RewardInputs in;
    in.map = &map;
    in.influence_radius = 1;
    const size_t n = positions.size();
    in.positions = positions;
    in.sds = sds;
    for (double sd : sds) in.knowledge_values.push_back(1.0 - 0.75 * (sd - 0.005) / 0.495);
    in.acting.assign(n, true);
    in.collided.assign(n, false);
    in.actions.assign(n, 0);
    in.readings.assign(n, 0.4);
    in.mean_before = &mean_before;
    in.mean_after = &mean_after;
    in.uncertainty_before = &u_before;
    in.uncertainty_after = &u_after;
    in.knowledge = &knowledge;
    return in;
  }
};

TEST(Reward, LoneAgentStraightAndDiagonal) {
  TinyWorld w;
  RewardConfig config;  // C1 = 10, C2 = 0, C3 = 100
  RewardInputs in = w.Inputs({{4, 4}}, {0.1});
  std::vector<RewardTerms> terms;
  // r_mu = 5 cells x 0.1 x 1 = 0.5; r_km = w_know 1 (unvisited) x reading 0.4 = 0.4.
  // R = 10 x 0.5 + 100 x 0.4 = 45 for a straight move.
  std::vector<double> r = ComputeRewards(in, config, &terms);
  EXPECT_NEAR(terms[0].r_mu, 0.5, 1e-12);
  EXPECT_NEAR(terms[0].r_sigma, 5 * 0.2, 1e-12);
  EXPECT_NEAR(terms[0].r_km, 0.4, 1e-12);
  EXPECT_NEAR(r[0], 45.0, 1e-12);
  // A diagonal move divides by sqrt(2).
  in.actions = {3};
  r = ComputeRewards(in, config);
  EXPECT_NEAR(r[0], 45.0 / std::sqrt(2.0), 1e-12);
  // With C2 = 5 the uncertainty term adds 5 x 1.0 (straight).
  config.c2 = 5;
  in.actions = {0};
  EXPECT_NEAR(ComputeRewards(in, config)[0], 50.0, 1e-12);
}

// With a cutoff, C2 pays each agent by its sensor: C2 (1 - SD / cutoff), nothing at or past it.
TEST(Reward, UncertaintyWeightFallsWithTheSensorsSd) {
  TinyWorld w;
  RewardConfig config;
  config.c1 = 0;
  config.c3 = 0;
  config.c2 = 4;
  config.c2_sd_cutoff = 0.12;
  // Far apart, so no shared cells: r_sigma = 5 cells x 0.2 = 1 for each.
  RewardInputs in = w.Inputs({{1, 1}, {7, 7}, {1, 7}}, {0.03, 0.12, 0.3});
  std::vector<RewardTerms> terms;
  const std::vector<double> r = ComputeRewards(in, config, &terms);
  for (const RewardTerms& t : terms) EXPECT_NEAR(t.r_sigma, 1.0, 1e-12);
  EXPECT_NEAR(r[0], 4 * (1 - 0.03 / 0.12), 1e-12);  // 3
  EXPECT_NEAR(r[1], 0.0, 1e-12);
  EXPECT_NEAR(r[2], 0.0, 1e-12);
  // No cutoff: every sensor is paid C2 x r_sigma.
  config.c2_sd_cutoff = 0;
  for (double reward : ComputeRewards(in, config)) EXPECT_NEAR(reward, 4.0, 1e-12);
}

TEST(Reward, CollisionAndIdleAgents) {
  TinyWorld w;
  RewardInputs in = w.Inputs({{4, 4}, {1, 1}}, {0.1, 0.2});
  in.collided = {true, false};
  in.acting = {true, false};
  const std::vector<double> r = ComputeRewards(in, RewardConfig{});
  EXPECT_DOUBLE_EQ(r[0], -1.0);
  EXPECT_DOUBLE_EQ(r[1], 0.0);
}

TEST(Reward, OverlapIsSharedByInverseSd) {
  TinyWorld w;
  RewardConfig config;
  config.c3 = 0;
  config.knowledge_term = false;
  // Discs of (4,4) and (4,5) overlap on (4,4) and (4,5). SDs 0.1 and 0.2: shares 2/3 and 1/3.
  //   r_mu(A) = 3 x 0.1 + 2 x 0.1 x 2/3 = 0.43333...   r_mu(B) = 0.3 + 2 x 0.1 x 1/3 = 0.36666...
  RewardInputs in = w.Inputs({{4, 4}, {4, 5}}, {0.1, 0.2});
  std::vector<RewardTerms> terms;
  ComputeRewards(in, config, &terms);
  EXPECT_NEAR(terms[0].r_mu, 0.3 + 0.2 * 2.0 / 3.0, 1e-12);
  EXPECT_NEAR(terms[1].r_mu, 0.3 + 0.2 / 3.0, 1e-12);
  // Shares sum to one: the fleet's r_mu equals the total change over the union (8 cells).
  EXPECT_NEAR(terms[0].r_mu + terms[1].r_mu, 0.8, 1e-12);
  // Count shares: 0.3 + 0.1 each.
  config.share_weights = ShareWeights::kCount;
  ComputeRewards(in, config, &terms);
  EXPECT_NEAR(terms[0].r_mu, 0.4, 1e-12);
}

// r_err: the fall of the squared error in the disc, a peak cell counting 1 + P y more.
TEST(Reward, ErrorTermRewardsOnlyChangesTowardsTheTruth) {
  TinyWorld w;
  // Truth 0.3 everywhere but a peak of 0.95 at (4, 4); the mean goes 0 -> 0.1.
  std::vector<double> truth(81, 0.3);
  truth[w.map.index({4, 4})] = 0.95;
  RewardConfig config;
  config.c1 = 0;
  config.c3 = 0;
  config.error_weight = 2.0;
  config.error_peak_weight = 20.0;
  RewardInputs in = w.Inputs({{4, 4}}, {0.1});
  in.truth = &truth;
  in.peak_threshold = 0.9;
  std::vector<RewardTerms> terms;
  std::vector<double> r = ComputeRewards(in, config, &terms);
  // Four cells: 0.3^2 - 0.2^2 = 0.05 each; the peak: (0.95^2 - 0.85^2) (1 + 20 x 0.95) = 0.18 x 20.
  const double expected = 4 * 0.05 + 0.18 * 20.0;
  EXPECT_NEAR(terms[0].r_err, expected, 1e-12);
  EXPECT_NEAR(r[0], 2.0 * expected, 1e-12);
  // A mean that moves away from the truth (truth 0 everywhere: the error grows) costs reward,
  // where r_mu pays the same for both moves.
  std::vector<double> zero(81, 0.0);
  in.truth = &zero;
  ComputeRewards(in, config, &terms);
  EXPECT_NEAR(terms[0].r_err, -5 * 0.01, 1e-12);
  // Off (error_weight 0), no truth is needed and the term is 0.
  config.error_weight = 0.0;
  in.truth = nullptr;
  ComputeRewards(in, config, &terms);
  EXPECT_EQ(terms[0].r_err, 0.0);
}

TEST(Reward, KnowledgeTermUsesTheNeighbourhood) {
  TinyWorld w;
  RewardConfig config;
  config.c1 = 0;
  w.knowledge.Record({3, 3}, 0.6);
  w.knowledge.Record({3, 4}, 0.6);
  w.knowledge.Record({3, 5}, 0.6);
  // k_local at (4,4) = 0.6; SD 0.005 gives k_agent 1: better, w_know = clip(0.25 + 0.4) = 0.65.
  RewardInputs in = w.Inputs({{4, 4}}, {0.005});
  std::vector<RewardTerms> terms;
  const std::vector<double> r = ComputeRewards(in, config, &terms);
  EXPECT_NEAR(terms[0].k_local, 0.6, 1e-12);
  EXPECT_NEAR(terms[0].w_know, 0.65, 1e-12);
  EXPECT_NEAR(r[0], 100 * 0.65 * 0.4, 1e-12);
}

}  // namespace
}  // namespace lakewatch
