#include "core/reward.h"

#include <algorithm>
#include <cmath>

#include "core/action.h"
#include "core/status.h"

namespace lakewatch {

double KnowledgeWeightValue(double k_agent, double k_local, KnowledgeWeight mode) {
  if (mode == KnowledgeWeight::kReference) {
    if (k_local != 0.0 && k_local < k_agent) return std::clamp(0.25 + k_agent - k_local, 0.0, 1.0);
    return 1.0 - k_local;
  }
  if (k_agent < k_local) return 0.25 + (k_agent - k_local);
  return 1.0 - k_local;
}

namespace {
// Share weight from the covering agents' sums: sum of 1/SD, sum of SD, and count.
double ShareWeightFromSums(double sd_n, double sum_inverse_sd, double sum_sd, int count,
                           ShareWeights mode) {
  switch (mode) {
    case ShareWeights::kInverseSd:
      return (1.0 / sd_n) / sum_inverse_sd;
    case ShareWeights::kPaperEq10:
      return 1.0 - sd_n / sum_sd;
    case ShareWeights::kCount:
      return 1.0 / count;
  }
  return 0.0;
}
}  // namespace

double ShareWeight(double sd_n, const std::vector<double>& covering_sds, ShareWeights mode) {
  LW_CHECK(!covering_sds.empty());
  double sum_inverse = 0.0, sum = 0.0;
  for (double sd : covering_sds) sum_inverse += 1.0 / sd, sum += sd;
  return ShareWeightFromSums(sd_n, sum_inverse, sum, static_cast<int>(covering_sds.size()), mode);
}

std::vector<Cell> InfluenceDisc(const GridMap& map, const Cell& center, int radius) {
  std::vector<Cell> disc;
  const int r2 = radius * radius;
  for (int dr = -radius; dr <= radius; ++dr)
    for (int dc = -radius; dc <= radius; ++dc) {
      const Cell c{center.row + dr, center.col + dc};
      if (dr * dr + dc * dc <= r2 && map.InBounds(c)) disc.push_back(c);
    }
  return disc;
}

std::vector<double> ComputeRewards(const RewardInputs& in, const RewardConfig& config,
                                   std::vector<RewardTerms>* terms) {
  const GridMap& map = *in.map;
  const int n = static_cast<int>(in.positions.size());
  std::vector<double> rewards(n, 0.0);
  std::vector<RewardTerms> parts(n);
  const bool error_term = config.error_weight != 0.0;
  LW_CHECK(!error_term || in.truth != nullptr);

  // Per cell: sums over the acting agents whose disc covers it.
  std::vector<std::vector<Cell>> discs(n);
  std::vector<double> sum_inverse_sd(map.size(), 0.0), sum_sd(map.size(), 0.0);
  std::vector<int> count(map.size(), 0);
  for (int i = 0; i < n; ++i) {
    if (!in.acting[i]) continue;
    discs[i] = InfluenceDisc(map, in.positions[i], in.influence_radius);
    for (const Cell& c : discs[i]) {
      const int k = map.index(c);
      sum_inverse_sd[k] += 1.0 / in.sds[i];
      sum_sd[k] += in.sds[i];
      ++count[k];
    }
  }

  for (int i = 0; i < n; ++i) {
    if (!in.acting[i]) continue;
    RewardTerms& t = parts[i];
    for (const Cell& c : discs[i]) {
      const int k = map.index(c);
      const double w = ShareWeightFromSums(in.sds[i], sum_inverse_sd[k], sum_sd[k], count[k],
                                           config.share_weights);
      t.r_mu += std::abs((*in.mean_after)[k] - (*in.mean_before)[k]) * w;
      t.r_sigma += std::abs((*in.uncertainty_after)[k] - (*in.uncertainty_before)[k]) * w;
      if (error_term) {
        const double y = (*in.truth)[k];
        const double before = (*in.mean_before)[k] - y, after = (*in.mean_after)[k] - y;
        const double g = 1.0 + (y >= in.peak_threshold ? config.error_peak_weight * y : 0.0);
        t.r_err += w * g * (before * before - after * after);
      }
    }
    if (config.knowledge_term) {
      t.k_local = in.knowledge->Local(in.positions[i]);
      t.w_know = KnowledgeWeightValue(in.knowledge_values[i], t.k_local, config.knowledge_weight);
      t.r_km = t.w_know * in.readings[i];
    }
    const double c2 = config.c2_sd_cutoff > 0.0
                          ? config.c2 * std::max(0.0, 1.0 - in.sds[i] / config.c2_sd_cutoff)
                          : config.c2;
    const double base =
        config.c1 * t.r_mu + c2 * t.r_sigma + config.c3 * t.r_km + config.error_weight * t.r_err;
    t.reward = in.collided[i] ? config.collision_reward : base / ActionCost(in.actions[i]);
    rewards[i] = t.reward;
  }
  if (terms) *terms = std::move(parts);
  return rewards;
}

}  // namespace lakewatch
